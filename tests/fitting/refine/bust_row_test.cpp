// The torso ring at the scan's bust level: a scan of the generic body with a horizontal ridge across the
// chest between two of its rings. The level is found, the nearest ring slides onto it along the skin, and the
// refined avatar then reaches the ridge where, without the ring, the triangles between two rings cut it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "core/raycast/ray_caster.h"
#include "fitting/hanim/hanim.h"
#include "fitting/refine/refine.h"
#include "fitting/refine/stages.h"

namespace station::refine {
namespace {

const body::GenericBody& generic() {
  return body::buildGenericBody();
}

// Every triangle split in four at its edges' midpoints, `times` times (a scan finer than the skin).
Mesh subdivided(Mesh m, int times) {
  for (int round = 0; round < times; ++round) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> middle;
    auto mid = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = middle.find(key);
      if (it != middle.end()) return it->second;
      m.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
      return middle[key] = static_cast<std::uint32_t>(m.positions.size() - 1);
    };
    std::vector<Tri> next;
    for (const Tri& t : m.triangles) {
      const std::uint32_t ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({ab, t[1], bc});
      next.push_back({ca, bc, t[2]});
      next.push_back({ab, bc, ca});
    }
    m.triangles = std::move(next);
  }
  m.triangleGroup.clear();
  return m;
}

// Mean height of a torso segment's contour in the generic body.
double contourHeight(const char* segment, std::size_t contour) {
  const auto& c = generic().segments[*hanim::segmentIndex(segment)].contours.at(contour);
  double sum = 0;
  for (std::uint32_t v : c)
    sum += generic().skin.positions[v].y();
  return sum / static_cast<double>(c.size());
}

// The generic skin (subdivided twice) with a ridge across the chest's front at height `level`: every point
// facing forward within 0.12 m of the middle moves forward by 20 mm * exp(-((y - level) / 10 mm)^2) (the
// generic body, unlike a visitor, has no bust: the ridge stands out of a chest whose own front is most
// prominent lower down).
Mesh ridgedScan(double level) {
  Mesh m;
  m.positions = generic().skin.positions;
  m.triangles = generic().skin.triangles;
  m = subdivided(std::move(m), 2);
  const std::vector<Vec3f> n = computeVertexNormals(m);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    Vec3& p = m.positions[v];
    if (n[v].z() < 0.5 || std::abs(p.x()) > 0.12) continue;
    p.z() += 0.020 * std::exp(-std::pow((p.y() - level) / 0.010, 2));
  }
  return m;
}

// The largest z (the front) of a mesh's section by the plane y = level within 0.12 m of the middle.
double frontAt(const Mesh& m, double level) {
  double front = -1e9;
  for (const Tri& t : m.triangles)
    for (int i = 0; i < 3; ++i) {
      const Vec3& a = m.positions[t[i]];
      const Vec3& b = m.positions[t[(i + 1) % 3]];
      if ((a.y() - level) * (b.y() - level) > 0 || a.y() == b.y()) continue;
      const Vec3 p = a + ((level - a.y()) / (b.y() - a.y())) * (b - a);
      if (std::abs(p.x()) <= 0.12) front = std::max(front, p.z());
    }
  return front;
}

// Halfway between the generic body's third and fourth t10 rings, in the chest range.
double ridgeLevel() {
  return 0.5 * (contourHeight("t10", 2) + contourHeight("t10", 3));
}

TEST(BustRow, TheScansBustLevelIsItsMostProminentFront) {
  const double level = ridgeLevel();
  const Mesh scan = ridgedScan(level);
  auto index = buildScanIndex(scan, {});
  ASSERT_TRUE(index) << index.error().toString();
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  auto joints = avatar::captureJointCentres(fitted);
  ASSERT_TRUE(joints);
  auto j = [&](const char* name) { return (*joints)[*hanim::jointIndex(name)]; };
  const double found =
      scanBustLevel(*index, j("l_shoulder"), j("r_shoulder"), 0.5 * (j("l_hip") + j("r_hip")), 0.3);
  EXPECT_NEAR(found, level, 0.003);
  // No scan in the chest range: no level.
  const Mesh legs = [&] {
    Mesh m = scan;
    std::erase_if(m.triangles, [&](const Tri& t) { return m.positions[t[0]].y() > 0.9; });
    for (Vec3& p : m.positions)
      if (p.y() > 0.9) p.y() = 0.0;
    return m;
  }();
  auto legsIndex = buildScanIndex(legs, {});
  ASSERT_TRUE(legsIndex);
  EXPECT_TRUE(std::isnan(
      scanBustLevel(*legsIndex, j("l_shoulder"), j("r_shoulder"), 0.5 * (j("l_hip") + j("r_hip")), 0.3)));
}

