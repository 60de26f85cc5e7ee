// bench_refine: quality and speed of refinement + post-processing + measurement, one JSON per body.
//
// For every MakeHuman preset and a few poses the simulated booth (towers8x2) provides the truth body and
// joints. The scan is the truth surface as the rig sees it: triangles no range head sees within the
// structured-light grazing limit are holes, vertices get axial noise of a fused scan, confidence from the
// best incidence. The starting body stands in for a photo clone: generic body scaled to the stature, bone
// lengths and girths from the truth joints and sections (+-2-3 % and ~1.5 cm / 3 degree perturbation), posed
// from the truth joint directions. The algorithm never sees the truth; only this set-up and the evaluation
// do.
//
//   bench_refine [--out DIR] [--docs DIR] [--presets a,b,..] [--poses N] [--no-timing]
//                [--no-salsa]   (scans not from the simulator: tools/bench_external.py)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/log.h"
#include "core/meshio/mesh_io.h"
#include "core/parallel.h"
#include "core/raycast/ray_caster.h"
#include "core/render/render.h"
#include "core/units.h"
#include "fitting/animation/bvh.h"
#include "fitting/animation/retarget.h"
#include "fitting/avatar/motion_check.h"
#include "fitting/hanim/hanim.h"
#include "fitting/measure/measure.h"
#include "fitting/post/post.h"
#include "fitting/refine/refine.h"
#include "fitting/refine/stages.h"
#include "sim/booth.h"
#include "tests/support/subdivide.h"
#include "tests/support/test_data.h"

namespace fs = std::filesystem;
using namespace station;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

struct Stats {
  double mean = 0, rms = 0, p95 = 0, max = 0;
  std::size_t count = 0;
};
Stats stats(std::vector<double> d) {
  Stats s;
  s.count = d.size();
  if (d.empty()) return s;
  for (double x : d) {
    s.mean += x;
    s.rms += x * x;
    s.max = std::max(s.max, x);
  }
  s.mean /= static_cast<double>(d.size());
  s.rms = std::sqrt(s.rms / static_cast<double>(d.size()));
  const std::size_t k =
      std::min(d.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(d.size())));
  std::nth_element(d.begin(), d.begin() + k, d.end());
  s.p95 = d[k];
  return s;
}
json statsJson(const Stats& s) {
  return {{"mean_mm", 1e3 * s.mean},
          {"rms_mm", 1e3 * s.rms},
          {"p95_mm", 1e3 * s.p95},
          {"max_mm", 1e3 * s.max},
          {"count", s.count}};
}

// ---------------------------------------------------------------------------------------------------------
// The scan: what the rig sees of the truth surface.
struct Scan {
  Mesh mesh;
  std::vector<float> confidence;
  std::vector<std::uint8_t> observed;  // per truth triangle
};

Result<Scan> makeScan(const sim::SimBooth& booth, std::uint64_t seed) {
  const Mesh& truth = booth.body().mesh;
  std::vector<float> bestCos(truth.triangles.size(), 0.0f), range(truth.triangles.size(), 3.0f);
  for (std::size_t h = 0; h < booth.rig().heads.size(); ++h) {
    STATION_ASSIGN_OR_RETURN(auto render, booth.idealRender(h));
    for (int y = 0; y < render->triangle.height(); ++y) {
      for (int x = 0; x < render->triangle.width(); ++x) {
        const std::uint32_t t = render->triangle.at(x, y);
        if (t == Hit::kNoHit || t >= truth.triangles.size() || render->backFace.at(x, y)) continue;
        const float c = render->cosIncidence.at(x, y);
        if (c > bestCos[t]) {
          bestCos[t] = c;
          range[t] = render->rangeMetres.at(x, y);
        }
      }
    }
  }
  const float cosFull = static_cast<float>(std::cos(78.0 * kPi / 180.0));   // structured-light grazing full
  const float cosStart = static_cast<float>(std::cos(62.0 * kPi / 180.0));  // grazing start
  Scan scan;
  scan.mesh.positions = truth.positions;
  scan.observed.assign(truth.triangles.size(), 0);
  std::vector<float> vCos(truth.positions.size(), 0.0f), vRange(truth.positions.size(), 1.3f);
  for (std::size_t t = 0; t < truth.triangles.size(); ++t) {
    if (bestCos[t] < cosFull) continue;
    scan.observed[t] = 1;
    scan.mesh.triangles.push_back(truth.triangles[t]);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = truth.triangles[t][k];
      if (bestCos[t] > vCos[v]) {
        vCos[v] = bestCos[t];
        vRange[v] = range[t];
      }
    }
  }
  const std::vector<Vec3f> normals = computeVertexNormals(truth);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  scan.confidence.resize(truth.positions.size());
  for (std::size_t v = 0; v < truth.positions.size(); ++v) {
    // Axial noise of one structured-light frame at this range, reduced by fusing ~16 overlapping samples.
    const double z = vRange[v];
    const double sigma = (0.0005 + 0.0025 * z * z) / 4.0;
    scan.mesh.positions[v] += gauss(rng) * sigma * normals[v].cast<double>();
    scan.confidence[v] = 0.2f + 0.8f * std::clamp((vCos[v] - cosFull) / (cosStart - cosFull), 0.0f, 1.0f);
  }
  scan.mesh.normals = computeVertexNormals(scan.mesh);
  return scan;
}

