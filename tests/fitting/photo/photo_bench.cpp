// Photo-cloning quality and speed over every MakeHuman body of ../shared/data/bodies/makehuman (the
// presets of SOURCE.txt) in two postures, in the simulated booth's six photo cameras. Per body and pose:
// silhouette IoU of the avatar against the photo silhouette (front, left), joint centres against the true
// skeleton (H-Anim names), avatar -> truth surface distance (closest points, Embree), and the stage's time
// (median of $STATION_PHOTO_BENCH_RUNS runs, default 3). Writes one JSON per case and a summary to
// $STATION_PHOTO_BENCH_DIR (default
// ./photo_bench), plus a side-by-side PNG (photo | textured avatar preview) per case.
// Also per case: the fitted arms' shoulder abduction and elbow flexion against the true skeleton's, the
// surface distance per region and each joint's offset (fitted - true). $STATION_PHOTO_BENCH_POSES: "all"
// adds five arm postures (MakeHuman rest arms raised/lowered by -25..0 degrees, elbows bent 0..30 degrees,
// legs apart) to a_pose and arms_out, or a comma list of pose names; $STATION_PHOTO_BENCH_DIFF=1 writes
// silhouette difference PNGs (red: photo only, green: avatar only). Columns sil_ms (the silhouette
// extraction alone, the stage's floor) and time_ms (the whole stage) are printed side by side. The JSON also
// has iou_truth_mesh (the true body's silhouette against the photo's: the ceiling), silhouette_xor_by_region
// (where avatar and photo silhouettes differ, per body region) and turned_triangles (rest shape against the
// generic's); $STATION_PHOTO_BENCH_FIT_HANDS=0 runs without the wrist turn,
// $STATION_PHOTO_BENCH_FIT_SHOULDERS=0 without the shoulder-top fit. After the cases a second table: the
// joint mean with each joint's offset averaged over the other MakeHuman bodies in the same pose removed
// (leave-one-out; JSON joint_mean_bias_removed_mm, joint_error_bias_removed_mm), and both per joint.
// Usage: photo_bench [body,...]   (default: all six presets; "builtin" = the sim's procedural visitor)
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/fs.h"
#include "core/log.h"
#include "core/meshio/mesh_io.h"
#include "core/raycast/ray_caster.h"
#include "core/render/render.h"
#include "fitting/hanim/hanim.h"
#include "fitting/photo/photo_clone.h"
#include "sim/booth.h"
#include "tests/fitting/photo/arm_angles.h"
#include "tests/fitting/photo/booth_views.h"
#include "tests/fitting/photo/joint_bias.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

struct PoseCase {
  std::string name;
  std::vector<sim::JointRotation> rotations;
};

std::vector<PoseCase> poses() {
  // Arms raised or lowered from the MakeHuman rest pose, elbows bent forward, legs apart.
  auto arms = [&](const char* name, double shoulder, double elbow, double hip) {
    PoseCase c{name,
               {sim::singleRotation("l_shoulder", shoulder), sim::singleRotation("r_shoulder", shoulder)}};
    if (elbow != 0) {
      c.rotations.push_back(sim::singleRotation("l_elbow", elbow));
      c.rotations.push_back(sim::singleRotation("r_elbow", elbow));
    }
    if (hip != 0) {
      c.rotations.push_back(sim::singleRotation("l_hip", hip));
      c.rotations.push_back(sim::singleRotation("r_hip", hip));
    }
    return c;
  };
  std::vector<PoseCase> all = {{"a_pose", {}},
                               {"arms_out",
                                {sim::singleRotation("l_shoulder", 20), sim::singleRotation("r_shoulder", 20),
                                 sim::singleRotation("l_hip", 5), sim::singleRotation("r_hip", 5)}}};
  const char* env = std::getenv("STATION_PHOTO_BENCH_POSES");
  if (env && *env) {
    all.push_back(arms("abd_m25_el0", -25, 0, 0));
    all.push_back(arms("abd_m15_el15", -15, 15, 6));
    all.push_back(arms("abd_m5_el30", -5, 30, 0));
    all.push_back(arms("abd_0_el15", 0, 15, 8));
    all.push_back(arms("abd_m25_el30", -25, 30, 4));
    if (std::string(env) != "all") {
      std::vector<PoseCase> chosen;
      std::stringstream ss(env);
      for (std::string name; std::getline(ss, name, ',');)
        for (const PoseCase& c : all)
          if (c.name == name) chosen.push_back(c);
      return chosen;
    }
  }
  return all;
}

