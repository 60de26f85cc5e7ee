// `station render FILE... --out PNG`: front, side and back views of mesh files with our own renderer, so
// an operator (or an engineer) can look at a scan, a photo clone and a fitted avatar without a viewer.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/meshio/mesh_io.h"
#include "core/units.h"
#include "station/commands.h"
#include "station/exit_codes.h"
#include "station/previews.h"
#include "station/scoring.h"

namespace station {
namespace {

struct RenderCommandOptions {
  std::vector<std::string> files;
  std::string out;
  std::string units = "auto";
  std::string texture;
  int tileWidth = 400;
  int tileHeight = 600;
  std::vector<double> yRange;  // empty, or {lo, hi} in metres
  std::string heat;            // reference mesh: colour each file by its distance to it
  double heatFullScaleMm = 10;
};

// A mesh file scaled to metres (its unit detected from its height unless given). On failure the error goes to
// `err` after `prefix` and `code` is set: the reader's exit code, or a usage error when the unit cannot be
// told.
std::optional<Mesh> readMetres(const std::string& file, const std::string& units, const std::string& prefix,
                               std::ostream& err, int& code) {
  auto mesh = readMesh(file);
  if (!mesh) {
    err << prefix << mesh.error().toString() << "\n";
    code = exitCodeFor(mesh.error());
    return std::nullopt;
  }
  auto unit = resolveUnit(units, boundingBox(*mesh).sizes().y());
  if (!unit) {
    err << prefix << file << ": " << unit.error().message() << " (give --units m, dm, cm or mm)\n";
    code = kExitUsage;
    return std::nullopt;
  }
  const double k = metresPerUnit(*unit);
  for (Vec3& p : mesh->positions)
    p *= k;
  return std::move(*mesh);
}

// The triangles whose centroid lies in [lo, hi] (world height, metres), vertices compacted.
Mesh heightBand(const Mesh& mesh, double lo, double hi) {
  Mesh out;
  std::vector<std::int64_t> map(mesh.positions.size(), -1);
  for (const Tri& t : mesh.triangles) {
    const double y = (mesh.positions[t[0]].y() + mesh.positions[t[1]].y() + mesh.positions[t[2]].y()) / 3.0;
    if (y < lo || y > hi) continue;
    Tri n;
    for (int k = 0; k < 3; ++k) {
      if (map[t[k]] < 0) {
        map[t[k]] = static_cast<std::int64_t>(out.positions.size());
        out.positions.push_back(mesh.positions[t[k]]);
        if (mesh.hasColours()) out.colours.push_back(mesh.colours[t[k]]);
        if (mesh.hasUvs()) out.uvs.push_back(mesh.uvs[t[k]]);
      }
      n[k] = static_cast<std::uint32_t>(map[t[k]]);
    }
    out.triangles.push_back(n);
  }
  return out;
}

int runRender(const RenderCommandOptions& options, std::ostream& out, std::ostream& err) {
  std::optional<ImageRgb8> texture;
  if (!options.texture.empty()) {
    auto t = readImage8(options.texture);
    if (!t) {
      err << "station render: --texture: " << t.error().toString() << "\n";
      return exitCodeFor(t.error());
    }
    texture = std::move(*t);
  }
  int code = kExitOk;
  std::optional<Mesh> reference;
  if (!options.heat.empty()) {
    reference = readMetres(options.heat, options.units, "station render: --heat: ", err, code);
    if (!reference) return code;
  }
  std::vector<ImageRgb8> strips;
  for (const std::string& file : options.files) {
    auto mesh = readMetres(file, options.units, "station render: ", err, code);
    if (!mesh) return code;
    const Eigen::AlignedBox3d box = boundingBox(*mesh);
    if (reference) {
      // Error map: each vertex coloured by its distance to the reference surface (blue 0, red >= full scale).
      auto d = pointDistances(*mesh, *reference, 0.2);
      if (!d) {
        err << "station render: --heat " << options.heat << ": " << d.error().toString() << "\n";
        return exitCodeFor(d.error());
      }
      const std::vector<float> distances(d->begin(), d->end());
      mesh->colours = heatColours(distances, options.heatFullScaleMm / 1000.0);
    }
    Mesh shown =
        options.yRange.empty() ? std::move(*mesh) : heightBand(*mesh, options.yRange[0], options.yRange[1]);
    if (shown.empty()) {
      err << "station render: " << file << ": no triangle between heights " << options.yRange[0] << " and "
          << options.yRange[1] << " m (the mesh spans " << box.min().y() << " .. " << box.max().y()
          << " m)\n";
      return kExitUsage;
    }
    shown.normals = computeVertexNormals(shown);
    auto strip = turntableStrip(shown, options.tileWidth, options.tileHeight, texture ? &*texture : nullptr);
    if (!strip) {
      err << "station render: " << file << ": " << strip.error().toString() << "\n";
      return exitCodeFor(strip.error());
    }
    strips.push_back(std::move(*strip));
  }
  std::vector<const ImageRgb8*> parts;
  for (const ImageRgb8& s : strips)
    parts.push_back(&s);
  const Status written = writePng(options.out, sideBySide(parts));
  if (!written) {
    err << "station render: " << written.error().toString() << "\n";
    return exitCodeFor(written.error());
  }
  out << "wrote " << options.out << " (" << strips.size() << " file" << (strips.size() == 1 ? "" : "s")
      << ", front / side / back each)\n";
  return kExitOk;
}

}  // namespace

void addRenderCommand(CLI::App& app, CommandAction& action) {
  auto options = std::make_shared<RenderCommandOptions>();
  auto* cmd = app.add_subcommand(
      "render", "render mesh files (scan, photo clone, avatar) front / side / back into one PNG");
  cmd->add_option("files", options->files, "mesh files: .obj .ply .stl .wrl .wrz .x3d (one strip each)")
      ->required();
  cmd->add_option("--out", options->out, "PNG to write")->required();
  cmd->add_option("--units", options->units, "unit of the files: auto, m, dm, cm or mm")
      ->check(CLI::IsMember({"auto", "m", "dm", "cm", "mm"}));
  cmd->add_option("--texture", options->texture,
                  "texture atlas PNG for meshes with UVs (e.g. body/avatar.png)");
  cmd->add_option("--tile-width", options->tileWidth, "pixels per view")->check(CLI::Range(16, 4096));
  cmd->add_option("--tile-height", options->tileHeight, "pixels per view")->check(CLI::Range(16, 4096));
  cmd->add_option(
         "--y-range", options->yRange,
         "only the triangles between these two heights, metres (e.g. 1.2 1.8 for head and shoulders)")
      ->expected(2);
  cmd->add_option("--heat", options->heat,
                  "colour every file by its distance to this mesh (an error map: e.g. the avatar against "
                  "scan.ply or truth/reference.ply): blue 0, green half, red at --heat-max and beyond");
  cmd->add_option("--heat-max", options->heatFullScaleMm, "distance shown red, millimetres")
      ->check(CLI::Range(0.1, 1000.0));
  cmd->callback([options, &action] {
    action = [options](std::ostream& out, std::ostream& err) { return runRender(*options, out, err); };
  });
}

}  // namespace station