// ---------------------------------------------------------------------------------------------------------
// The photo-clone stand-in.
using Joints = std::map<std::string, Vec3>;

int jid(const char* name) {
  return *hanim::jointIndex(name);
}

bool inSubtree(int joint, int root) {
  return hanim::isAncestorOrSelf(root, joint);
}

// Stretches link (j -> child) of the rest shape by factor f along its axis: vertices of j's bone move
// proportionally, the child's subtree translates.
void stretchLink(const body::GenericBody& g, avatar::FittedBody& f, int j, int child, double factor) {
  const Vec3 cj = f.restJointCentres[j];
  const Vec3 axis = f.restJointCentres[child] - cj;
  const double len = axis.norm();
  if (len < 1e-6) return;
  const Vec3 u = axis / len;
  const Vec3 shift = (factor - 1.0) * len * u;
  for (std::size_t v = 0; v < f.restPositions.size(); ++v) {
    const double t = std::clamp((f.restPositions[v] - cj).dot(u), 0.0, len);
    Vec3 d = Vec3::Zero();
    for (int k = 0; k < body::kMaxInfluences; ++k) {
      const int jk = g.weights[v].joints[k];
      const double w = g.weights[v].weights[k];
      if (jk < 0 || w <= 0) continue;
      if (inSubtree(jk, child))
        d += w * shift;
      else if (jk == j)
        d += w * (factor - 1.0) * t * u;
    }
    f.restPositions[v] += d;
  }
  for (int m = 0; m < hanim::kJointCount; ++m)
    if (inSubtree(m, child)) f.restJointCentres[m] += shift;
}

// Scales the part of the rest shape that joint j's weights move radially about its bone axis.
void radialLink(const body::GenericBody& g, avatar::FittedBody& f, int j, int child, double factor) {
  const Vec3 cj = f.restJointCentres[j];
  const Vec3 u = (f.restJointCentres[child] - cj).normalized();
  for (std::size_t v = 0; v < f.restPositions.size(); ++v) {
    double w = 0;
    for (int k = 0; k < body::kMaxInfluences; ++k)
      if (g.weights[v].joints[k] == j) w += g.weights[v].weights[k];
    if (w <= 0) continue;
    const Vec3 p = f.restPositions[v];
    const Vec3 a = cj + (p - cj).dot(u) * u;
    f.restPositions[v] += w * (factor - 1.0) * (p - a);
  }
}

Result<double> restGirth(const body::GenericBody& g, const avatar::FittedBody& f, const Vec3& p,
                         const Vec3& n) {
  Mesh m;
  m.positions = f.restPositions;
  m.triangles = g.skin.triangles;
  return measure::convexGirth(m, p, n);
}

