// Renders the pictures in docs/generic-body: the generic body in its default pose (front, side, back) and
// frames of the salsa clip posed with linear blend skinning (front and side of each frame).
// Not part of the build; compile it against a build tree (see README.md in this folder):
//   render_generic_body OUT_DIR SALSA.bvh FRAME...      (frames at 30 fps after retargeting)

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/image.h"
#include "core/mesh.h"
#include "core/raycast/ray_caster.h"
#include "core/render/render.h"
#include "fitting/animation/bvh.h"
#include "fitting/animation/retarget.h"
#include "fitting/animation/skeleton.h"
#include "fitting/animation/skinning.h"
#include "fitting/body/generic_body.h"

namespace {

using namespace station;

// Writes one 500x900 view per azimuth, named STEM_VIEW.png; the key light turns with the camera.
bool writeViews(const Mesh& mesh, const std::filesystem::path& dir, const std::string& stem,
                const std::vector<std::pair<std::string, double>>& views) {
  auto caster = RayCaster::build(mesh);
  if (!caster) {
    std::fprintf(stderr, "%s\n", caster.error().toString().c_str());
    return false;
  }
  for (const auto& [name, angle] : views) {
    PreviewOptions preview;
    preview.viewAnglesDeg = {angle};
    preview.tileWidth = 500;
    preview.tileHeight = 900;
    preview.fovDeg = 18.0;
    preview.render.lightDirection =
        Eigen::AngleAxisd(angle * M_PI / 180.0, Eigen::Vector3d::UnitY()) * Eigen::Vector3d(0.3, 0.6, 0.75);
    auto image = renderPreview(mesh, *caster, preview);
    const std::filesystem::path path = dir / (stem + "_" + name + ".png");
    if (!image || !writePng(path, *image)) {
      std::fprintf(stderr, "failed to render %s\n", path.string().c_str());
      return false;
    }
    std::printf("%s\n", path.string().c_str());
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: render_generic_body OUT_DIR SALSA.bvh FRAME...\n");
    return 1;
  }
  const std::filesystem::path dir = argv[1];
  const body::GenericBody& b = body::buildGenericBody();
  const std::string stem = "generic_body_v" + std::to_string(b.version);
  if (!writeViews(b.skin, dir, stem, {{"front", 0.0}, {"side", 90.0}, {"back", 180.0}})) return 1;

  const animation::Skeleton skeleton = animation::hanimSkeletonWithCentres(b.jointCentres);
  const auto bvh = animation::loadBvh(argv[2]);
  if (!bvh) return std::fprintf(stderr, "%s\n", bvh.error().toString().c_str()), 1;
  animation::RetargetOptions options;
  options.fps = 30;
  const auto clip = animation::retargetBvh(*bvh, options, skeleton);
  if (!clip) return std::fprintf(stderr, "%s\n", clip.error().toString().c_str()), 1;
  std::vector<animation::SkinInfluence> influences(b.weights.size());
  for (std::size_t v = 0; v < b.weights.size(); ++v)
    for (int k = 0; k < body::kMaxInfluences; ++k)
      if (b.weights[v].joints[k] >= 0) {
        influences[v].joints[k] = static_cast<std::uint16_t>(b.weights[v].joints[k]);
        influences[v].weights[k] = b.weights[v].weights[k];
      }
  const animation::SkinBinding binding{b.skin.positions, b.skin.normals, influences, skeleton.centres};
  for (int i = 3; i < argc; ++i) {
    const std::size_t frame = std::strtoul(argv[i], nullptr, 10);
    if (frame >= clip->motion.frameCount) return std::fprintf(stderr, "frame %zu past the clip\n", frame), 1;
    std::vector<Eigen::Isometry3d> world;
    animation::evaluatePose(skeleton, clip->motion.frame(frame), clip->motion.rootTranslation[frame], world);
    animation::SkinnedVertices out;
    if (!animation::skin(binding, world, animation::SkinningMethod::kLinear, out)) return 1;
    Mesh posed = b.skin;
    posed.positions = out.positions;
    posed.normals = computeVertexNormals(posed);
    if (!writeViews(posed, dir, stem + "_salsa_" + std::to_string(frame), {{"front", 0.0}, {"side", 90.0}}))
      return 1;
  }
  return 0;
}
