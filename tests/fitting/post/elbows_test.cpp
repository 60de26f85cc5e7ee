// The elbow ring onto the arm's bend: a generic body whose left elbow is bent and whose elbow ring was slid
// 4 cm down the forearm (the surface unchanged, only where its rings lie) gets the ring back onto the bend.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/raycast/ray_caster.h"
#include "fitting/hanim/hanim.h"
#include "fitting/post/post_internal.h"

namespace station::post {
namespace {

const body::GenericBody& generic() {
  return body::buildGenericBody();
}

Vec3 elbowRingCentre(const std::vector<Vec3>& p, const char* segment) {
  const auto& ring = generic().segments[*hanim::segmentIndex(segment)].contours.front();
  Vec3 c = Vec3::Zero();
  for (std::uint32_t v : ring)
    c += p[v];
  return c / static_cast<double>(ring.size());
}

TEST(PostElbows, TheElbowRingSlidesBackOntoTheArmsBend) {
  avatar::FittedBody fitted = avatar::genericFitted(generic());
  fitted.pose.rotations[*hanim::jointIndex("l_elbow")] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Vec3::UnitX()));
  auto bent = avatar::capturePositions(generic(), fitted);
  ASSERT_TRUE(bent);
  const Vec3 bend = elbowRingCentre(*bent, "l_forearm");  // the skin bends at the generic's elbow ring
  // The ring 4 cm down the forearm, the arm's surface as it was.
  std::vector<Vec3> slid = *bent;
  ASSERT_TRUE(detail::slideElbowRing(generic(), "l", 0.04, slid));
  EXPECT_NEAR((elbowRingCentre(slid, "l_forearm") - bend).norm(), 0.04, 0.01);
  auto rest = avatar::restFromCapture(generic(), fitted, slid);
  ASSERT_TRUE(rest);
  fitted.restPositions = *rest;

  PostReport report;
  ASSERT_TRUE(detail::elbowRingsOntoBend(generic(), fitted, report));
  ASSERT_EQ(report.elbowMoves.size(), 2u);
  EXPECT_EQ(report.elbowMoves[0].first, "l_elbow");
  EXPECT_NEAR(report.elbowMoves[0].second, -0.04, 0.015);
  EXPECT_EQ(report.elbowMoves[1].second, 0.0) << "the straight right arm stays";
  auto after = avatar::capturePositions(generic(), fitted);
  ASSERT_TRUE(after);
  EXPECT_LT((elbowRingCentre(*after, "l_forearm") - bend).norm(), 0.015) << "the ring is back on the bend";
  // The arm keeps its surface (every vertex within 2.5 mm of the bent arm's skin: slid twice along the chords
  // between rings, across the bend), the rest of the body its
  // vertices.
  Mesh skin;
  skin.positions = *bent;
  skin.triangles = generic().skin.triangles;
  auto caster = RayCaster::build(skin);
  ASSERT_TRUE(caster);
  std::vector<Vec3f> pts;
  for (const Vec3& p : *after)
    pts.push_back(p.cast<float>());
  std::vector<ClosestPoint> cp(pts.size());
  caster->closestPoints(pts, 1.0f, cp);
  double worst = 0;
  std::size_t movedElsewhere = 0;
  for (std::size_t v = 0; v < pts.size(); ++v) {
    worst = std::max(worst, static_cast<double>(cp[v].distance));
    const int seg = generic().grid[v].segment;
    const bool leftArm =
        seg == *hanim::segmentIndex("l_upperarm") || seg == *hanim::segmentIndex("l_forearm");
    if (!leftArm && ((*after)[v] - slid[v]).norm() > 1e-9) ++movedElsewhere;
  }
  EXPECT_LT(worst, 0.0025);
  EXPECT_EQ(movedElsewhere, 0u);
}

TEST(PostElbows, NoSlideTooFarOrPastTheArmsEnds) {
  std::vector<Vec3> p = generic().skin.positions;
  EXPECT_FALSE(detail::slideElbowRing(generic(), "l", 0.5, p)) << "past the wrist";
  EXPECT_FALSE(detail::slideElbowRing(generic(), "r", -0.5, p)) << "past the armpit";
  EXPECT_FALSE(detail::slideElbowRing(generic(), "x", 0.01, p)) << "no such arm";
  EXPECT_EQ(p, generic().skin.positions);
}

}  // namespace
}  // namespace station::post