Result<avatar::FittedBody> makeStart(const body::GenericBody& g, const Mesh& truth, const Joints& tj,
                                     std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  avatar::FittedBody f = avatar::genericFitted(g);
  const Eigen::AlignedBox3d tb = boundingBox(truth), gb = boundingBox(g.skin);
  refine::scaleFitted(
      f, (tb.max().y() - tb.min().y()) / (gb.max().y() - gb.min().y()) * (1.0 + 0.01 * uni(rng)));
  auto need = [&](const char* name) -> Result<Vec3> {
    auto it = tj.find(name);
    if (it == tj.end()) return Error(ErrorCode::kNotFound, std::string("truth joint ") + name + " missing");
    return it->second;
  };
  // Bone lengths and girths of the limbs.
  const std::vector<std::pair<const char*, const char*>> links = {
      {"l_shoulder", "l_elbow"}, {"l_elbow", "l_wrist"}, {"r_shoulder", "r_elbow"}, {"r_elbow", "r_wrist"},
      {"l_hip", "l_knee"},       {"l_knee", "l_ankle"},  {"r_hip", "r_knee"},       {"r_knee", "r_ankle"}};
  for (const auto& [a, b] : links) {
    STATION_ASSIGN_OR_RETURN(const Vec3 ta, need(a));
    STATION_ASSIGN_OR_RETURN(const Vec3 tbj, need(b));
    const double lenT = (tbj - ta).norm();
    const double lenG = (f.restJointCentres[jid(b)] - f.restJointCentres[jid(a)]).norm();
    stretchLink(g, f, jid(a), jid(b), lenT / lenG * (1.0 + 0.02 * uni(rng)));
    // Girth at 40 % down the bone, perpendicular to it, on both bodies.
    const Vec3 ga = f.restJointCentres[jid(a)], gbj = f.restJointCentres[jid(b)];
    auto girthT = measure::convexGirth(truth, ta + 0.4 * (tbj - ta), tbj - ta);
    auto girthG = restGirth(g, f, ga + 0.4 * (gbj - ga), gbj - ga);
    if (girthT && girthG && *girthG > 0)
      radialLink(g, f, jid(a), jid(b), std::clamp(*girthT / *girthG, 0.7, 1.4) * (1.0 + 0.03 * uni(rng)));
  }
  // Torso: horizontal girth ratios at hip, waist and chest levels, interpolated by height.
  {
    STATION_ASSIGN_OR_RETURN(const Vec3 shL, need("l_shoulder"));
    STATION_ASSIGN_OR_RETURN(const Vec3 shR, need("r_shoulder"));
    STATION_ASSIGN_OR_RETURN(const Vec3 hipL, need("l_hip"));
    STATION_ASSIGN_OR_RETURN(const Vec3 hipR, need("r_hip"));
    const Vec3 tSh = 0.5 * (shL + shR), tHip = 0.5 * (hipL + hipR);
    const Vec3 gSh = 0.5 * (f.restJointCentres[jid("l_shoulder")] + f.restJointCentres[jid("r_shoulder")]);
    const Vec3 gHip = 0.5 * (f.restJointCentres[jid("l_hip")] + f.restJointCentres[jid("r_hip")]);
    std::vector<double> level = {0.1, 0.45, 0.75}, ratio(3, 1.0), gy(3);
    for (int k = 0; k < 3; ++k) {
      const Vec3 pt = tHip + level[k] * (tSh - tHip);
      const Vec3 pg = gHip + level[k] * (gSh - gHip);
      gy[k] = pg.y();
      auto gt = measure::convexGirth(truth, Vec3(pt.x(), pt.y(), 0.5 * (tSh.z() + tHip.z())), Vec3::UnitY());
      auto gg = restGirth(g, f, Vec3(pg.x(), pg.y(), 0.5 * (gSh.z() + gHip.z())), Vec3::UnitY());
      if (gt && gg && *gg > 0) ratio[k] = std::clamp(*gt / *gg, 0.7, 1.5) * (1.0 + 0.02 * uni(rng));
    }
    const std::vector<int> torso = {jid("HumanoidRoot"), jid("sacroiliac"), jid("vl5"), jid("vl3"),
                                    jid("vl1"),          jid("vt10"),       jid("vt6")};
    const double cz = 0.5 * (gSh.z() + gHip.z());
    for (std::size_t v = 0; v < f.restPositions.size(); ++v) {
      double w = 0;
      for (int k = 0; k < body::kMaxInfluences; ++k)
        if (std::find(torso.begin(), torso.end(), g.weights[v].joints[k]) != torso.end())
          w += g.weights[v].weights[k];
      if (w <= 0) continue;
      Vec3& p = f.restPositions[v];
      double r;
      if (p.y() <= gy[0])
        r = ratio[0];
      else if (p.y() >= gy[2])
        r = ratio[2];
      else if (p.y() <= gy[1])
        r = ratio[0] + (ratio[1] - ratio[0]) * (p.y() - gy[0]) / (gy[1] - gy[0]);
      else
        r = ratio[1] + (ratio[2] - ratio[1]) * (p.y() - gy[1]) / (gy[2] - gy[1]);
      const Vec3 axisPoint(0.0, p.y(), cz);
      Vec3 radial = p - axisPoint;
      radial.y() = 0;
      p += w * (r - 1.0) * radial;
    }
  }
  // Pose from the truth joint directions: root by the hip midpoint, spine, then limbs.
  STATION_ASSIGN_OR_RETURN(const Vec3 hipLt, need("l_hip"));
  STATION_ASSIGN_OR_RETURN(const Vec3 hipRt, need("r_hip"));
  {
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> c, avatar::captureJointCentres(f));
    const Vec3 mid = 0.5 * (c[jid("l_hip")] + c[jid("r_hip")]);
    f.pose.rootTranslation += 0.5 * (hipLt + hipRt) - mid;
  }
  const std::vector<std::pair<const char*, const char*>> dirs = {
      {"vl5", "skullbase"},      {"l_shoulder", "l_elbow"}, {"l_elbow", "l_wrist"},
      {"r_shoulder", "r_elbow"}, {"r_elbow", "r_wrist"},    {"l_hip", "l_knee"},
      {"l_knee", "l_ankle"},     {"r_hip", "r_knee"},       {"r_knee", "r_ankle"}};
  for (const auto& [a, b] : dirs) {
    STATION_ASSIGN_OR_RETURN(const Vec3 ta, need(a));
    STATION_ASSIGN_OR_RETURN(const Vec3 tbj, need(b));
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> c, avatar::captureJointCentres(f));
    const Vec3 dc = (c[jid(b)] - c[jid(a)]).normalized(), dt = (tbj - ta).normalized();
    Eigen::Matrix3d r = Eigen::Quaterniond::FromTwoVectors(dc, dt).toRotationMatrix();
    // Photo-clone error: about 3 degrees about a random axis.
    const Vec3 axis = Vec3(uni(rng), uni(rng), uni(rng)).normalized();
    r = Eigen::AngleAxisd(3.0 * kPi / 180.0, axis).toRotationMatrix() * r;
    STATION_TRY(refine::rotateJointWorld(f, jid(a), r));
  }
  // A centimetre or two of placement error.
  f.pose.rootTranslation += Vec3(uni(rng), uni(rng), uni(rng)).normalized() * 0.015;
  f.provenance.assign(f.provenance.size(), avatar::Provenance::kPhoto);
  return f;
}

// ---------------------------------------------------------------------------------------------------------
// Evaluation.

