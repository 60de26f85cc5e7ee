// Reference bodies: built-in visitor, MakeHuman shaping/posing, files, placement, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/fs.h"
#include "core/image.h"
#include "core/meshio/mesh_io.h"
#include "core/render/render.h"
#include "sim/body.h"
#include "tests/support/test_data.h"

namespace station::sim {
namespace {

const NamedPoint* findPoint(const std::vector<NamedPoint>& points, const std::string& name) {
  for (const NamedPoint& p : points) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

TEST(BuiltinBody, IsAClosedPersonInTheHanimFrame) {
  BodyOptions o;
  auto body = loadBody(o);
  ASSERT_TRUE(body) << body.error().toString();
  const Mesh& m = body->mesh;
  EXPECT_GE(m.triangleCount(), 20000u);
  EXPECT_LE(m.triangleCount(), 60000u);
  const EdgeReport edges = analyseEdges(m);
  EXPECT_TRUE(edges.closed()) << edges.boundaryEdges << " boundary, " << edges.nonManifoldEdges
                              << " non-manifold";
  EXPECT_EQ(edges.misorientedEdges, 0u);
  EXPECT_EQ(connectedComponents(m).count(), 1u);
  EXPECT_GT(signedVolume(m), 0.04);  // outward-facing, a ~65 kg body is ~0.065 m^3
  EXPECT_LT(signedVolume(m), 0.12);
  const Eigen::AlignedBox3d box = boundingBox(m);
  EXPECT_NEAR(box.min().y(), 0.0, 1e-9);
  EXPECT_NEAR(box.max().y(), 1.70, 0.03);
  EXPECT_TRUE(m.hasColours());
  ASSERT_EQ(body->materials.size(), m.vertexCount());
  // Hair on top of the head (so hair dropout has something to do), skin on the face.
  const NamedPoint* crown = findPoint(body->landmarks, "crown");
  ASSERT_NE(crown, nullptr);
  std::size_t hair = 0;
  for (std::size_t v = 0; v < m.vertexCount(); ++v)
    hair += body->materials[v] == Material::kHair;
  EXPECT_GT(hair, 200u);
  // A-pose: the wrists are well away from the hips, and the left one is at +X.
  const NamedPoint* lw = findPoint(body->joints, "l_wrist");
  const NamedPoint* rw = findPoint(body->joints, "r_wrist");
  ASSERT_TRUE(lw && rw);
  EXPECT_GT(lw->position.x(), 0.35);
  EXPECT_LT(rw->position.x(), -0.35);
  // Facing +Z: the nose tip is in front of the head centre.
  const NamedPoint* nose = findPoint(body->landmarks, "nose_tip");
  ASSERT_NE(nose, nullptr);
  EXPECT_GT(nose->position.z(), 0.05);
}

TEST(BuiltinBody, IsDeterministic) {
  BodyOptions o;
  o.builtinGridMetres = 0.02;
  auto a = loadBody(o);
  auto b = loadBody(o);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->mesh.positions, b->mesh.positions);
  EXPECT_EQ(a->mesh.triangles, b->mesh.triangles);
}

TEST(BuiltinBody, PoseBendsTheElbowAndRaisesTheArm) {
  BodyOptions o;
  o.builtinGridMetres = 0.02;
  auto rest = loadBody(o);
  o.pose = {singleRotation("l_elbow", 90), singleRotation("r_shoulder", 30)};
  auto posed = loadBody(o);
  ASSERT_TRUE(rest && posed) << (posed ? "" : posed.error().toString());
  const Vec3 restWrist = findPoint(rest->joints, "l_wrist")->position;
  const Vec3 wrist = findPoint(posed->joints, "l_wrist")->position;
  const Vec3 elbowPos = findPoint(posed->joints, "l_elbow")->position;
  // Flexed 90 degrees: the forearm points forward (+Z).
  EXPECT_GT(wrist.z() - elbowPos.z(), 0.2);
  EXPECT_LT(std::abs(restWrist.z() - findPoint(rest->joints, "l_elbow")->position.z()), 0.05);
  // Raised arm: the right wrist is higher than at rest.
  EXPECT_GT(findPoint(posed->joints, "r_wrist")->position.y(),
            findPoint(rest->joints, "r_wrist")->position.y() + 0.1);
  EXPECT_TRUE(analyseEdges(posed->mesh).closed());
}

TEST(BuiltinBody, UnknownJointIsNamed) {
  BodyOptions o;
  o.builtinGridMetres = 0.02;
  o.pose = {singleRotation("l_tail", 10)};
  auto body = loadBody(o);
  ASSERT_FALSE(body);
  EXPECT_NE(body.error().message().find("sim.body.pose.l_tail"), std::string::npos) << body.error().message();
}

TEST(MakeHumanBody, BaseMatchesBodyOnlyFile) {
  STATION_REQUIRE_SHARED(bodyOnly, "bodies/makehuman/base_body_only.obj");
  BodyOptions o;
  o.source = BodySource::kMakeHuman;
  o.makehumanDir = bodyOnly.parent_path();
  auto body = makeMakeHumanBody(o);
  ASSERT_TRUE(body) << body.error().toString();
  auto reference = readMesh(bodyOnly);
  ASSERT_TRUE(reference);
  ASSERT_EQ(body->mesh.vertexCount(), reference->vertexCount());
  double worst = 0;
  for (std::size_t v = 0; v < reference->vertexCount(); ++v) {
    worst = std::max(worst, (body->mesh.positions[v] - 0.1 * reference->positions[v]).norm());
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(MakeHumanBody, PresetMatchesDerivedFile) {
  STATION_REQUIRE_SHARED(male, "bodies/makehuman/mh_male_average.obj");
  BodyOptions o;
  o.source = BodySource::kMakeHuman;
  o.makehumanDir = male.parent_path();
  o.makehumanPreset = "male_average";
  auto body = makeMakeHumanBody(o);
  ASSERT_TRUE(body) << body.error().toString();
  auto reference = readMesh(male);
  ASSERT_TRUE(reference);
  ASSERT_EQ(body->mesh.vertexCount(), reference->vertexCount());
  double worst = 0;
  for (std::size_t v = 0; v < reference->vertexCount(); ++v) {
    worst = std::max(worst, (body->mesh.positions[v] - 0.1 * reference->positions[v]).norm());
  }
  EXPECT_LT(worst, 2e-5);  // files store 4 decimals of decimetres
}

TEST(MakeHumanBody, PoseMovesLimbsAndKeepsTopology) {
  STATION_REQUIRE_SHARED(skel, "bodies/makehuman/default.mhskel");
  BodyOptions o;
  o.source = BodySource::kMakeHuman;
  o.makehumanDir = skel.parent_path();
  auto rest = loadBody(o);
  JointRotation elbow{"l_elbow", true, 60, Eigen::Vector3d::Zero()};
  JointRotation arm{"r_shoulder", true, -25, Eigen::Vector3d::Zero()};
  JointRotation leg{"l_hip", true, 15, Eigen::Vector3d::Zero()};
  o.pose = {elbow, arm, leg};
  auto posed = loadBody(o);
  ASSERT_TRUE(rest && posed) << (posed ? "" : posed.error().toString());
  EXPECT_EQ(posed->mesh.triangles, rest->mesh.triangles);
  auto at = [](const SimBody& b, const char* name) { return findPoint(b.joints, name)->position; };
  // The forearm turned by the asked 60 degrees about the elbow, towards +Z.
  const Vec3 d0 = (at(*rest, "l_wrist") - at(*rest, "l_elbow")).normalized();
  const Vec3 d1 = (at(*posed, "l_wrist") - at(*posed, "l_elbow")).normalized();
  EXPECT_NEAR(std::acos(std::clamp(d0.dot(d1), -1.0, 1.0)) * 180 / M_PI, 60.0, 1.0);
  EXPECT_GT(d1.z(), d0.z());
  // The right arm lowered, the left leg spread (the feet are re-centred, so compare the ankle distance).
  EXPECT_LT(at(*posed, "r_wrist").y(), at(*rest, "r_wrist").y() - 0.05);
  const double spread0 = (at(*rest, "l_ankle") - at(*rest, "r_ankle")).norm();
  const double spread1 = (at(*posed, "l_ankle") - at(*posed, "r_ankle")).norm();
  EXPECT_GT(spread1, spread0 + 0.15);
  // Placed: feet on the floor.
  EXPECT_NEAR(boundingBox(posed->mesh).min().y(), 0.0, 1e-9);
  // Clothing from the skeleton: shirt, trousers, shoes and skin are all there.
  std::size_t counts[5] = {0, 0, 0, 0, 0};
  for (Material m : posed->materials)
    ++counts[static_cast<int>(m)];
  for (int k = 0; k < 5; ++k)
    EXPECT_GT(counts[k], 100u) << materialName(static_cast<Material>(k));
}

TEST(MakeHumanBody, MissingTargetIsNamed) {
  STATION_REQUIRE_SHARED(skel, "bodies/makehuman/default.mhskel");
  BodyOptions o;
  o.source = BodySource::kMakeHuman;
  o.makehumanDir = skel.parent_path();
  o.targets["no-such-target"] = 0.5;
  auto body = loadBody(o);
  ASSERT_FALSE(body);
  EXPECT_NE(body.error().message().find("no-such-target"), std::string::npos);
}

TEST(FileBody, MakeHumanFileIsPlacedAndColoured) {
  STATION_REQUIRE_SHARED(path, "bodies/makehuman/mh_female_average.obj");
  BodyOptions o;
  o.source = BodySource::kFile;
  o.path = path;
  auto body = loadBody(o);
  ASSERT_TRUE(body) << body.error().toString();
  const Eigen::AlignedBox3d box = boundingBox(body->mesh);
  EXPECT_NEAR(box.sizes().y(), 1.6054, 0.002);  // decimetres detected
  EXPECT_NEAR(box.min().y(), 0.0, 1e-9);
  EXPECT_TRUE(body->mesh.hasColours());
}

class BadBodyFile : public ::testing::Test {
 protected:
  std::filesystem::path write(const std::string& name, const Mesh& mesh) {
    const auto dir = station::testing::makeTempDir("sim_body");
    const auto path = dir / name;
    EXPECT_TRUE(writePly(path, mesh));
    return path;
  }
  static Mesh box(double size) {
    Mesh m;
    for (int i = 0; i < 8; ++i)
      m.positions.push_back(size * Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
    const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                          {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (const auto& t : f)
      m.triangles.push_back(Tri(t[0], t[1], t[2]));
    return m;
  }
};

TEST_F(BadBodyFile, CubeIsNotAPerson) {
  BodyOptions o;
  o.source = BodySource::kFile;
  o.path = write("cube.ply", box(1.7));
  o.units = "m";
  auto body = loadBody(o);
  ASSERT_FALSE(body);
  EXPECT_NE(body.error().message().find("cube.ply"), std::string::npos) << body.error().message();
  EXPECT_NE(body.error().message().find("not a person"), std::string::npos) << body.error().message();
}

TEST_F(BadBodyFile, FiftyMetreMeshIsNotAPerson) {
  BodyOptions o;
  o.source = BodySource::kFile;
  Mesh tall = box(1.0);
  for (Vec3& p : tall.positions)
    p = Vec3(p.x() * 10, p.y() * 50, p.z() * 5);
  o.path = write("tower.ply", tall);
  o.units = "m";
  auto body = loadBody(o);
  ASSERT_FALSE(body);
  EXPECT_NE(body.error().message().find("tower.ply"), std::string::npos) << body.error().message();
  o.units = "auto";
  body = loadBody(o);
  ASSERT_FALSE(body);
  EXPECT_NE(body.error().message().find("tower.ply"), std::string::npos) << body.error().message();
}

TEST_F(BadBodyFile, EmptyFileIsNamed) {
  const auto dir = station::testing::makeTempDir("sim_body_empty");
  const auto path = dir / "empty.obj";
  ASSERT_TRUE(writeFileAtomic(path, ""));
  BodyOptions o;
  o.source = BodySource::kFile;
  o.path = path;
  auto body = loadBody(o);
  ASSERT_FALSE(body);
  EXPECT_NE(body.error().message().find("empty.obj"), std::string::npos) << body.error().message();
}

}  // namespace
}  // namespace station::sim
