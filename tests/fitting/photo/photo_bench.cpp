// Photo-cloning quality and speed over every MakeHuman body of ../shared/data/bodies/makehuman (the
// presets of SOURCE.txt) in two postures, in the simulated booth's six photo cameras. Per body and pose:
// silhouette IoU of the avatar against the photo silhouette (front, left), joint centres against the true
// skeleton (H-Anim names), avatar -> truth surface distance (closest points, Embree), and the stage's time
// (median of $STATION_PHOTO_BENCH_RUNS runs, default 3). Writes one JSON per case and a summary to
// $STATION_PHOTO_BENCH_DIR (default
// ./photo_bench), plus a side-by-side PNG (photo | textured avatar preview) per case.
// Usage: photo_bench [body,...]   (default: all six presets)
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/fs.h"
#include "core/raycast/ray_caster.h"
#include "core/render/render.h"
#include "fitting/photo/photo_clone.h"
#include "sim/booth.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

struct PoseCase {
  std::string name;
  std::vector<sim::JointRotation> rotations;
};

std::vector<PoseCase> poses() {
  auto single = [](const char* joint, double deg) {
    sim::JointRotation r;
    r.joint = joint;
    r.single = true;
    r.angleDeg = deg;
    return r;
  };
  return {{"a_pose", {}},
          {"arms_out",
           {single("l_shoulder", 20), single("r_shoulder", 20), single("l_hip", 5), single("r_hip", 5)}}};
}

// The photo views of a booth.
std::vector<photo::PhotoView> viewsOf(const sim::SimBooth& b) {
  std::vector<photo::PhotoView> views;
  for (std::size_t i = 0; i < b.rig().photos.size(); ++i) {
    photo::PhotoView v;
    v.name = b.rig().photos[i].name;
    v.camera = b.rig().photos[i].camera;
    v.image = **b.photo(i);
    v.plate = *b.backgroundPlate(i);
    views.push_back(std::move(v));
  }
  return views;
}

// Nearest-neighbour resize of an RGB image to a given height (for the side-by-side PNG).
ImageRgb8 resizeToHeight(const ImageRgb8& img, int x0, int x1, int height) {
  const double s = static_cast<double>(img.height()) / height;
  const int width = static_cast<int>((x1 - x0) / s);
  ImageRgb8 out(width, height, 3, 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c)
        out.at(x, y, c) = img.at(std::min(img.width() - 1, x0 + static_cast<int>(x * s)),
                                 std::min(img.height() - 1, static_cast<int>(y * s)), c);
  return out;
}

ImageRgb8 sideBySide(const ImageRgb8& a, const ImageRgb8& b) {
  ImageRgb8 out(a.width() + b.width(), std::max(a.height(), b.height()), 3, 255);
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      for (int c = 0; c < 3; ++c)
        out.at(x, y, c) = a.at(x, y, c);
  for (int y = 0; y < b.height(); ++y)
    for (int x = 0; x < b.width(); ++x)
      for (int c = 0; c < 3; ++c)
        out.at(a.width() + x, y, c) = b.at(x, y, c);
  return out;
}