std::size_t flippedAgainst(const Mesh& a, const Mesh& reference) {
  std::size_t n = 0;
  for (std::size_t t = 0; t < a.triangles.size(); ++t)
    if (triangleNormal(a, t).dot(triangleNormal(reference, t)) < 0) ++n;
  return n;
}

// Frames of the salsa clip (every `step`-th) with triangles folded against the generic body in the same
// pose (avatar::motionFolds, what every session's report checks with the export motion).
Result<json> salsaCheck(const body::GenericBody& g, const avatar::FittedBody& f, const animation::Bvh& bvh,
                        std::size_t step) {
  const animation::Skeleton skel = animation::hanimSkeletonWithCentres(f.restJointCentres);
  STATION_ASSIGN_OR_RETURN(const animation::RetargetResult rt, animation::retargetBvh(bvh, {}, skel));
  STATION_ASSIGN_OR_RETURN(const avatar::MotionFolds folds, avatar::motionFolds(g, f, rt.motion, step));
  json worstBySegment = json::object();
  for (const auto& [segment, n] : folds.worstBySegment)
    worstBySegment[segment] = n;
  return json{{"frames_checked", folds.framesChecked},
              {"frames_with_flips", folds.framesWithFolds},
              {"max_flipped_triangles", folds.worstFolded},
              {"worst_frame", folds.worstFrame},
              {"worst_frame_by_segment", worstBySegment}};
}

Result<Image<std::uint8_t>> preview(const Mesh& mesh) {
  STATION_ASSIGN_OR_RETURN(const RayCaster caster, RayCaster::build(mesh));
  PreviewOptions o;
  o.tileWidth = 200;
  o.tileHeight = 300;
  return renderPreview(mesh, caster, o);
}

// The refinement options of every case: the product's defaults, unless --fit-head asks for the head fit
// (off by default: see docs/refine/README.md; the stand-in's head starts 25-40 mm off, a photo clone's not),
// except the unscanned crown: the stand-in is no photo clone, its crown is not where photos saw it.
refine::RefineOptions& benchRefineOptions() {
  static refine::RefineOptions options = [] {
    refine::RefineOptions o;
    o.keepUnscannedCrown = false;
    return o;
  }();
  return options;
}

Rgb8 heat(double mm) {
  const double t = std::clamp(mm / 10.0, 0.0, 1.0);  // 0 mm blue, 5 mm green, >= 10 mm red
  const double r = std::clamp(2 * t - 1, 0.0, 1.0), b = std::clamp(1 - 2 * t, 0.0, 1.0), gr = 1 - r - b;
  return Rgb8(static_cast<std::uint8_t>(255 * r), static_cast<std::uint8_t>(255 * gr),
              static_cast<std::uint8_t>(255 * b));
}

struct Run {
  json result;
  bool ok = false;
};

