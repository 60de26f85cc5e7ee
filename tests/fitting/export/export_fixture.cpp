// ctest fixture: writes the generic avatar's exports (.wrl, .x3d, .glb, posed .ply) with the built-in walk
// and, when a BVH is given, with that clip retargeted; the viewer checks then open these files.
// usage: export_fixture OUT_DIR [CLIP.bvh NAME]   exit 0 written, 1 failed

#include <cstdio>
#include <filesystem>
#include <string>

#include "fitting/animation/bvh.h"
#include "fitting/animation/default_motion.h"
#include "fitting/animation/retarget.h"
#include "fitting/export/export.h"

namespace {

using namespace station;

int fail(const std::string& what, const Error& error) {
  std::fprintf(stderr, "export_fixture: %s: %s\n", what.c_str(), error.toString().c_str());
  return 1;
}

int writeAll(const std::filesystem::path& dir, const animation::Motion& motion) {
  const exporter::AvatarExport avatar = exporter::genericAvatar(&motion);
  if (Status s = exporter::writeWrl(dir / "avatar.wrl", avatar); !s) return fail("wrl", s.error());
  if (Status s = exporter::writeX3d(dir / "avatar.x3d", avatar); !s) return fail("x3d", s.error());
  if (Status s = exporter::writeGlb(dir / "avatar.glb", avatar); !s) return fail("glb", s.error());
  // The same with a named pose (the exports of a session carry the capture pose so): frame 1/3 of the clip.
  animation::Motion pose;
  pose.name = "capture_pose";
  pose.joints = motion.joints;
  pose.frameCount = 1;
  const auto third = motion.frame(motion.frameCount / 3);
  pose.rotations.assign(third.begin(), third.end());
  pose.rootTranslation = {motion.rootTranslation[motion.frameCount / 3]};
  exporter::AvatarExport posed = avatar;
  posed.pose = &pose;
  if (Status s = exporter::writeGlb(dir / "avatar_pose.glb", posed); !s) return fail("glb pose", s.error());
  const double middle = 0.5 * motion.durationSeconds();
  if (Status s = exporter::writePosedMeshAt(dir / "avatar_posed.ply", avatar, middle); !s)
    return fail("ply", s.error());
  std::printf("export_fixture: wrote %s (%zu frames of '%s')\n", dir.string().c_str(), motion.frameCount,
              motion.name.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 4) {
    std::fprintf(stderr, "usage: export_fixture OUT_DIR [CLIP.bvh NAME]\n");
    return 1;
  }
  const std::filesystem::path out = argv[1];
  const Result<animation::Motion> walk = animation::defaultMotion();
  if (!walk) return fail("default motion", walk.error());
  if (int rc = writeAll(out / "walk", *walk)) return rc;
  if (argc == 4) {
    const Result<animation::Bvh> bvh = animation::loadBvh(argv[2]);
    if (!bvh) return fail(argv[2], bvh.error());
    animation::RetargetOptions options;
    options.fps = 30;  // 120 fps capture is more keys than any viewer needs
    const Result<animation::RetargetResult> clip = animation::retargetBvh(*bvh, options);
    if (!clip) return fail(std::string("retarget ") + argv[2], clip.error());
    if (int rc = writeAll(out / argv[3], clip->motion)) return rc;
  }
  return 0;
}
