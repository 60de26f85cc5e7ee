// The H-Anim LOA-2 tables: counts, names, tree, aliases, default centres and sites.
#include "fitting/hanim/hanim.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace station::hanim {
namespace {

TEST(HanimTest, HasSeventyOneJointsEighteenAtLoa1) {
  EXPECT_EQ(joints().size(), 71u);
  EXPECT_EQ(jointsAtLoa(2).size(), 71u);
  EXPECT_EQ(jointsAtLoa(1).size(), 18u);
  EXPECT_EQ(jointsAtLoa(0).size(), 1u);
  EXPECT_EQ(jointsAtLoa(0).front(), 0);
}

TEST(HanimTest, NamesAndAliasesAreUniqueAndRoundTrip) {
  std::set<std::string> names, aliases, segments;
  for (int i = 0; i < kJointCount; ++i) {
    const JointDef& j = joints()[i];
    EXPECT_TRUE(names.insert(std::string(j.name)).second) << j.name;
    EXPECT_TRUE(aliases.insert(std::string(j.alias)).second) << j.alias;
    EXPECT_TRUE(segments.insert(std::string(j.segment)).second) << j.segment;
    EXPECT_EQ(jointIndex(j.name), i);
    EXPECT_EQ(jointIndex(j.alias), i);
    EXPECT_EQ(segmentIndex(j.segment), i);
    EXPECT_EQ(segmentIndex(j.segmentAlias), i);
  }
  EXPECT_EQ(jointIndex("humanoid_root"), 0);
  EXPECT_EQ(joints()[*jointIndex("l_radiocarpal")].name, "l_wrist");
  EXPECT_EQ(joints()[*jointIndex("r_wrist")].alias, "r_radiocarpal");
  EXPECT_FALSE(jointIndex("l_elbowz").has_value());
  EXPECT_FALSE(jointIndex("vl4").has_value());  // LOA 3, not in the station skeleton
}

TEST(HanimTest, ParentsFormOneTreeRootedAtHumanoidRoot) {
  EXPECT_EQ(joints()[0].name, "HumanoidRoot");
  EXPECT_EQ(joints()[0].parent, -1);
  for (int i = 1; i < kJointCount; ++i) {
    const int p = joints()[i].parent;
    ASSERT_GE(p, 0) << joints()[i].name;
    EXPECT_LT(p, i) << "parents precede children: " << joints()[i].name;
    EXPECT_TRUE(isAncestorOrSelf(0, i));
  }
  EXPECT_EQ(joints()[*jointIndex("skullbase")].parent, *jointIndex("vc2"));
  EXPECT_EQ(joints()[*jointIndex("vl3")].parent, *jointIndex("vl5"));
  EXPECT_EQ(joints()[*jointIndex("l_sternoclavicular")].parent, *jointIndex("vt1"));
  EXPECT_EQ(joints()[*jointIndex("l_index0")].parent, *jointIndex("l_wrist"));
  // LOA-1 effective parents (hanim-facts §2.1).
  EXPECT_EQ(parentAtLoa(*jointIndex("skullbase"), 1), *jointIndex("vl5"));
  EXPECT_EQ(parentAtLoa(*jointIndex("l_shoulder"), 1), *jointIndex("vl5"));
  EXPECT_EQ(parentAtLoa(*jointIndex("r_midtarsal"), 1), *jointIndex("r_ankle"));
  EXPECT_EQ(children(*jointIndex("l_wrist")).size(), 5u);
}

TEST(HanimTest, LoaOfSomeJoints) {
  EXPECT_EQ(joints()[*jointIndex("l_subtalar")].loa, 2);
  EXPECT_EQ(joints()[*jointIndex("l_midtarsal")].loa, 1);
  EXPECT_EQ(joints()[*jointIndex("vl5")].loa, 1);
  EXPECT_EQ(joints()[*jointIndex("vt1")].loa, 2);
}

TEST(HanimTest, DefaultCentresEqualTheTableLeftAndMirrorToTheRight) {
  const JointDef& lHip = joints()[*jointIndex("l_hip")];
  EXPECT_EQ(lHip.tableCentre, Eigen::Vector3d(0.0961, 0.9124, -0.0001));
  EXPECT_EQ(lHip.centre, lHip.tableCentre);
  const JointDef& rHip = joints()[*jointIndex("r_hip")];
  EXPECT_EQ(rHip.tableCentre, Eigen::Vector3d(-0.0950, 0.9171, 0.0029));  // the spec's asymmetric value
  EXPECT_EQ(rHip.centre, Eigen::Vector3d(-0.0961, 0.9124, -0.0001));
  EXPECT_EQ(rHip.source, PositionSource::kMirrored);
  EXPECT_EQ(joints()[*jointIndex("l_wrist")].centre, Eigen::Vector3d(0.1984, 0.8663, -0.0583));
  EXPECT_EQ(joints()[0].centre, Eigen::Vector3d(0.0, 0.8240, 0.0277));
  EXPECT_EQ(joints()[*jointIndex("skullbase")].tableCentre.y(), 1.6209);
  EXPECT_EQ(joints()[*jointIndex("skullbase")].centre.x(), 0.0);
  for (const JointDef& j : joints()) {
    const JointDef& m = joints()[j.mirror];
    EXPECT_EQ(j.centre, Eigen::Vector3d(-m.centre.x(), m.centre.y(), m.centre.z())) << j.name;
    EXPECT_EQ(m.mirror, jointIndex(j.name).value());
    if (j.side == Side::kLeft) {
      EXPECT_GT(j.centre.x(), 0.0) << j.name;
    }
  }
}

TEST(HanimTest, SitesHaveNamesSegmentsAndSymmetricPositions) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < sites().size(); ++i) {
    const SiteDef& s = sites()[i];
    EXPECT_TRUE(names.insert(std::string(s.name)).second) << s.name;
    EXPECT_EQ(siteIndex(s.name), static_cast<int>(i));
    if (!s.alias.empty()) {
      EXPECT_EQ(siteIndex(s.alias), static_cast<int>(i)) << s.alias;
    }
    ASSERT_GE(s.joint, 0);
    ASSERT_LT(s.joint, kJointCount);
    const SiteDef& m = sites()[s.mirror];
    EXPECT_EQ(s.position, Eigen::Vector3d(-m.position.x(), m.position.y(), m.position.z())) << s.name;
  }
  for (const char* required : {"skull_tip",
                               "sellion",
                               "supramenton",
                               "menton",
                               "l_acromion",
                               "r_acromion",
                               "l_axilla_ant",
                               "r_axilla_post",
                               "l_thelion",
                               "r_thelion",
                               "navel",
                               "waist_preferred_post",
                               "crotch",
                               "l_trochanterion",
                               "r_knee_crease",
                               "l_lateral_malleolus",
                               "r_medial_malleolus",
                               "l_radial_styloid",
                               "r_ulnar_styloid",
                               "l_thumb_distal_tip",
                               "r_pinky_distal_tip",
                               "l_calcaneous_post",
                               "r_forefoot_tip"}) {
    EXPECT_TRUE(siteIndex(required).has_value()) << required;
  }
  const SiteDef& tip = sites()[*siteIndex("skull_vertex")];
  EXPECT_EQ(tip.name, "skull_tip");
  EXPECT_EQ(tip.tablePosition, Eigen::Vector3d(0.0050, 1.7504, 0.0055));
  EXPECT_EQ(tip.position, Eigen::Vector3d(0.0, 1.7504, 0.0055));
  EXPECT_EQ(sites()[*siteIndex("rib10_midspine")].joint, *jointIndex("vl3"));  // l2 folds into l3
  EXPECT_EQ(sites()[*siteIndex("l_thelion")].joint, *jointIndex("vt10"));      // t9 folds into t10
  EXPECT_EQ(sites()[*siteIndex("menton")].source, PositionSource::kEstimated);
}

}  // namespace
}  // namespace station::hanim