// Refine + post + measure, then every figure against the truth.
Result<json> fitAndEvaluate(const body::GenericBody& g, const Mesh& truth,
                            const std::vector<std::uint8_t>* observed, const Scan& scan,
                            avatar::FittedBody fitted, const Joints* truthJoints, const animation::Bvh* salsa,
                            const fs::path* docs, const std::string& tag) {
  json j;
  STATION_ASSIGN_OR_RETURN(const RayCaster truthCaster, RayCaster::build(truth));
  // Distances of the capture skin to the truth: every vertex, and surface-superior vertices (feature regions
  // keep the photo shape by design) split into observed and hole regions of the scan.
  auto distances = [&](const avatar::FittedBody& f, std::vector<double>& obs, std::vector<double>& hole,
                       std::vector<double>& all) -> Status {
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> pos, avatar::capturePositions(g, f));
    std::vector<Vec3f> pts(pos.size());
    for (std::size_t v = 0; v < pos.size(); ++v)
      pts[v] = pos[v].cast<float>();
    std::vector<ClosestPoint> cp(pts.size());
    truthCaster.closestPoints(pts, 1.0f, cp);
    for (std::size_t v = 0; v < cp.size(); ++v) {
      const ClosestPoint& c = cp[v];
      if (!c.found()) continue;
      all.push_back(c.distance);
      if (body::isFeatureSuperior(g.regions[v])) continue;
      if (observed == nullptr || (*observed)[c.triangle])
        obs.push_back(c.distance);
      else
        hole.push_back(c.distance);
    }
    return ok();
  };
  {
    std::vector<double> o, h, a;
    STATION_TRY(distances(fitted, o, h, a));
    j["start_to_truth"] = statsJson(stats(a));
  }
  const avatar::FittedBody start = fitted;
  {
    Mesh sr;
    sr.positions = start.restPositions;
    sr.triangles = g.skin.triangles;
    j["start_flipped_vs_generic_rest"] = flippedAgainst(sr, g.skin);
  }
  const auto t0 = std::chrono::steady_clock::now();
  STATION_ASSIGN_OR_RETURN(const refine::ScanIndex scanIndex,
                           refine::buildScanIndex(scan.mesh, scan.confidence));
  STATION_ASSIGN_OR_RETURN(const refine::RefineReport rr,
                           refine::refineToScan(g, scanIndex, benchRefineOptions(), fitted));
  const double refineMs = msSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  {
    Mesh rr0;
    rr0.positions = fitted.restPositions;
    rr0.triangles = g.skin.triangles;
    j["refined_flipped_vs_generic_rest"] = flippedAgainst(rr0, g.skin);
  }
  STATION_ASSIGN_OR_RETURN(const post::PostReport pr,
                           post::postProcess(g, &scanIndex, post::PostOptions{}, fitted));
  const double postMs = msSince(t1);
  const auto t2 = std::chrono::steady_clock::now();
  STATION_ASSIGN_OR_RETURN(const std::vector<measure::Measurement> mAvatar,
                           measure::measureAvatar(g, fitted));
  const double measureMs = msSince(t2);
  j["ms"] = {{"refine", refineMs},
             {"post", postMs},
             {"measure", measureMs},
             {"total", refineMs + postMs + measureMs}};
  j["refine"] = json::parse(refine::refineReportJson(rr));
  j["post"] = json::parse(post::postReportJson(pr));
  std::vector<double> o, h, a;
  STATION_TRY(distances(fitted, o, h, a));
  {
    // Where the avatar is far from the truth: p95 of avatar -> truth per segment (every vertex).
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> pos, avatar::capturePositions(g, fitted));
    std::vector<Vec3f> pts(pos.size());
    for (std::size_t v = 0; v < pos.size(); ++v)
      pts[v] = pos[v].cast<float>();
    std::vector<ClosestPoint> cp(pts.size());
    truthCaster.closestPoints(pts, 1.0f, cp);
    std::map<std::string, std::vector<double>> bySegment;
    // Observed surface-superior vertices farther than 6 mm from the truth (the observed p95 target), by
    // segment: where the observed p95 comes from.
    std::map<std::string, std::size_t> farObserved;
    for (std::size_t v = 0; v < cp.size(); ++v) {
      const int seg = g.grid[v].segment;
      if (!cp[v].found() || seg < 0) continue;
      const std::string name(hanim::joints()[seg].segment);
      bySegment[name].push_back(cp[v].distance);
      if (cp[v].distance > 0.006 && !body::isFeatureSuperior(g.regions[v]) &&
          (observed == nullptr || (*observed)[cp[v].triangle]))
        ++farObserved[name];
    }
    json segments = json::object();
    for (auto& [name, d] : bySegment)
      segments[name] = 1e3 * stats(d).p95;
    j["avatar_to_truth_p95_mm_by_segment"] = segments;
    j["observed_over_6mm_by_segment"] = farObserved;
  }
  j["avatar_to_truth"] = {{"all", statsJson(stats(a))},
                          {"observed_surface", statsJson(stats(o))},
                          {"hole_surface", statsJson(stats(h))}};
  STATION_ASSIGN_OR_RETURN(const Mesh am, avatar::captureMesh(g, fitted));
  {
    STATION_ASSIGN_OR_RETURN(const RayCaster ac, RayCaster::build(am));
    std::vector<std::uint8_t> used(truth.positions.size(), 0);
    for (const Tri& t : truth.triangles)
      used[t[0]] = used[t[1]] = used[t[2]] = 1;
    // Truth vertices on a triangle the rig sees (the scan exists there).
    std::vector<std::uint8_t> seen(truth.positions.size(), observed == nullptr ? 1 : 0);
    for (std::size_t t = 0; observed != nullptr && t < truth.triangles.size(); ++t)
      if ((*observed)[t])
        for (int k = 0; k < 3; ++k)
          seen[truth.triangles[t][k]] = 1;
    std::vector<Vec3f> pts;
    std::vector<std::uint8_t> ptSeen;
    for (std::size_t v = 0; v < truth.positions.size(); ++v)
      if (used[v]) {
        pts.push_back(truth.positions[v].cast<float>());
        ptSeen.push_back(seen[v]);
      }
    std::vector<ClosestPoint> cp(pts.size());
    ac.closestPoints(pts, 1.0f, cp);
    std::vector<double> d, dSeen;
    std::map<std::string, std::size_t> farBySegment;  // truth points > 8 mm from the avatar, by its segment
    std::map<std::string, std::size_t> farUnseenBySegment;  // the same, truth points no head sees
    // Each truth vertex belongs to the segment of its nearest avatar point.
    std::map<std::string, std::vector<double>> bySegment;
    std::size_t farSeen = 0, farUnseen = 0;
    for (std::size_t i = 0; i < cp.size(); ++i) {
      const ClosestPoint& c = cp[i];
      if (!c.found()) continue;
      d.push_back(c.distance);
      if (ptSeen[i]) dSeen.push_back(c.distance);
      const std::string seg(hanim::joints()[g.triangleSegment[c.triangle]].segment);
      bySegment[seg].push_back(c.distance);
      if (c.distance > 0.008) {
        ++farBySegment[seg];
        if (!ptSeen[i]) ++farUnseenBySegment[seg];
        ++(ptSeen[i] ? farSeen : farUnseen);
      }
    }
    json segments = json::object();
    for (auto& [name, ds] : bySegment)
      segments[name] = 1e3 * stats(ds).p95;
    j["truth_to_avatar"] = statsJson(stats(d));
    j["truth_to_avatar_seen"] = statsJson(stats(dSeen));
    j["truth_to_avatar_p95_mm_by_segment"] = segments;
    j["truth_to_avatar_far_by_segment"] = farBySegment;
    j["truth_to_avatar_far_unseen_by_segment"] = farUnseenBySegment;
    j["truth_to_avatar_far"] = {{"seen", farSeen}, {"unseen", farUnseen}};
    // Area-weighted: triangle centroids, p95 of the distance weighted by triangle area (the vertex figure
    // above over-weights the densely meshed face and hands of the MakeHuman body).
    std::vector<Vec3f> centroids(truth.triangles.size());
    std::vector<double> area(truth.triangles.size());
    for (std::size_t t = 0; t < truth.triangles.size(); ++t) {
      const Tri& tri = truth.triangles[t];
      const Vec3 a0 = truth.positions[tri[0]], a1 = truth.positions[tri[1]], a2 = truth.positions[tri[2]];
      centroids[t] = ((a0 + a1 + a2) / 3.0).cast<float>();
      area[t] = 0.5 * (a1 - a0).cross(a2 - a0).norm();
    }
    std::vector<ClosestPoint> cc(centroids.size());
    ac.closestPoints(centroids, 1.0f, cc);
    std::vector<std::pair<double, double>> weighted;
    double total = 0;
    for (std::size_t t = 0; t < cc.size(); ++t)
      if (cc[t].found()) {
        weighted.push_back({cc[t].distance, area[t]});
        total += area[t];
      }
    std::sort(weighted.begin(), weighted.end());
    double acc = 0, p95 = 0;
    for (const auto& [dist, w] : weighted) {
      acc += w;
      p95 = dist;
      if (acc >= 0.95 * total) break;
    }
    j["truth_to_avatar_area_p95_mm"] = 1e3 * p95;
  }
  // Structure.
  Mesh rest;
  rest.positions = fitted.restPositions;
  rest.triangles = g.skin.triangles;
  bool topology =
      am.triangles.size() == g.skin.triangles.size() && am.positions.size() == g.skin.positions.size();
  for (std::size_t t = 0; topology && t < am.triangles.size(); ++t)
    topology = am.triangles[t] == g.skin.triangles[t];
  json flippedBySegment = json::object();
  for (std::size_t t = 0; t < rest.triangles.size(); ++t)
    if (triangleNormal(rest, t).dot(triangleNormal(g.skin, t)) < 0) {
      const std::string seg(hanim::joints()[g.triangleSegment[t]].segment);
      flippedBySegment[seg] = flippedBySegment.value(seg, 0) + 1;
    }
  j["structure"] = {{"topology_identical", topology},
                    {"flipped_by_segment", flippedBySegment},
                    {"seam_gap_m", post::seamGap(g, fitted.restPositions)},
                    {"flipped_vs_generic_rest", flippedAgainst(rest, g.skin)},
                    {"self_crossing_contours", post::countCrossingContours(g, fitted.restPositions)}};
  if (salsa != nullptr) {
    auto s = salsaCheck(g, fitted, *salsa, 10);
    j["structure"]["salsa"] = s ? *s : json{{"error", s.error().toString()}};
  }
  // Measurements: the avatar with its own landmarks, and with the truth landmarks; vs the truth mesh.
  json mj = json::object();
  if (truthJoints != nullptr) {
    measure::Landmarks lm(truthJoints->begin(), truthJoints->end());
    auto mTruth = measure::measureMesh(truth, lm);
    auto mSame = measure::measureMesh(am, lm);
    if (mTruth && mSame) {
      for (std::size_t i = 0; i < mTruth->size(); ++i) {
        const auto& mt = (*mTruth)[i];
        double own = std::nan("");
        for (const auto& ma : mAvatar)
          if (ma.key == mt.key) own = ma.value;
        mj[mt.key] = {{"iso", mt.isoName},
                      {"truth_m", mt.value},
                      {"avatar_m", own},
                      {"avatar_truth_landmarks_m", (*mSame)[i].value},
                      {"error_mm", 1e3 * (own - mt.value)},
                      {"error_truth_landmarks_mm", 1e3 * ((*mSame)[i].value - mt.value)}};
      }
    } else {
      mj["error"] = !mTruth ? mTruth.error().toString() : mSame.error().toString();
    }
  } else {
    for (const auto& ma : mAvatar)
      mj[ma.key] = {{"iso", ma.isoName}, {"avatar_m", ma.value}};
  }
  j["measurements"] = mj;
  {
    // Where stature (bounding-box height) comes from: the avatar's and the truth's top and bottom.
    const Eigen::AlignedBox3d ab = boundingBox(am), tb = boundingBox(truth);
    j["height_extent_m"] = {{"avatar_top", ab.max().y()},
                            {"avatar_bottom", ab.min().y()},
                            {"truth_top", tb.max().y()},
                            {"truth_bottom", tb.min().y()}};
  }
  if (docs != nullptr) {
    fs::create_directories(*docs);
    Mesh sm = scan.mesh;
    sm.colours.clear();
    auto ps = preview(sm);
    STATION_ASSIGN_OR_RETURN(const Mesh stm, avatar::captureMesh(g, start));
    auto pst = preview(stm);
    auto pa = preview(am);
    Mesh hm = am;
    hm.colours.resize(hm.positions.size());
    {
      std::vector<Vec3f> pts(am.positions.size());
      for (std::size_t v = 0; v < pts.size(); ++v)
        pts[v] = am.positions[v].cast<float>();
      std::vector<ClosestPoint> cp(pts.size());
      truthCaster.closestPoints(pts, 1.0f, cp);
      for (std::size_t v = 0; v < pts.size(); ++v)
        hm.colours[v] = heat(1e3 * cp[v].distance);
    }
    auto ph = preview(hm);
    if (ps && pst && pa && ph) {
      STATION_TRY(writePng(*docs / (tag + "_scan.png"), *ps));
      STATION_TRY(writePng(*docs / (tag + "_start.png"), *pst));
      STATION_TRY(writePng(*docs / (tag + "_refined.png"), *pa));
      STATION_TRY(writePng(*docs / (tag + "_error_heat.png"), *ph));
    }
  }
  return j;
}