// Body regions by segment (joint index), for the surface and silhouette breakdowns.
const char* regionOf(int joint) {
  if ((joint >= 5 && joint <= 7) || (joint >= 11 && joint <= 13)) return "feet";
  if ((joint >= 2 && joint <= 4) || (joint >= 8 && joint <= 10)) return "legs";
  if (joint >= 20 && joint <= 22) return "head_neck";  // c4, c2, skull (clavicles, scapulae: torso)
  if ((joint >= 27 && joint <= 46) || joint >= 51) return "hands";  // 47, 48: right clavicle, scapula
  if (joint == 25 || joint == 26 || joint == 49 || joint == 50) return "arms";
  return "torso";
}
const char* const kRegions[] = {"head_neck", "torso", "arms", "hands", "legs", "feet"};

// Where the avatar's silhouette and the photo's differ, by body region: each avatar-only pixel counts for
// the region whose triangles cover it, each photo-only pixel for the region of the nearest avatar pixel
// (multi-source breadth-first search). Fractions of the union, so 1 - IoU = the sum over regions (plus
// "none": photo-only pixels with no avatar pixel within 200 px).
nlohmann::ordered_json xorByRegion(const body::GenericBody& generic, const Mesh& mesh,
                                   const CameraModel& camera, const ImageGray8& photo) {
  const int w = camera.width, h = camera.height;
  std::vector<int> label(static_cast<std::size_t>(w) * h, -1);
  for (int r = 0; r < 6; ++r) {
    Mesh part;
    part.positions = mesh.positions;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      if (std::string(regionOf(generic.triangleSegment[t])) == kRegions[r])
        part.triangles.push_back(mesh.triangles[t]);
    const ImageGray8 m = photo::meshSilhouette(part, camera);
    for (std::size_t i = 0; i < label.size(); ++i)
      if (m.data()[i] && label[i] < 0) label[i] = r;
  }
  std::vector<int> nearest = label, dist(label.size(), -1), queue;
  for (std::size_t i = 0; i < label.size(); ++i)
    if (label[i] >= 0) {
      dist[i] = 0;
      queue.push_back(static_cast<int>(i));
    }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int i = queue[q], x = i % w, y = i / w;
    if (dist[i] >= 200) continue;
    const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
    for (const auto& p : nb) {
      if (p[0] < 0 || p[1] < 0 || p[0] >= w || p[1] >= h) continue;
      const int j = p[1] * w + p[0];
      if (dist[j] >= 0) continue;
      dist[j] = dist[i] + 1;
      nearest[j] = nearest[i];
      queue.push_back(j);
    }
  }
  double avatarOnly[7] = {}, photoOnly[7] = {};
  std::size_t uni = 0;
  for (std::size_t i = 0; i < label.size(); ++i) {
    const bool a = label[i] >= 0, p = photo.data()[i] != 0;
    uni += a || p;
    if (a && !p) avatarOnly[label[i]] += 1;
    if (p && !a) photoOnly[nearest[i] >= 0 ? nearest[i] : 6] += 1;
  }
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  const double u = std::max<std::size_t>(1, uni);
  for (int r = 0; r < 7; ++r) {
    const char* name = r < 6 ? kRegions[r] : "none";
    j[name] = {{"avatar_only", std::round(1e5 * avatarOnly[r] / u) / 1e5},
               {"photo_only", std::round(1e5 * photoOnly[r] / u) / 1e5}};
  }
  return j;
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
  if (std::getenv("STATION_LOG")) (void)setupLogging({});  // $STATION_LOG=debug: the stage's own log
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
  // Per summary entry: its JSON file's stem (empty for errors) and the joints' offsets (fitted - true, m).
  std::vector<std::string> stems;
  std::vector<std::map<std::string, Vec3>> offsets;
  std::printf("%-18s %-14s %7s %7s %9s %9s %9s %8s %7s %6s %6s %7s %7s %7s %7s %7s  %s\n", "body", "pose",
              "IoU_f", "IoU_s", "joint_mm", "surf_mm", "surf95_mm", "time_ms", "sil_ms", "abd_e", "flx_e",
              "head_mm", "head95", "neck_mm", "IoU_ff", "IoU_fs", "warnings");
  for (const std::string& bodyName : bodies) {
    for (const PoseCase& pose : poses()) {
      if (bodyName == "builtin" && pose.name != "a_pose") continue;  // the builtin visitor has one pose
      sim::SimOptions o;
      // "builtin": the simulated booth's procedural visitor (the demo's), in its own A-pose only.
      o.body.source = bodyName == "builtin" ? sim::BodySource::kBuiltin : sim::BodySource::kMakeHuman;
      o.body.makehumanDir = skel->parent_path();
      o.body.makehumanPreset = bodyName;
      if (bodyName != "builtin") o.body.pose = pose.rotations;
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
        stems.emplace_back();
        offsets.emplace_back();
        continue;
      }
      auto views = photo::testing::viewsOf(**booth);
      // STATION_PHOTO_BENCH_NO_FACE=1: without the face views (the head is fitted to the body views).
      if (std::getenv("STATION_PHOTO_BENCH_NO_FACE"))
        std::erase_if(views, [](const photo::PhotoView& v) { return v.name.rfind("face_", 0) == 0; });
      std::vector<double> times;
      Result<photo::PhotoCloneResult> result = Error(ErrorCode::kInternal, "not run");
      const char* runsEnv = std::getenv("STATION_PHOTO_BENCH_RUNS");
      const int runs = std::max(1, runsEnv ? std::atoi(runsEnv) : 3);
      for (int k = 0; k < runs; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        photo::PhotoOptions cloneOptions;
        if (const char* ff = std::getenv("STATION_PHOTO_BENCH_FIT_FACE"))
          cloneOptions.fitFace = std::string(ff) != "0";
        if (const char* fh = std::getenv("STATION_PHOTO_BENCH_FIT_HANDS"))
          cloneOptions.fitHands = std::string(fh) != "0";
        if (const char* fs = std::getenv("STATION_PHOTO_BENCH_FIT_SHOULDERS"))
          cloneOptions.fitShoulderTops = std::string(fs) != "0";
        result = photo::photoClone(generic, views, cloneOptions);
        times.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        if (!result) break;
      }
      if (!result) {
        j["error"] = result.error().message();
        std::printf("%-18s %-9s photoClone error: %s\n", bodyName.c_str(), pose.name.c_str(),
                    result.error().message().c_str());
        summary.push_back(j);
        stems.emplace_back();
        offsets.emplace_back();
        continue;
      }
      std::sort(times.begin(), times.end());
      const double timeMs = times[times.size() / 2];
      auto mesh = avatar::captureMesh(generic, result->body);
      if (!mesh) return 1;
      // Silhouette IoU against each photo silhouette.
      std::map<std::string, double> iou, iouTruth;
      nlohmann::ordered_json xorRegions = nlohmann::ordered_json::object(),
                             truthXor = nlohmann::ordered_json::object();
      for (const photo::ViewSilhouette& s : result->silhouettes) {
        for (const photo::PhotoView& v : views) {
          if (photo::canonicalViewName(v.name) != s.view) continue;
          const ImageGray8 fittedMask = photo::meshSilhouette(*mesh, v.camera);
          iou[s.view] = photo::maskIoU(fittedMask, s.mask);
          if (s.view == "front" || s.view == "left") {
            // The ceiling: the true body's own silhouette against the photo's (mask extraction, pixels).
            const ImageGray8 truthMask = photo::meshSilhouette((*booth)->body().mesh, v.camera);
            iouTruth[s.view] = photo::maskIoU(truthMask, s.mask);
            std::size_t truthOnly = 0, photoOnly = 0, uni = 0;
            for (std::size_t i = 0; i < truthMask.size(); ++i) {
              const bool a = truthMask.data()[i] != 0, b = s.mask.data()[i] != 0;
              truthOnly += a && !b;
              photoOnly += b && !a;
              uni += a || b;
            }
            if (auto rd = renderDepth((*booth)->body().mesh, (*booth)->caster(), v.camera)) {
              ImageGray8 rm(v.camera.width, v.camera.height, 1, 0);
              for (std::size_t i = 0; i < rm.size(); ++i)
                rm.data()[i] = rd->depthMetres.data()[i] > 0 ? 255 : 0;
              iouTruth[s.view + "_raycast"] = photo::maskIoU(rm, s.mask);
            }
            truthXor[s.view] = {{"truth_only", double(truthOnly) / std::max<std::size_t>(1, uni)},
                                {"photo_only", double(photoOnly) / std::max<std::size_t>(1, uni)}};
            xorRegions[s.view] = xorByRegion(generic, *mesh, v.camera, s.mask);
          }
          if (std::getenv("STATION_PHOTO_BENCH_DIFF") &&
              (s.view == "front" || s.view == "left" || s.view == "right" || s.view == "face_front" ||
               s.view == "face_side")) {
            // Red: photo silhouette only, green: avatar only, grey: both.
            ImageRgb8 diff(s.mask.width(), s.mask.height(), 3, 0);
            for (int y = 0; y < diff.height(); ++y)
              for (int x = 0; x < diff.width(); ++x) {
                const bool a = s.mask.at(x, y) != 0, b = fittedMask.at(x, y) != 0;
                diff.at(x, y, 0) = a ? (b ? 128 : 255) : 0;
                diff.at(x, y, 1) = b ? (a ? 128 : 255) : 0;
                diff.at(x, y, 2) = a && b ? 128 : 0;
              }
            (void)writePng(outDir / ("diff_" + bodyName + "_" + pose.name + "_" + s.view + ".png"), diff);
          }
        }
      }
      // Joint centres.
      std::map<std::string, Vec3> fitted;
      for (const photo::SkeletonPoint& p : result->features.skeleton)
        fitted[p.name] = p.position;
      double jointSum = 0;
      int jointCount = 0;
      nlohmann::ordered_json joints = nlohmann::ordered_json::object();
      nlohmann::ordered_json jointOffsets = nlohmann::ordered_json::object();  // fitted - true, mm
      std::map<std::string, Vec3> offset;
      for (const sim::NamedPoint& t : (*booth)->body().joints) {
        auto it = fitted.find(t.name);
        if (it == fitted.end()) continue;
        offset[t.name] = it->second - t.position;
        const double e = (it->second - t.position).norm();
        joints[t.name] = std::round(e * 1e4) / 10.0;
        const Vec3 off = 1000.0 * (it->second - t.position);
        jointOffsets[t.name] = {std::round(off.x()), std::round(off.y()), std::round(off.z())};
        jointSum += e;
        ++jointCount;
      }
      // Arm posture: the fitted skeleton's arm angles against the true ones.
      std::map<std::string, Vec3> truthJoints;
      for (const sim::NamedPoint& t : (*booth)->body().joints)
        truthJoints[t.name] = t.position;
      nlohmann::ordered_json arms = nlohmann::ordered_json::object();
      double worstAbd = 0, worstFlex = 0;
      for (int side : {1, -1}) {
        const auto ta = photo::testing::armAngles(truthJoints, side);
        const auto fa = photo::testing::armAngles(fitted, side);
        if (!ta || !fa) continue;
        arms[side > 0 ? "left" : "right"] = {{"true_abduction_deg", ta->abductionDeg},
                                             {"fitted_abduction_deg", fa->abductionDeg},
                                             {"true_flexion_deg", ta->flexionDeg},
                                             {"fitted_flexion_deg", fa->flexionDeg}};
        worstAbd = std::max(worstAbd, std::abs(ta->abductionDeg - fa->abductionDeg));
        worstFlex = std::max(worstFlex, std::abs(ta->flexionDeg - fa->flexionDeg));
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
      // Mean distance per region (segments by joint: head/neck, torso, arms, hands, legs, feet).
      std::map<std::string, std::pair<double, int>> regions;
      for (std::size_t seg = 0; seg < generic.segments.size(); ++seg) {
        for (std::uint32_t v : generic.segments[seg].vertices) {
          if (!cps[v].found()) continue;
          auto& acc = regions[regionOf(static_cast<int>(seg))];
          acc.first += cps[v].distance;
          acc.second += 1;
        }
      }
      nlohmann::ordered_json regionMm = nlohmann::ordered_json::object();
      for (const auto& [name, acc] : regions)
        regionMm[name] = std::round(10000.0 * acc.first / std::max(1, acc.second)) / 10.0;
      // The head fit's own regions: the skull segment (head) and c4 + c2 (neck), mean and p95.
      auto segmentStats = [&](std::initializer_list<int> segs) {
        std::vector<double> e;
        for (int seg : segs)
          for (std::uint32_t v : generic.segments[seg].vertices)
            if (cps[v].found()) e.push_back(cps[v].distance);
        std::sort(e.begin(), e.end());
        double m = 0;
        for (double x : e)
          m += x;
        m /= std::max<std::size_t>(1, e.size());
        const double q = e.empty() ? 0.0 : e[static_cast<std::size_t>(0.95 * (e.size() - 1))];
        return std::pair<double, double>(1000.0 * m, 1000.0 * q);
      };
      const auto headStats = segmentStats({22}), neckStats = segmentStats({20, 21});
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
      // Structure: rest-shape triangles turned over against the generic body's, by region.
      {
        const std::vector<std::uint8_t> turned =
            turnedTriangles(generic.skin.triangles, generic.skin.positions, result->body.restPositions);
        nlohmann::ordered_json byRegion = nlohmann::ordered_json::object();
        std::size_t total = 0;
        for (std::size_t t = 0; t < turned.size(); ++t) {
          if (!turned[t]) continue;
          ++total;
          const std::string r = std::string(hanim::joints()[generic.triangleSegment[t]].name);
          byRegion[r] = byRegion.value(r, 0) + 1;
        }
        j["turned_triangles"] = total;
        j["turned_triangles_by_segment"] = byRegion;
      }
      j["iou_truth_mesh"] = iouTruth;
      j["truth_mesh_xor"] = truthXor;
      j["silhouette_xor_by_region"] = xorRegions;
      j["joint_mean_mm"] = jointMean * 1000.0;
      j["joint_error_mm"] = joints;
      j["joint_offset_mm"] = jointOffsets;
      j["surface_mean_mm"] = mean * 1000.0;
      j["surface_p95_mm"] = p95 * 1000.0;
      j["surface_region_mean_mm"] = regionMm;
      j["head_mean_mm"] = headStats.first;
      j["head_p95_mm"] = headStats.second;
      j["neck_mean_mm"] = neckStats.first;
      j["neck_p95_mm"] = neckStats.second;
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
      j["arms"] = arms;
      j["arm_abduction_error_deg"] = worstAbd;
      j["elbow_flexion_error_deg"] = worstFlex;
      j["warnings"] = result->warnings;
      j["targets"] = {{"iou", 0.97}, {"joint_mean_mm", 25}, {"surface_mean_mm", 12}, {"time_ms", 300}};
      const std::string stem = "photo_" + bodyName + "_" + pose.name;
      // STATION_PHOTO_BENCH_MESH=1: the avatar (capture pose) and the true body as PLY, for analysis.
      if (std::getenv("STATION_PHOTO_BENCH_MESH")) {
        (void)writePly(outDir / (stem + "_avatar.ply"), *mesh);
        (void)writePly(outDir / (stem + "_truth.ply"), (*booth)->body().mesh);
        std::string segments;  // the generic body's segment (joint index) per avatar vertex, one a line
        for (const auto& cell : generic.grid)
          segments += std::to_string(cell.segment) + "\n";
        (void)writeFileAtomic(outDir / "avatar_segments.txt", segments);
      }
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
      if (std::getenv("STATION_PHOTO_BENCH_HEAD")) {
        // Head close-ups, 2 x 2: face_front photo | avatar (textured) from face_front, then face_side.
        ImageRgb8 strip;
        if (caster) {
          for (const photo::PhotoView& v : views) {
            if (v.name != "face_front" && v.name != "face_side") continue;
            RenderOptions ro;
            if (std::string(std::getenv("STATION_PHOTO_BENCH_HEAD")) != "plain")
              ro.texture = &result->texture;
            auto shot = renderRgb(textured, *caster, v.camera, ro);
            if (!shot) continue;
            const ImageRgb8 row = sideBySide(resizeToHeight(v.image, 0, v.image.width(), 480),
                                             resizeToHeight(*shot, 0, shot->width(), 480));
            if (strip.empty()) {
              strip = row;
              continue;
            }
            ImageRgb8 both(row.width(), strip.height() + row.height(), 3, 255);
            for (int y = 0; y < both.height(); ++y)
              for (int x = 0; x < both.width(); ++x)
                for (int c = 0; c < 3; ++c)
                  both.at(x, y, c) =
                      y < strip.height() ? strip.at(x, y, c) : row.at(x, y - strip.height(), c);
            strip = both;
          }
        }
        if (!strip.empty()) (void)writePng(outDir / ("head_" + stem + ".png"), strip);
      }
      std::printf(
          "%-18s %-14s %7.4f %7.4f %9.1f %9.1f %9.1f %8.0f %7.0f %6.1f %6.1f %7.1f %7.1f %7.1f %7.4f %7.4f  "
          "%zu\n",
          bodyName.c_str(), pose.name.c_str(), iou["front"], iou["left"], jointMean * 1000.0, mean * 1000.0,
          p95 * 1000.0, timeMs, result->timings.silhouettes, worstAbd, worstFlex, headStats.first,
          headStats.second, neckStats.first, iou["face_front"], iou["face_side"], result->warnings.size());
      std::fflush(stdout);
      summary.push_back(j);
      stems.push_back(stem);
      offsets.push_back(std::move(offset));
    }
  }
  // Joint centres with the skeletons' conventions removed (joint_bias.h): each joint's offset averaged over
  // the other MakeHuman bodies in the same pose is subtracted. Not for the builtin visitor (its skeleton has
  // other conventions).
  std::map<std::string, std::pair<double, int>> perJointRaw, perJointBias;
  double rawSum = 0, biasSum = 0;
  int biasCases = 0;
  std::printf("\n%-18s %-14s %9s %9s   joints: raw and with the leave-one-out per-joint offset removed\n",
              "body", "pose", "joint_mm", "-bias_mm");
  for (std::size_t c = 0; c < summary.size(); ++c) {
    if (stems[c].empty() || summary[c]["body"] == "builtin") continue;
    std::vector<const std::map<std::string, Vec3>*> others;
    for (std::size_t o = 0; o < summary.size(); ++o)
      if (!stems[o].empty() && summary[o]["body"] != "builtin" && summary[o]["body"] != summary[c]["body"] &&
          summary[o]["pose"] == summary[c]["pose"])
        others.push_back(&offsets[o]);
    const photo::testing::BiasRemoved b = photo::testing::biasRemoved(offsets[c], others);
    if (b.perJoint.empty()) continue;
    nlohmann::ordered_json byJoint = nlohmann::ordered_json::object();
    for (const auto& [name, e] : b.perJoint) {
      byJoint[name] = std::round(e * 1e4) / 10.0;
      perJointRaw[name].first += offsets[c][name].norm();
      perJointRaw[name].second += 1;
      perJointBias[name].first += e;
      perJointBias[name].second += 1;
    }
    summary[c]["joint_mean_bias_removed_mm"] = 1000.0 * b.mean;
    summary[c]["joint_error_bias_removed_mm"] = byJoint;
    rawSum += summary[c]["joint_mean_mm"].get<double>();
    biasSum += 1000.0 * b.mean;
    ++biasCases;
    std::printf("%-18s %-14s %9.1f %9.1f\n", summary[c]["body"].get<std::string>().c_str(),
                summary[c]["pose"].get<std::string>().c_str(), summary[c]["joint_mean_mm"].get<double>(),
                1000.0 * b.mean);
  }
  if (biasCases > 0) {
    std::printf("%-33s %9.1f %9.1f   (mean over %d cases)\nper joint, mm (raw / -bias):", "mean",
                rawSum / biasCases, biasSum / biasCases, biasCases);
    for (const auto& [name, acc] : perJointRaw)
      std::printf(" %s %.0f/%.0f", name.c_str(), 1000.0 * acc.first / acc.second,
                  1000.0 * perJointBias[name].first / perJointBias[name].second);
    std::printf("\n");
  }
  for (std::size_t c = 0; c < summary.size(); ++c)
    if (!stems[c].empty()) (void)writeFileAtomic(outDir / (stems[c] + ".json"), summary[c].dump(2) + "\n");
  (void)writeFileAtomic(outDir / "photo_bench.json", summary.dump(2) + "\n");
  std::printf("wrote %s\n", (outDir / "photo_bench.json").c_str());
  return 0;
}

}  // namespace
}  // namespace station

int main(int argc, char** argv) {
  return station::run(argc, argv);
}
