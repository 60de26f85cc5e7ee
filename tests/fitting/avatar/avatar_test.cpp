// FittedBody posing: capture positions follow the pose, inverse skinning gives the rest shape back, and
// malformed bodies are refused with the field named.

#include <gtest/gtest.h>

#include <cmath>

#include "fitting/avatar/avatar.h"
#include "fitting/avatar/avatar_io.h"
#include "fitting/hanim/hanim.h"

namespace station::avatar {
namespace {

std::size_t jointIndex(const std::string& name) {
  const auto& joints = hanim::joints();
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return j;
  ADD_FAILURE() << "no joint " << name;
  return 0;
}

TEST(Avatar, IdentityPoseReproducesRestPositions) {
  const body::GenericBody& b = body::buildGenericBody();
  const FittedBody fitted = genericFitted(b);
  ASSERT_TRUE(checkFitted(b, fitted));
  auto capture = capturePositions(b, fitted);
  ASSERT_TRUE(capture) << capture.error().toString();
  double worst = 0;
  for (std::size_t v = 0; v < capture->size(); ++v)
    worst = std::max(worst, ((*capture)[v] - b.skin.positions[v]).norm());
  EXPECT_LT(worst, 1e-12);
}

TEST(Avatar, PosedThenUnposedIsTheRestShape) {
  const body::GenericBody& b = body::buildGenericBody();
  FittedBody fitted = genericFitted(b);
  fitted.pose.rotations[jointIndex("l_shoulder")] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()));
  fitted.pose.rotations[jointIndex("r_elbow")] =
      Eigen::Quaterniond(Eigen::AngleAxisd(-0.8, Eigen::Vector3d::UnitX()));
  fitted.pose.rotations[0] = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  fitted.pose.rootTranslation = Vec3(0.05, 0.0, -0.03);
  auto capture = capturePositions(b, fitted);
  ASSERT_TRUE(capture);
  // The left hand moved outwards (abduction raises it towards +X) and the posed body is not the rest body.
  const std::size_t wrist = jointIndex("l_wrist");
  auto centres = captureJointCentres(fitted);
  ASSERT_TRUE(centres);
  EXPECT_GT((*centres)[wrist].x(), b.jointCentres[wrist].x() + 0.1);
  auto rest = restFromCapture(b, fitted, *capture);
  ASSERT_TRUE(rest) << rest.error().toString();
  double worst = 0;
  for (std::size_t v = 0; v < rest->size(); ++v)
    worst = std::max(worst, ((*rest)[v] - b.skin.positions[v]).norm());
  EXPECT_LT(worst, 1e-9);
}

TEST(Avatar, CaptureMeshHasTheGenericTopology) {
  const body::GenericBody& b = body::buildGenericBody();
  auto mesh = captureMesh(b, genericFitted(b));
  ASSERT_TRUE(mesh);
  EXPECT_EQ(mesh->triangles, b.skin.triangles);
  EXPECT_EQ(mesh->normals.size(), b.skin.positions.size());
  EXPECT_EQ(mesh->groupNames.size(), b.jointCentres.size());
}

TEST(Avatar, MalformedBodiesAreRefusedWithTheFieldNamed) {
  const body::GenericBody& b = body::buildGenericBody();
  FittedBody fitted = genericFitted(b);
  fitted.restPositions.pop_back();
  Status s = checkFitted(b, fitted);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("restPositions"), std::string::npos);
  fitted = genericFitted(b);
  fitted.pose.rotations[3] = Eigen::Quaterniond(2, 0, 0, 0);
  s = checkFitted(b, fitted);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("joint 3"), std::string::npos);
  fitted = genericFitted(b);
  fitted.restPositions[10].x() = std::nan("");
  EXPECT_FALSE(capturePositions(b, fitted));
  EXPECT_EQ(provenanceName(Provenance::kBlended), std::string("blended"));
}

TEST(AvatarIo, FitJsonRoundTripsExactlyAndRefusesOtherBodies) {
  const body::GenericBody& b = body::buildGenericBody();
  FittedBody fitted = genericFitted(b);
  fitted.restPositions[5] += Vec3(0.001234567891, -0.5e-9, 0.1);
  fitted.pose.rotations[jointIndex("l_knee")] = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Vec3::UnitX()));
  fitted.pose.rootTranslation = Vec3(0.01, 0.02, -0.03);
  fitted.provenance[7] = Provenance::kScan;
  fitted.scanDistance[7] = 0.0025f;
  auto back = fittedFromJson(fittedToJson(fitted), "fit.json", b);
  ASSERT_TRUE(back) << back.error().toString();
  EXPECT_EQ(back->restPositions, fitted.restPositions);
  EXPECT_EQ(back->restJointCentres, fitted.restJointCentres);
  EXPECT_TRUE(
      back->pose.rotations[jointIndex("l_knee")].isApprox(fitted.pose.rotations[jointIndex("l_knee")], 0));
  EXPECT_EQ(back->pose.rootTranslation, fitted.pose.rootTranslation);
  EXPECT_EQ(back->provenance[7], Provenance::kScan);
  EXPECT_FLOAT_EQ(back->scanDistance[7], 0.0025f);
  EXPECT_TRUE(std::isnan(back->scanDistance[8]));

  std::string text = fittedToJson(fitted);
  const std::string key = "\"generic_body_version\":" + std::to_string(body::kGenericBodyVersion);
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "\"generic_body_version\":999");
  auto old = fittedFromJson(text, "fit.json", b);
  ASSERT_FALSE(old);
  EXPECT_NE(old.error().message().find("station fit"), std::string::npos);
  EXPECT_FALSE(fittedFromJson("{\"generic_body_version\": 1", "fit.json", b));
}

}  // namespace
}  // namespace station::avatar
