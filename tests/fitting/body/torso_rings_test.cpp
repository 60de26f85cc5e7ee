// The torso rings and moving one to a height along the skin.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fitting/body/torso_rings.h"

namespace station::body {
namespace {

double ringHeight(const std::vector<Vec3>& p, const std::vector<std::uint32_t>& ring) {
  double sum = 0;
  for (std::uint32_t v : ring)
    sum += p[v].y();
  return sum / static_cast<double>(ring.size());
}

TEST(TorsoRings, RunFromTheWaistToTheChestEachOnce) {
  const GenericBody& body = buildGenericBody();
  const auto rings = torsoRings(body);
  ASSERT_GE(rings.size(), 8u);  // l1, t10 and t6 share their boundary rings
  for (std::size_t r = 0; r < rings.size(); ++r) {
    EXPECT_EQ(rings[r]->size(), rings[0]->size());
    if (r > 0) {
      EXPECT_GT(ringHeight(body.skin.positions, *rings[r]),
                ringHeight(body.skin.positions, *rings[r - 1]) + 0.005);
    }
  }
}

TEST(TorsoRings, TheNearestRingSlidesAlongItsColumnsAtMostPartWay) {
  const GenericBody& body = buildGenericBody();
  const auto rings = torsoRings(body);
  const std::vector<Vec3>& start = body.skin.positions;
  const double r3 = ringHeight(start, *rings[3]), r4 = ringHeight(start, *rings[4]);
  // A third of the way from ring 3 to ring 4: ring 3 moves there, its vertices on the edges to ring 4.
  std::vector<Vec3> p = start;
  const RingSlide s = slideRingToHeight(body, r3 + (r4 - r3) / 3, p);
  EXPECT_EQ(s.ring, 3);
  EXPECT_NEAR(s.moved, (r4 - r3) / 3, 1e-9);
  EXPECT_NEAR(ringHeight(p, *rings[3]), r3 + (r4 - r3) / 3, 1e-9);
  for (std::size_t k = 0; k < rings[3]->size(); ++k) {
    const Vec3 a = start[(*rings[3])[k]], b = start[(*rings[4])[k]];
    EXPECT_NEAR(((p[(*rings[3])[k]] - a).cross(b - a)).norm(), 0.0, 1e-12) << "on the column's edge";
  }
  std::size_t others = 0;
  for (std::size_t v = 0; v < p.size(); ++v)
    others += p[v] != start[v] ? 1 : 0;
  EXPECT_EQ(others, rings[3]->size()) << "nothing else moves";
  // Halfway between two rings: the nearer moves 45 % of the gap, no more.
  p = start;
  const RingSlide half = slideRingToHeight(body, r3 + 0.5001 * (r4 - r3), p);
  EXPECT_EQ(half.ring, 4);
  EXPECT_NEAR(half.moved, -0.45 * (r4 - r3), 1e-9);
  // Within a millimetre, outside the torso's range (the end rings never move) or not a height: nothing.
  p = start;
  EXPECT_EQ(slideRingToHeight(body, r3 + 0.0005, p).ring, -1);
  EXPECT_EQ(slideRingToHeight(body, std::numeric_limits<double>::quiet_NaN(), p).ring, -1);
  const double bottom = ringHeight(start, *rings[0]);
  const RingSlide low = slideRingToHeight(body, bottom - 0.2, p);
  EXPECT_EQ(low.ring, 1) << "the lowest ring stays; the next one moves down towards it";
  EXPECT_NEAR(low.moved, 0.45 * (bottom - ringHeight(start, *rings[1])), 1e-9);
}

}  // namespace
}  // namespace station::body