TEST(BustRow, TheNearestRingSlidesOntoTheLevelAlongTheSkin) {
  const double level = ridgeLevel();
  const Mesh scan = ridgedScan(level);
  auto index = buildScanIndex(scan, {});
  ASSERT_TRUE(index);
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  auto moved = placeBustRow(generic(), *index, RefineOptions{}, fitted);
  ASSERT_TRUE(moved) << moved.error().toString();
  ASSERT_GE(moved->row, 0);
  auto pos = avatar::capturePositions(generic(), fitted);
  ASSERT_TRUE(pos);
  const auto& ring = generic().segments[*hanim::segmentIndex("t10")].contours[2];
  const auto& above = generic().segments[*hanim::segmentIndex("t10")].contours[3];
  const std::vector<Vec3>& before = generic().skin.positions;
  // The ring that moved is one of the two around the level, now at the level found (within 3 mm of the
  // ridge's) or 45 % of the way to the next ring (the ridge lies halfway).
  const bool lower = std::abs((*pos)[ring[0]].y() - before[ring[0]].y()) > 1e-9;
  const auto& movedRing = lower ? ring : above;
  double height = 0;
  for (std::uint32_t v : movedRing)
    height += (*pos)[v].y();
  height /= static_cast<double>(movedRing.size());
  EXPECT_NEAR(height, level, 0.003);
  EXPECT_NEAR(moved->moved, height - (lower ? contourHeight("t10", 2) : contourHeight("t10", 3)), 1e-6);
  // Its vertices stay on the skin's surface (on their column's edge); every other vertex stays put.
  Mesh skin;
  skin.positions = before;
  skin.triangles = generic().skin.triangles;
  auto caster = RayCaster::build(skin);
  ASSERT_TRUE(caster);
  std::vector<std::uint8_t> inRing(before.size(), 0);
  for (std::uint32_t v : movedRing)
    inRing[v] = 1;
  std::vector<Vec3f> pts;
  for (std::uint32_t v : movedRing)
    pts.push_back((*pos)[v].cast<float>());
  std::vector<ClosestPoint> cp(pts.size());
  caster->closestPoints(pts, 1.0f, cp);
  for (const ClosestPoint& c : cp)
    EXPECT_LT(c.distance, 1e-4);
  for (std::size_t v = 0; v < before.size(); ++v) {
    if (!inRing[v]) {
      EXPECT_LT(((*pos)[v] - before[v]).norm(), 1e-9) << v;
    }
  }
  EXPECT_TRUE(avatar::checkFitted(generic(), fitted));
}

TEST(BustRow, TheRefinedAvatarReachesTheRidge) {
  const double level = ridgeLevel();
  const Mesh scan = ridgedScan(level);
  RefineOptions options;
  options.similarityIterations = 0;
  options.rigidIterations = 0;
  options.correctPosture = false;
  options.maxStep = 0.03;  // the ring's move stands 15 mm out of its neighbours' on this steep a ridge
  auto frontGap = [&](bool bustRow) {
    options.bustRow = bustRow;
    avatar::FittedBody fitted = avatar::genericFitted(generic());
    auto report = refineToScan(generic(), scan, {}, options, fitted);
    EXPECT_TRUE(report) << report.error().toString();
    EXPECT_EQ(report->bustRow >= 0, bustRow);
    auto mesh = avatar::captureMesh(generic(), fitted);
    EXPECT_TRUE(mesh);
    double reach = -1e9;  // the avatar's most prominent front within 5 mm of the ridge
    for (double y = level - 0.005; y <= level + 0.005; y += 0.0005)
      reach = std::max(reach, frontAt(*mesh, y));
    return frontAt(scan, level) - reach;
  };
  const double without = frontGap(false), with = frontGap(true);
  EXPECT_GT(without, 0.010) << "two rings around the ridge cut it";
  EXPECT_LT(with, 0.005) << "the ring at the level lands on it";
  EXPECT_LT(with, without / 3);
}

TEST(BustRow, TheKeyTurnsItOff) {
  const ConfigSchema schema = refineConfigSchema();
  auto config = Config::parse("fitting:\n  refine:\n    bust_row: false\n", "test", schema);
  ASSERT_TRUE(config) << config.error().toString();
  auto options = refineOptionsFromConfig(*config);
  ASSERT_TRUE(options);
  EXPECT_FALSE(options->bustRow);
  EXPECT_TRUE(RefineOptions{}.bustRow);
}

}  // namespace
}  // namespace station::refine
