// `station generic --out DIR [--motion FILE.bvh]`: writes the generic structured H-Anim body as H-Anim 1.1
// VRML97, X3D 4 / HAnim 2.0 and glTF 2.0 (animated with the given BVH, or the built-in motion), plus skin
// PLY/OBJ, structure JSON and optional front/side/back previews. Every file carries the generic body version.
#include <cmath>
#include <filesystem>
#include <ostream>
#include <string>

#include "core/fs.h"
#include "core/log.h"
#include "core/meshio/mesh_io.h"
#include "core/raycast/ray_caster.h"
#include "core/render/render.h"
#include "fitting/body/generic_body.h"
#include "fitting/export/export.h"
#include "station/commands.h"
#include "station/exit_codes.h"
#include "station/motion_source.h"
#include "station/previews.h"
#include "station/viewer.h"

namespace station {
namespace {

struct GenericOptions {
  std::string out;
  std::string motion;  // BVH file; empty = the built-in motion
  double fps = 30;     // frame rate of the exported motion
  bool previews = false;
  bool check = true;
  bool viewer = false;
};

// PLY with the version as a header comment (a comment line right after "format" keeps the file valid).
std::string versionedPly(const Mesh& mesh) {
  std::string ply = encodePly(mesh);
  const std::size_t eol = ply.find('\n', ply.find("format"));
  ply.insert(eol + 1,
             "comment station generic body version " + std::to_string(body::kGenericBodyVersion) + "\n");
  return ply;
}

int runGeneric(const GenericOptions& options, std::ostream& out, std::ostream& err) {
  auto log = logger("station");
  const body::GenericBody& generic = body::buildGenericBody();
  const std::filesystem::path dir(options.out);
  const std::string stem = "generic_body_v" + std::to_string(body::kGenericBodyVersion);
  if (options.check) {
    const body::BodyCheckReport report = body::checkGenericBody(generic);
    if (!report.ok()) {
      for (const std::string& p : report.problems)
        err << "station generic: check failed: " << p << "\n";
      return kExitFailure;
    }
  }
  const std::string obj = "# station generic body version " + std::to_string(body::kGenericBodyVersion) +
                          "\n" + encodeObj(generic.skin);
  const std::pair<std::string, std::string> files[] = {
      {stem + ".ply", versionedPly(generic.skin)},
      {stem + ".obj", obj},
      {stem + ".json", body::bodyStructureJson(generic)},
  };
  for (const auto& [name, data] : files) {
    if (Status s = writeFileAtomic(dir / name, data); !s) {
      err << "station generic: " << s.error().toString() << "\n";
      return exitCodeFor(s.error());
    }
    out << (dir / name).string() << "\n";
  }
  // The motion: a user BVH retargeted onto the H-Anim skeleton, or the built-in loop.
  Result<animation::Motion> motion = loadExportMotion(options.motion, options.fps, generic.jointCentres);
  if (!motion) {
    err << "station generic: " << motion.error().toString() << "\n";
    return exitCodeFor(motion.error());
  }
  const exporter::AvatarExport avatar = exporter::genericAvatar(&*motion);
  const std::pair<std::string, Status (*)(const std::filesystem::path&, const exporter::AvatarExport&)>
      exports[] = {
          {stem + ".wrl", [](const std::filesystem::path& p,
                             const exporter::AvatarExport& a) { return exporter::writeWrl(p, a); }},
          {stem + ".x3d", [](const std::filesystem::path& p,
                             const exporter::AvatarExport& a) { return exporter::writeX3d(p, a); }},
          {stem + ".glb", [](const std::filesystem::path& p,
                             const exporter::AvatarExport& a) { return exporter::writeGlb(p, a); }},
      };
  for (const auto& [name, write] : exports) {
    if (Status s = write(dir / name, avatar); !s) {
      err << "station generic: " << s.error().toString() << "\n";
      return exitCodeFor(s.error());
    }
    out << (dir / name).string() << "\n";
  }
  if (options.viewer) {
    auto fragment = embeddedViewer(avatar, {});
    if (!fragment) {
      err << "station generic: " << fragment.error().toString() << "\n";
      return exitCodeFor(fragment.error());
    }
    const std::filesystem::path path = dir / (stem + "_viewer.html");
    if (Status s = writeFileAtomic(path, standaloneViewerPage(*fragment)); !s) {
      err << "station generic: " << s.error().toString() << "\n";
      return exitCodeFor(s.error());
    }
    out << path.string() << "\n";
  }
  if (options.previews) {
    auto caster = RayCaster::build(generic.skin);
    if (!caster) {
      err << "station generic: " << caster.error().toString() << "\n";
      return exitCodeFor(caster.error());
    }
    const std::pair<const char*, double> views[] = {{"front", 0.0}, {"side", 90.0}, {"back", 180.0}};
    for (const auto& [name, angle] : views) {
      auto image = renderPreview(generic.skin, *caster, turntableView(angle, 500, 900, 18.0));
      if (!image) {
        err << "station generic: " << image.error().toString() << "\n";
        return exitCodeFor(image.error());
      }
      const std::filesystem::path path = dir / (stem + "_" + name + ".png");
      if (Status s = writePng(path, *image); !s) {
        err << "station generic: " << s.error().toString() << "\n";
        return exitCodeFor(s.error());
      }
      out << path.string() << "\n";
    }
  }
  log->info("generic body v{}: {} vertices, {} triangles written to {}", body::kGenericBodyVersion,
            generic.skin.vertexCount(), generic.skin.triangleCount(), dir.string());
  return kExitOk;
}

}  // namespace

void addGenericCommand(CLI::App& app, CommandAction& action) {
  auto options = std::make_shared<GenericOptions>();
  auto* cmd = app.add_subcommand(
      "generic", "write the generic structured H-Anim body (.wrl .x3d .glb, PLY, OBJ, structure JSON)");
  cmd->add_option("--out", options->out, "output directory (created if missing)")->required();
  cmd->add_option("--motion", options->motion,
                  "BVH clip to animate the exports with (default: built-in walk)");
  cmd->add_option("--fps", options->fps, "frame rate of the exported motion")->check(CLI::Range(1.0, 240.0));
  cmd->add_flag("--previews", options->previews, "also render front, side and back PNG previews");
  cmd->add_flag("--viewer", options->viewer, "also write a self-contained HTML page that plays it (X_ITE)");
  cmd->add_flag("!--no-check", options->check, "skip the closed-manifold / self-intersection check");
  cmd->callback([options, &action] {
    action = [options](std::ostream& out, std::ostream& err) { return runGeneric(*options, out, err); };
  });
}

}  // namespace station
