// Untangling: triangles of the default-pose skin turned over against the generic body's, and triangles the
// avatar folds in motion where the generic body does not.
#include <algorithm>

#include "fitting/animation/default_motion.h"
#include "fitting/avatar/motion_check.h"
#include "fitting/hanim/hanim.h"
#include "fitting/post/post_internal.h"

namespace station::post::detail {
namespace {

constexpr int kMaxRing = 8;        // the smoothed neighbourhood of a rest fold grows to this many edge rings
constexpr int kIterations = 6;     // Jacobi steps (weight 0.5) per smoothing step
constexpr int kStepsPerRing = 2;   // smoothing steps at each ring size before it grows
constexpr int kMotionSteps = 6;    // smoothing steps against folds in motion (rings 1, 1, 2, 2, 3, 3)
constexpr double kMotionFps = 10;  // one step cycle of the walk at 10 frames per second is checked

std::size_t countTurned(const std::vector<std::uint8_t>& turned) {
  return static_cast<std::size_t>(std::count(turned.begin(), turned.end(), std::uint8_t{1}));
}

// Smooths the offset (rest - generic) over the vertices within `rings` edge rings of the marked triangles;
// marks the vertices it moved in `moved`.
void smoothAround(const body::GenericBody& generic, const std::vector<std::vector<std::uint32_t>>& nb,
                  const std::vector<std::uint8_t>& marked, int rings, std::vector<Vec3>& rest,
                  std::vector<std::uint8_t>& moved, const std::vector<std::uint8_t>* pinned = nullptr,
                  const std::vector<Vec3f>* slideNormals = nullptr) {
  const std::vector<Tri>& tris = generic.skin.triangles;
  const std::vector<Vec3>& base = generic.skin.positions;
  const std::size_t n = rest.size();
  std::vector<std::uint32_t> from;
  for (std::size_t t = 0; t < tris.size(); ++t)
    if (marked[t]) from.push_back(static_cast<std::uint32_t>(t));
  const std::vector<int> ring = refine::ringsFrom(tris, from, nb, rings);
  std::vector<std::uint32_t> inside;
  for (std::size_t v = 0; v < n; ++v)
    if (ring[v] >= 0 && !(pinned && (*pinned)[v] && !slideNormals))
      inside.push_back(static_cast<std::uint32_t>(v));
  std::vector<Vec3> offset(n);
  for (std::size_t v = 0; v < n; ++v)
    offset[v] = rest[v] - base[v];
  for (int it = 0; it < kIterations; ++it) {
    std::vector<Vec3> next = offset;
    for (std::uint32_t v : inside) {
      if (nb[v].empty()) continue;
      Vec3 sum = Vec3::Zero();
      for (std::uint32_t u : nb[v])
        sum += offset[u];
      Vec3 step = 0.5 * (sum / static_cast<double>(nb[v].size()) - offset[v]);
      if (pinned && (*pinned)[v]) {  // slides along its surface only
        const Vec3 normal = (*slideNormals)[v].cast<double>();
        step -= step.dot(normal) * normal;
      }
      next[v] = offset[v] + step;
    }
    offset.swap(next);
  }
  for (std::uint32_t v : inside) {
    moved[v] = 1;
    rest[v] = base[v] + offset[v];
  }
}

// The poses the untangling in motion plays: one walk cycle, then a range of motion beyond the walk's (deep
// elbow and knee bends, arms raised, the head nodding and turning, the trunk bending, the wrists and ankles
// flexed), each pose a frame.
Result<animation::Motion> untanglePoses() {
  animation::DefaultMotionOptions options;
  options.fps = kMotionFps;
  options.cycles = 1;
  STATION_ASSIGN_OR_RETURN(animation::Motion walk, animation::defaultMotion(options));
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const Vec3 x = Vec3::UnitX(), y = Vec3::UnitY(), z = Vec3::UnitZ();
  struct Turn {
    const char* joint;
    Vec3 axis;
    double degrees;
  };
  const std::vector<std::vector<Turn>> poses = {
      {{"l_elbow", x, -120}, {"r_elbow", x, -120}, {"l_shoulder", x, -60}, {"r_shoulder", x, -60}},
      {{"l_shoulder", z, 100}, {"r_shoulder", z, -100}, {"l_elbow", x, -60}, {"r_elbow", x, -60}},
      {{"vc4", x, 20}, {"skullbase", x, 25}},
      {{"vc4", x, -20}, {"skullbase", x, -25}},
      {{"vc4", y, 25}, {"skullbase", y, 30}},
      {{"vc4", y, -25}, {"skullbase", y, -30}},
      {{"vl5", x, 45}, {"l_hip", x, -60}, {"r_hip", x, -60}},
      {{"l_knee", x, 110}, {"r_knee", x, 110}, {"l_ankle", x, 30}, {"r_ankle", x, 30}},
      {{"l_ankle", x, -20}, {"r_ankle", x, -20}, {"l_hip", z, 40}, {"r_hip", z, -40}},
      {{"l_wrist", x, -60}, {"r_wrist", x, -60}, {"l_wrist", z, 20}, {"r_wrist", z, -20}},
  };
  const std::size_t joints = walk.joints.size();
  for (const std::vector<Turn>& pose : poses) {
    std::vector<Eigen::Quaterniond> frame(joints, Eigen::Quaterniond::Identity());
    for (const Turn& t : pose) {
      const auto it = std::find(walk.joints.begin(), walk.joints.end(),
                                hanim::joints()[*hanim::jointIndex(t.joint)].name);
      if (it == walk.joints.end()) continue;
      Eigen::Quaterniond& q = frame[static_cast<std::size_t>(it - walk.joints.begin())];
      q = Eigen::Quaterniond(Eigen::AngleAxisd(t.degrees * kDeg, t.axis)) * q;
    }
    walk.rotations.insert(walk.rotations.end(), frame.begin(), frame.end());
    walk.rootTranslation.push_back(Vec3::Zero());
    ++walk.frameCount;
  }
  walk.name = "walk cycle and range of motion";
  return walk;
}

}  // namespace

// The offset of the skin from the generic body (rest - generic) is smoothed around the turned triangles:
// where it is smooth the skin has the generic body's local shape, which faces the right way. Only vertices
// within a few edge rings of a fold move; the neighbourhood grows until no triangle is turned.
void untangleRest(const body::GenericBody& generic, std::vector<Vec3>& rest, PostReport& report) {
  const std::vector<Tri>& tris = generic.skin.triangles;
  const std::vector<Vec3>& base = generic.skin.positions;
  const std::size_t n = rest.size();
  std::vector<std::uint8_t> turned = turnedTriangles(tris, base, rest);
  report.restFoldsBefore = countTurned(turned);
  report.restFoldsAfter = report.restFoldsBefore;
  if (report.restFoldsBefore == 0) return;
  const std::vector<std::vector<std::uint32_t>> nb = refine::vertexNeighbours(n, tris);
  std::vector<std::uint8_t> moved(n, 0);
  const std::vector<Vec3> original = rest;
  for (int step = 0; step < kMaxRing * kStepsPerRing && report.restFoldsAfter > 0; ++step) {
    smoothAround(generic, nb, turned, 1 + step / kStepsPerRing, rest, moved);
    turned = turnedTriangles(tris, base, rest);
    report.restFoldsAfter = countTurned(turned);
  }
  // The smoothing flattened the skin's height too (a neck or a crotch loses up to 3 cm); the fold was the
  // skin sliding over itself. Moved vertices take their height above the generic surface (the offset along
  // the generic normal) back, except where that turns a triangle over again.
  const std::vector<Vec3> untangled = rest;
  std::vector<std::uint8_t> keep(n, 0);  // 1: stays at its untangled place
  for (int pass = 0; pass < 8; ++pass) {
    for (std::size_t v = 0; v < n; ++v) {
      if (!moved[v] || keep[v]) continue;
      const Vec3 normal = generic.skin.normals[v].cast<double>();
      const Vec3 before = original[v] - base[v];
      const Vec3 now = untangled[v] - base[v];
      rest[v] = untangled[v] + (before - now).dot(normal) * normal;
    }
    const std::vector<std::uint8_t> again = turnedTriangles(tris, base, rest);
    std::size_t reverted = 0;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      if (!again[t]) continue;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = tris[t][k];
        if (moved[v] && !keep[v]) {
          keep[v] = 1;
          rest[v] = untangled[v];
          ++reverted;
        }
      }
    }
    if (reverted == 0) break;
  }
  turned = turnedTriangles(tris, base, rest);
  report.restFoldsAfter = countTurned(turned);
  report.restVerticesUntangled = static_cast<std::size_t>(std::count(moved.begin(), moved.end(), 1));
  if (report.restFoldsAfter > 0)
    report.warnings.push_back(std::to_string(report.restFoldsAfter) +
                              " triangles of the default-pose skin stay turned over after untangling");
}