struct Args {
  fs::path out = "bench_refine_out";
  std::optional<fs::path> docs;
  std::vector<std::string> presets = {
      "base", "male_average", "female_average", "male_heavy_short", "female_slim_tall", "female_heavy"};
  int poses = 3;
  bool timing = true, salsa = true;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t comma = s.find(',', start);
    out.push_back(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// Poses: as loaded, arms slightly lowered with bent elbows, a stride-like leg pose with a forward bend.
std::vector<std::pair<std::string, std::vector<sim::JointRotation>>> poses(int count) {
  std::vector<std::pair<std::string, std::vector<sim::JointRotation>>> all = {
      {"rest", {}},
      {"elbows",
       {sim::singleRotation("l_elbow", 25), sim::singleRotation("r_elbow", 15),
        sim::singleRotation("l_shoulder", -5), sim::singleRotation("r_shoulder", -5)}},
      {"bend",
       {sim::singleRotation("vl5", 8), sim::singleRotation("l_knee", 12), sim::singleRotation("r_hip", 6),
        sim::singleRotation("l_shoulder", 8)}}};
  all.resize(std::min<std::size_t>(all.size(), static_cast<std::size_t>(std::max(count, 1))));
  return all;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--out")
      args.out = next();
    else if (a == "--docs")
      args.docs = fs::path(next());
    else if (a == "--presets")
      args.presets = split(next());
    else if (a == "--poses")
      args.poses = std::atoi(next().c_str());
    else if (a == "--no-timing")
      args.timing = false;
    else if (a == "--no-external")
      ;  // accepted for old command lines: external scans are tools/bench_external.py's (whole sessions)
    else if (a == "--no-salsa")
      args.salsa = false;
    else if (a == "--fit-head")
      benchRefineOptions().fitHead = true;
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (const Status st = setupLogging({}); !st) {  // level from $STATION_LOG (default info)
    std::fprintf(stderr, "%s\n", st.error().toString().c_str());
    return 2;
  }
  const auto dataDir = station::testing::sharedDataDir();
  if (!dataDir) {
    std::printf("SKIP: shared data not found (set STATION_DATA_DIR or put ../shared/data beside the repo)\n");
    return 0;
  }
  fs::create_directories(args.out);
  const body::GenericBody& g = body::buildGenericBody();
  std::optional<animation::Bvh> salsa;
  if (args.salsa) {
    const fs::path bvhPath = *dataDir / "motion/cmu/cmu_60_12_salsa_lead_scaled.bvh";
    auto b = animation::loadBvh(bvhPath);
    if (b)
      salsa = std::move(*b);
    else
      std::printf("salsa: %s\n", b.error().toString().c_str());
  }
  json summary = json::array();
  bool firstPreview = true;
  std::optional<Scan> timingScan;
  std::optional<avatar::FittedBody> timingStart;
  for (const std::string& preset : args.presets) {
    for (const auto& [poseName, rotations] : poses(args.poses)) {
      const std::string tag = preset + "_" + poseName;
      sim::SimOptions so;
      so.body.source = sim::BodySource::kMakeHuman;
      so.body.makehumanDir = *dataDir / "bodies/makehuman";
      so.body.makehumanPreset = preset;
      so.body.pose = rotations;
      so.rig.photos = false;
      auto booth = sim::SimBooth::create(so);
      if (!booth) {
        std::printf("%s: %s\n", tag.c_str(), booth.error().toString().c_str());
        continue;
      }
      const sim::SimBody& body = (*booth)->body();
      Joints tj;
      for (const auto& p : body.joints)
        tj[p.name] = p.position;
      auto scan = makeScan(**booth, 7);
      if (!scan) {
        std::printf("%s: scan: %s\n", tag.c_str(), scan.error().toString().c_str());
        continue;
      }
      auto start = makeStart(g, body.mesh, tj, 11);
      if (!start) {
        std::printf("%s: start: %s\n", tag.c_str(), start.error().toString().c_str());
        continue;
      }
      const fs::path docsDir = args.docs.value_or(fs::path());
      auto r = fitAndEvaluate(g, body.mesh, &scan->observed, *scan, *start, &tj, salsa ? &*salsa : nullptr,
                              (args.docs && firstPreview) ? &docsDir : nullptr, "makehuman_" + tag);
      if (!r) {
        std::printf("%s: %s\n", tag.c_str(), r.error().toString().c_str());
        continue;
      }
      firstPreview = false;
      json& j = *r;
      j["body"] = preset;
      j["pose"] = poseName;
      j["scan_triangles"] = scan->mesh.triangles.size();
      j["truth_triangles"] = body.mesh.triangles.size();
      std::ofstream(args.out / (tag + ".json")) << j.dump(2);
      const auto& at = j["avatar_to_truth"];
      double worstHeight = 0, worstLarge = 0, worstRest = 0;
      for (auto it = j["measurements"].begin(); it != j["measurements"].end(); ++it) {
        if (!it->is_object() || !it->contains("error_mm")) continue;
        const double e = std::abs((*it)["error_mm"].get<double>());
        const std::string k = it.key();
        if (k == "stature" || k == "inseam")
          worstHeight = std::max(worstHeight, e);
        else if (k == "chest_girth" || k == "waist_girth" || k == "hip_girth")
          worstLarge = std::max(worstLarge, e);
        else
          worstRest = std::max(worstRest, e);
      }
      std::printf(
          "%-24s start %.1f | all mean %.2f | obs mean %.2f p95 %.2f | hole p95 %.2f | truth->av p95 %.2f | "
          "meas h "
          "%.1f L %.1f r %.1f mm | flips %zu | %.0f ms\n",
          tag.c_str(), j["start_to_truth"]["mean_mm"].get<double>(), at["all"]["mean_mm"].get<double>(),
          at["observed_surface"]["mean_mm"].get<double>(), at["observed_surface"]["p95_mm"].get<double>(),
          at["hole_surface"]["p95_mm"].get<double>(), j["truth_to_avatar"]["p95_mm"].get<double>(),
          worstHeight, worstLarge, worstRest, j["structure"]["flipped_vs_generic_rest"].get<std::size_t>(),
          j["ms"]["total"].get<double>());
      std::fflush(stdout);
      summary.push_back({{"body", preset},
                         {"pose", poseName},
                         {"avatar_to_truth", at},
                         {"truth_to_avatar", j["truth_to_avatar"]},
                         {"ms", j["ms"]}});
      if (!timingScan) {
        timingScan = std::move(*scan);
        timingStart = *start;
      }
    }
  }
  // Speed: the same fit on a scan subdivided to at least 500k triangles.
  if (args.timing && timingScan) {
    Scan big = *timingScan;
    while (4 * big.mesh.triangles.size() <= 500000)
      station::testing::midpointSubdivide(big.mesh, big.confidence);
    // Then evenly spaced triangles split at their centroid (1 -> 3, same surface) up to exactly 500k.
    const std::size_t original = big.mesh.triangles.size(), splits = (500000 - original) / 2;
    for (std::size_t k = 0; k < splits; ++k) {
      const std::size_t t = k * original / splits;
      const Tri tri = big.mesh.triangles[t];
      const auto c = static_cast<std::uint32_t>(big.mesh.positions.size());
      big.mesh.positions.push_back(
          (big.mesh.positions[tri[0]] + big.mesh.positions[tri[1]] + big.mesh.positions[tri[2]]) / 3.0);
      big.confidence.push_back((big.confidence[tri[0]] + big.confidence[tri[1]] + big.confidence[tri[2]]) /
                               3);
      big.mesh.triangles[t] = Tri(tri[0], tri[1], c);
      big.mesh.triangles.emplace_back(tri[1], tri[2], c);
      big.mesh.triangles.emplace_back(tri[2], tri[0], c);
    }
    avatar::FittedBody f = *timingStart;
    const auto t0 = std::chrono::steady_clock::now();
    auto index = refine::buildScanIndex(big.mesh, big.confidence);
    auto rr = index ? refine::refineToScan(g, *index, benchRefineOptions(), f)
                    : Result<refine::RefineReport>(index.error());
    const double refineMs = msSince(t0);
    const auto t1 = std::chrono::steady_clock::now();
    auto pr =
        rr ? post::postProcess(g, &*index, post::PostOptions{}, f) : Result<post::PostReport>(rr.error());
    const double postMs = msSince(t1);
    const auto t2 = std::chrono::steady_clock::now();
    auto mr = pr ? measure::measureAvatar(g, f) : Result<std::vector<measure::Measurement>>(pr.error());
    const double measureMs = msSince(t2);
    json tj = {{"scan_triangles", big.mesh.triangles.size()},
               {"threads", workerCount()},
               {"ms",
                {{"refine", refineMs},
                 {"post", postMs},
                 {"measure", measureMs},
                 {"total", refineMs + postMs + measureMs}}},
               {"ok", static_cast<bool>(mr)}};
    if (rr) tj["refine_ms"] = json::parse(refine::refineReportJson(*rr))["ms"];
    std::ofstream(args.out / "timing.json") << tj.dump(2);
    std::printf("timing: %zu triangles, refine %.0f + post %.0f + measure %.0f = %.0f ms (%u threads)\n",
                big.mesh.triangles.size(), refineMs, postMs, measureMs, refineMs + postMs + measureMs,
                workerCount());
  }
  std::ofstream(args.out / "summary.json") << summary.dump(2);
  return 0;
}
