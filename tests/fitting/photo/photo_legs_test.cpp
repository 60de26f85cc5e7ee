// Photo-cloning the lower legs of a MakeHuman visitor whose shins stand upright (the generic's lean back 10
// cm from knee to ankle): the ankle centre must stay inside the foot, above the heel, and the shin must meet
// the foot without a step. (Before: the ankle sat 1-3 cm behind the heel and the instep had a 2-3 cm notch.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "core/raycast/ray_caster.h"
#include "fitting/avatar/avatar.h"
#include "fitting/hanim/hanim.h"
#include "fitting/photo/photo_clone.h"
#include "sim/booth.h"
#include "tests/fitting/photo/booth_views.h"
#include "tests/support/test_data.h"

namespace station::photo {
namespace {

TEST(PhotoLegs, AnkleAboveTheHeelAndTheShinMeetsTheFoot) {
  STATION_REQUIRE_SHARED(base, "bodies/makehuman/base.obj");
  const body::GenericBody& generic = body::buildGenericBody();
  sim::SimOptions o;
  o.body.source = sim::BodySource::kMakeHuman;
  o.body.makehumanDir = base.parent_path();
  o.body.makehumanPreset = "male_heavy_short";
  o.rig.preset = sim::RigPreset::kNone;
  o.rig.extraHeads.push_back(sim::makeHead("probe", {0, 1, 2}, {0, 1, 0}, 64, 48, 58, 0.4, 3.0));
  auto booth = sim::SimBooth::create(o);
  ASSERT_TRUE(booth) << booth.error().message();
  PhotoOptions options;
  options.texture = false;
  options.fitFace = false;
  auto r = photoClone(generic, testing::viewsOf(**booth), options);
  ASSERT_TRUE(r) << r.error().message();
  auto skin = avatar::capturePositions(generic, r->body);
  auto joints = avatar::captureJointCentres(r->body);
  ASSERT_TRUE(skin && joints);
  auto caster = RayCaster::build((*booth)->body().mesh);
  ASSERT_TRUE(caster) << caster.error().message();
  const int lowerShin[2] = {*hanim::segmentIndex("l_hindfoot"), *hanim::segmentIndex("r_hindfoot")};
  for (int s = 0; s < 2; ++s) {
    const char* side = s == 0 ? "left" : "right";
    const Vec3 ankle = (*joints)[*hanim::jointIndex(s == 0 ? "l_ankle" : "r_ankle")];
    // The foot below the ankle (skin under 6 cm on this side): its heel and toe along z.
    double heel = 1e9, toe = -1e9;
    for (const Vec3& p : *skin)
      if (p.y() < 0.06 && (s == 0 ? p.x() > 0.03 : p.x() < -0.03)) {
        heel = std::min(heel, p.z());
        toe = std::max(toe, p.z());
      }
    ASSERT_LT(heel, toe) << side;
    std::printf("%s: heel %.3f ankle %.3f toe %.3f (m)\n", side, heel, ankle.z(), toe);
    EXPECT_GT(ankle.z() - heel, 0.02) << side << " ankle centre at least 2 cm in front of the heel";
    EXPECT_GT(toe - ankle.z(), 0.08) << side << " ankle centre within 8 cm of the toe tip";
    // The lower shin (the skin the ankle drives) lies on the visitor's: no notch above the instep.
    std::vector<Eigen::Vector3f> points;
    for (std::uint32_t v : generic.segments[lowerShin[s]].vertices)
      points.push_back((*skin)[v].cast<float>());
    std::vector<ClosestPoint> closest(points.size());
    caster->closestPoints(points, 0.2f, closest);
    std::vector<float> d;
    for (const ClosestPoint& c : closest)
      d.push_back(c.found() ? c.distance : 0.2f);
    std::sort(d.begin(), d.end());
    const float p95 = d[static_cast<std::size_t>(0.95 * (d.size() - 1))];
    std::printf("%s lower shin: %zu vertices, p95 %.1f mm from the truth\n", side, d.size(), 1000 * p95);
    EXPECT_LT(p95, 0.015f) << side << " lower shin";
  }
}

}  // namespace
}  // namespace station::photo