// The built-in walk played on the avatar and the generic body (avatar::motionFolds); the offset is smoothed
// around every triangle only the avatar folds in some frame, in growing rings, until none does. Skin on the
// scan only slides along its surface (the fold there is vertices crowding, the surface is the visitor's:
// the normal part of its smoothing step is dropped), and the rest shape must not turn over for it: the
// corners of a triangle a step turns over in the default pose (and their neighbours) keep their place.
Status untangleInMotion(const body::GenericBody& generic, avatar::FittedBody& fitted, PostReport& report) {
  static const Result<animation::Motion> walk = untanglePoses();
  if (!walk) return walk.error();
  const std::vector<Tri>& tris = generic.skin.triangles;
  const std::vector<std::vector<std::uint32_t>> nb =
      refine::vertexNeighbours(fitted.restPositions.size(), tris);
  const std::size_t n = fitted.restPositions.size();
  std::vector<std::uint8_t> moved(n, 0), pinned(n, 0);
  for (std::size_t v = 0; v < n; ++v)
    pinned[v] = fitted.provenance[v] == avatar::Provenance::kScan ? 1 : 0;
  const std::vector<Vec3> start = fitted.restPositions;
  STATION_ASSIGN_OR_RETURN(
      const avatar::MotionFoldCheck check,
      avatar::MotionFoldCheck::prepare(generic, fitted.restJointCentres, *walk, 1, true));
  // Between steps only the frames that folded are played again; a last full check gives the count after.
  std::vector<std::uint8_t> folding;
  bool changed = false;
  for (int step = 0;; ++step) {
    STATION_ASSIGN_OR_RETURN(const avatar::MotionFolds folds, check.run(fitted.restPositions, folding));
    if (step == 0) report.motionFoldsBefore = folds.worstFolded;
    report.motionFoldsAfter = folds.worstFolded;
    if (folds.worstFolded == 0 || step == kMotionSteps) break;
    folding.assign(check.frameCount(), 0);
    for (std::size_t f = 0; f < folding.size(); ++f)
      folding[f] = folds.foldsPerFrame[f] > 0 ? 1 : 0;
    std::vector<std::uint8_t> marked(tris.size(), 0);
    for (std::size_t t = 0; t < tris.size(); ++t)
      marked[t] = folds.framesFolding[t] > 0 ? 1 : 0;
    std::vector<Vec3> rest = fitted.restPositions;
    Mesh skin;
    skin.positions = rest;
    skin.triangles = tris;
    const std::vector<Vec3f> normals = computeVertexNormals(skin);
    smoothAround(generic, nb, marked, 1 + step / 2, rest, moved, &pinned, &normals);
    for (int pass = 0; pass < 4; ++pass) {
      const std::vector<std::uint8_t> turned = turnedTriangles(tris, generic.skin.positions, rest);
      if (countTurned(turned) == 0) break;
      for (std::size_t t = 0; t < tris.size(); ++t)
        if (turned[t])
          for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = tris[t][k];
            rest[v] = fitted.restPositions[v];
            for (std::uint32_t u : nb[v])
              rest[u] = fitted.restPositions[u];
          }
    }
    if (countTurned(turnedTriangles(tris, generic.skin.positions, rest)) > 0) break;
    fitted.restPositions = std::move(rest);
    changed = true;
  }
  if (changed) {
    STATION_ASSIGN_OR_RETURN(const avatar::MotionFolds folds, check.run(fitted.restPositions));
    report.motionFoldsAfter = folds.worstFolded;
  }
  // The vertices a kept step moved (a rejected step, or corners put back, moved nothing).
  std::size_t untangled = 0;
  for (std::size_t v = 0; v < n; ++v)
    untangled += fitted.restPositions[v] != start[v] ? 1 : 0;
  report.motionVerticesUntangled = untangled;
  return {};
}

}  // namespace station::post::detail