int run(int argc, char** argv) {
  const auto skel = testing::sharedDataFile("bodies/makehuman/default.mhskel");
  if (!skel) {
    std::printf("photo_bench: shared data bodies/makehuman not found (set STATION_DATA_DIR); skipped\n");
    return 0;
  }
  std::vector<std::string> bodies = {
      "base", "male_average", "female_average", "male_heavy_short", "female_slim_tall", "female_heavy"};
  if (argc > 1) {
    bodies.clear();
    std::stringstream ss(argv[1]);
    for (std::string b; std::getline(ss, b, ',');)
      bodies.push_back(b);
  }
  const char* dirEnv = std::getenv("STATION_PHOTO_BENCH_DIR");
  const std::filesystem::path outDir = dirEnv ? dirEnv : "photo_bench";
  std::filesystem::create_directories(outDir);
  const body::GenericBody& generic = body::buildGenericBody();
  nlohmann::ordered_json summary = nlohmann::ordered_json::array();
  std::printf("%-18s %-9s %7s %7s %9s %9s %9s %8s  %s\n", "body", "pose", "IoU_f", "IoU_s", "joint_mm",
              "surf_mm", "surf95_mm", "time_ms", "warnings");
  for (const std::string& bodyName : bodies) {
    for (const PoseCase& pose : poses()) {
      sim::SimOptions o;
      o.body.source = sim::BodySource::kMakeHuman;
      o.body.makehumanDir = skel->parent_path();
      o.body.makehumanPreset = bodyName;
      o.body.pose = pose.rotations;
      o.rig.preset = sim::RigPreset::kNone;
      o.rig.extraHeads.push_back(sim::makeHead("probe", {0, 1, 2.5}, {0, 1, 0}, 64, 48, 58, 0.4, 4.0));
      // The default framing (3 m, 1.75 m) cuts the near foot of wide-stanced bodies in the side views and
      // the head of female_slim_tall (1.86 m): the bench frames 2.2 m from 5 m.
      o.rig.photoDistanceMetres = 5.0;
      o.rig.bodyHeightMetres = 2.2;
      auto booth = sim::SimBooth::create(o);
      nlohmann::ordered_json j;
      j["body"] = bodyName;
      j["pose"] = pose.name;
      if (!booth) {
        j["error"] = booth.error().message();
        std::printf("%-18s %-9s booth error: %s\n", bodyName.c_str(), pose.name.c_str(),
                    booth.error().message().c_str());
        summary.push_back(j);
        continue;
      }
      const auto views = viewsOf(**booth);
      std::vector<double> times;
      Result<photo::PhotoCloneResult> result = Error(ErrorCode::kInternal, "not run");
      const char* runsEnv = std::getenv("STATION_PHOTO_BENCH_RUNS");
      const int runs = std::max(1, runsEnv ? std::atoi(runsEnv) : 3);
      for (int k = 0; k < runs; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        result = photo::photoClone(generic, views, photo::PhotoOptions{});
        times.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        if (!result) break;
      }
      if (!result) {
        j["error"] = result.error().message();
        std::printf("%-18s %-9s photoClone error: %s\n", bodyName.c_str(), pose.name.c_str(),
                    result.error().message().c_str());
        summary.push_back(j);
        continue;
      }
      std::sort(times.begin(), times.end());
      const double timeMs = times[times.size() / 2];
      auto mesh = avatar::captureMesh(generic, result->body);
      if (!mesh) return 1;
      // Silhouette IoU against each photo silhouette.
      std::map<std::string, double> iou;
      for (const photo::ViewSilhouette& s : result->silhouettes) {
        for (const photo::PhotoView& v : views) {
          if (photo::canonicalViewName(v.name) != s.view) continue;
          iou[s.view] = photo::maskIoU(photo::meshSilhouette(*mesh, v.camera), s.mask);
        }
      }
      // Joint centres.
      std::map<std::string, Vec3> fitted;
      for (const photo::SkeletonPoint& p : result->features.skeleton)
        fitted[p.name] = p.position;
      double jointSum = 0;
      int jointCount = 0;
      nlohmann::ordered_json joints = nlohmann::ordered_json::object();
      for (const sim::NamedPoint& t : (*booth)->body().joints) {
        auto it = fitted.find(t.name);
        if (it == fitted.end()) continue;
        const double e = (it->second - t.position).norm();
        joints[t.name] = std::round(e * 1e4) / 10.0;
        jointSum += e;
        ++jointCount;
      }
      // Avatar -> truth surface distance at every avatar vertex.
      std::vector<Eigen::Vector3f> pts;
      for (const Vec3& p : mesh->positions)
        pts.push_back(p.cast<float>());
      std::vector<ClosestPoint> cps(pts.size());
      (*booth)->caster().closestPoints(pts, 1.0f, cps);
      std::vector<double> d;
      for (const ClosestPoint& c : cps)
        if (c.found()) d.push_back(c.distance);
      std::sort(d.begin(), d.end());
      double mean = 0;
      for (double x : d)
        mean += x;
      mean /= std::max<std::size_t>(1, d.size());
      const double p95 = d.empty() ? 0.0 : d[static_cast<std::size_t>(0.95 * (d.size() - 1))];
      const double jointMean = jointCount ? jointSum / jointCount : 0.0;
      j["iou"] = iou;
      j["iou_front"] = iou["front"];
      j["iou_side"] = iou["left"];
      j["joint_mean_mm"] = jointMean * 1000.0;
      j["joint_error_mm"] = joints;
      j["surface_mean_mm"] = mean * 1000.0;
      j["surface_p95_mm"] = p95 * 1000.0;
      j["time_ms_median"] = timeMs;
      j["runs"] = runs;
      j["timings_ms"] = {{"silhouettes", result->timings.silhouettes},
                         {"features", result->timings.features},
                         {"shape", result->timings.shape},
                         {"face", result->timings.face},
                         {"texture", result->timings.texture},
                         {"total", result->timings.total}};
      const photo::Posture& q = result->features.posture;
      j["posture_deg"] = {q.lShoulderAbductionDeg, q.rShoulderAbductionDeg, q.lElbowFlexionDeg,
                          q.rElbowFlexionDeg,      q.lHipAbductionDeg,      q.rHipAbductionDeg};
      j["warnings"] = result->warnings;
      j["targets"] = {{"iou", 0.97}, {"joint_mean_mm", 25}, {"surface_mean_mm", 12}, {"time_ms", 300}};
      const std::string stem = "photo_" + bodyName + "_" + pose.name;
      (void)writeFileAtomic(outDir / (stem + ".json"), j.dump(2) + "\n");
      // Side by side: the front photo (cropped to the body) and the textured avatar preview.
      // Per-corner UVs (the atlas has seams): one vertex per triangle corner, normals from the welded mesh.
      Mesh textured;
      for (std::size_t t = 0; t < mesh->triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t v = mesh->triangles[t][k];
          textured.positions.push_back(mesh->positions[v]);
          textured.normals.push_back(mesh->normals[v]);
          textured.uvs.push_back(generic.cornerUvs[3 * t + k]);
        }
        const auto b = static_cast<std::uint32_t>(3 * t);
        textured.triangles.push_back(Tri(b, b + 1, b + 2));
      }
      PreviewOptions po;
      po.tileWidth = 260;
      po.tileHeight = 420;
      po.viewAnglesDeg = {0, 90};
      po.render.texture = &result->texture;
      auto caster = RayCaster::build(textured);
      if (caster) {
        auto preview = renderPreview(textured, *caster, po);
        const ImageRgb8& front = views.front().image;
        if (preview) {
          const ImageRgb8 crop =
              resizeToHeight(front, front.width() / 4, 3 * front.width() / 4, po.tileHeight);
          (void)writePng(outDir / (stem + ".png"), sideBySide(crop, *preview));
        }
      }
      std::printf("%-18s %-9s %7.4f %7.4f %9.1f %9.1f %9.1f %8.0f  %zu\n", bodyName.c_str(),
                  pose.name.c_str(), iou["front"], iou["left"], jointMean * 1000.0, mean * 1000.0,
                  p95 * 1000.0, timeMs, result->warnings.size());
      std::fflush(stdout);
      summary.push_back(j);
    }
  }
  (void)writeFileAtomic(outDir / "photo_bench.json", summary.dump(2) + "\n");
  std::printf("wrote %s\n", (outDir / "photo_bench.json").c_str());
  return 0;
}

}  // namespace
}  // namespace station

int main(int argc, char** argv) {
  return station::run(argc, argv);
}
