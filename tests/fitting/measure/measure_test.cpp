// Measurements: tape-measure girths of analytic sections, the right piece of a multi-part section, and
// plausible values on the generic body (with measureAvatar == measureMesh on its capture skin).

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "fitting/hanim/hanim.h"
#include "fitting/measure/arm.h"
#include "fitting/measure/measure.h"
#include "sim/body.h"
#include "tests/support/test_data.h"

namespace station::measure {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Closed elliptic cylinder (semi-axes a along x, b along z) from y0 to y1 centred at (cx, cz).
Mesh ellipticCylinder(double a, double b, double y0, double y1, double cx = 0, double cz = 0, int n = 256) {
  Mesh m;
  const int rings = 8;
  for (int r = 0; r <= rings; ++r) {
    const double y = y0 + (y1 - y0) * r / rings;
    for (int i = 0; i < n; ++i) {
      const double t = 2 * kPi * i / n;
      m.positions.emplace_back(cx + a * std::cos(t), y, cz + b * std::sin(t));
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int i = 0; i < n; ++i) {
      const std::uint32_t p = r * n + i, q = r * n + (i + 1) % n;
      m.triangles.emplace_back(p, q + n, q);
      m.triangles.emplace_back(p, p + n, q + n);
    }
  }
  const std::uint32_t bottom = static_cast<std::uint32_t>(m.positions.size());
  m.positions.emplace_back(cx, y0, cz);
  m.positions.emplace_back(cx, y1, cz);
  for (int i = 0; i < n; ++i) {
    m.triangles.emplace_back(bottom, i, (i + 1) % n);
    m.triangles.emplace_back(bottom + 1, rings * n + (i + 1) % n, rings * n + i);
  }
  return m;
}

// The fitted body's capture joint centres by H-Anim name.
// Measurement values by key.
std::map<std::string, double> byKey(const std::vector<Measurement>& measurements) {
  std::map<std::string, double> v;
  for (const Measurement& m : measurements)
    v[m.key] = m.value;
  return v;
}

Landmarks jointLandmarks(const avatar::FittedBody& fitted) {
  Landmarks landmarks;
  auto centres = avatar::captureJointCentres(fitted);
  if (!centres) return landmarks;
  for (std::size_t j = 0; j < centres->size(); ++j)
    landmarks[std::string(hanim::joints()[j].name)] = (*centres)[j];
  return landmarks;
}

// The generic body in its default pose: its capture skin and its joint centres as landmarks.
struct GenericSkin {
  Result<Mesh> mesh;
  Landmarks landmarks;
};
GenericSkin genericSkin() {
  const body::GenericBody& generic = body::buildGenericBody();
  const avatar::FittedBody fitted = avatar::genericFitted(generic);
  return {avatar::captureMesh(generic, fitted), jointLandmarks(fitted)};
}

double ramanujan(double a, double b) {
  const double h = (a - b) * (a - b) / ((a + b) * (a + b));
  return kPi * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
}

TEST(Measure, EllipseSectionMatchesAnalyticPerimeter) {
  const Mesh m = ellipticCylinder(0.16, 0.11, 0.0, 1.0);
  auto g = convexGirth(m, Vec3(0, 0.43, 0), Vec3::UnitY());
  ASSERT_TRUE(g) << g.error().toString();
  EXPECT_NEAR(*g, ramanujan(0.16, 0.11), 0.01 * ramanujan(0.16, 0.11));
  // A circle cut at 30 degrees is an ellipse with semi-axes r and r / cos 30.
  const Mesh c = ellipticCylinder(0.05, 0.05, 0.0, 1.0);
  const Vec3 n(0, std::cos(kPi / 6), std::sin(kPi / 6));
  auto tilted = convexGirth(c, Vec3(0, 0.5, 0), n);
  ASSERT_TRUE(tilted) << tilted.error().toString();
  const double expected = ramanujan(0.05, 0.05 / std::cos(kPi / 6));
  EXPECT_NEAR(*tilted, expected, 0.01 * expected);
}

TEST(Measure, PicksThePieceAroundThePoint) {
  Mesh legs = ellipticCylinder(0.06, 0.06, 0.0, 0.8, 0.1, 0.0);
  appendMesh(legs, ellipticCylinder(0.08, 0.07, 0.0, 0.8, -0.12, 0.0));
  auto left = convexGirth(legs, Vec3(0.1, 0.4, 0), Vec3::UnitY());
  auto right = convexGirth(legs, Vec3(-0.12, 0.4, 0), Vec3::UnitY());
  ASSERT_TRUE(left);
  ASSERT_TRUE(right);
  EXPECT_NEAR(*left, 2 * kPi * 0.06, 0.01 * 2 * kPi * 0.06);
  EXPECT_NEAR(*right, ramanujan(0.08, 0.07), 0.01 * ramanujan(0.08, 0.07));
  EXPECT_FALSE(convexGirth(legs, Vec3(0, 2.0, 0), Vec3::UnitY()));  // above everything
}

// A fold or the inside of the mouth leaves a loop inside the skin's: the tape goes round the outside. A piece
// the plane cuts open (the mesh ends there) does not count as a loop when only loops are asked for.
TEST(Measure, TheTapeGoesRoundTheOutermostLoop) {
  Mesh nested = ellipticCylinder(0.06, 0.06, 0.0, 1.0);
  appendMesh(nested, ellipticCylinder(0.02, 0.02, 0.3, 0.7));
  auto g = convexGirth(nested, Vec3(0, 0.5, 0), Vec3::UnitY(), 0.3, true);
  ASSERT_TRUE(g) << g.error().toString();
  EXPECT_NEAR(*g, 2 * kPi * 0.06, 0.01 * 2 * kPi * 0.06) << "not the inner loop's " << 2 * kPi * 0.02;
  Mesh open = ellipticCylinder(0.06, 0.06, 0.0, 1.0);
  std::erase_if(open.triangles, [&](const Tri& t) {  // the wall's +x half gone: no closed loop left
    return open.positions[t[0]].x() + open.positions[t[1]].x() + open.positions[t[2]].x() > 0;
  });
  EXPECT_FALSE(convexGirth(open, Vec3(0, 0.5, 0), Vec3::UnitY(), 0.3, true));
  EXPECT_TRUE(convexGirth(open, Vec3(0, 0.5, 0), Vec3::UnitY(), 0.3, false)) << "the nearest piece otherwise";
}

TEST(Measure, GenericBodyMeasurementsArePlausible) {
  const body::GenericBody& generic = body::buildGenericBody();
  const avatar::FittedBody fitted = avatar::genericFitted(generic);
  auto ms = measureAvatar(generic, fitted);
  ASSERT_TRUE(ms) << ms.error().toString();
  std::map<std::string, double> v;
  for (const Measurement& m : *ms) {
    EXPECT_FALSE(m.isoName.empty());
    EXPECT_EQ(m.unit, "m");
    v[m.key] = m.value;
  }
  const Eigen::AlignedBox3d box = boundingBox(generic.skin);
  EXPECT_NEAR(v["stature"], box.max().y(), 1e-9);  // from the floor y = 0 to the vertex
  const std::map<std::string, std::pair<double, double>> ranges = {
      {"neck_girth", {0.28, 0.46}},      {"chest_girth", {0.75, 1.25}}, {"waist_girth", {0.6, 1.1}},
      {"hip_girth", {0.8, 1.25}},        {"thigh_girth", {0.4, 0.7}},   {"calf_girth", {0.28, 0.45}},
      {"upper_arm_girth", {0.2, 0.38}},  {"inseam", {0.65, 0.9}},       {"arm_length", {0.45, 0.7}},
      {"shoulder_breadth", {0.36, 0.55}}};
  for (const auto& [key, range] : ranges) {
    ASSERT_TRUE(v.count(key)) << key;
    EXPECT_GT(v[key], range.first) << key;
    EXPECT_LT(v[key], range.second) << key;
  }
  EXPECT_LT(v["waist_girth"], v["hip_girth"]);
  // Same numbers through measureMesh on the capture skin with the joint centres as landmarks.
  auto mesh = avatar::captureMesh(generic, fitted);
  ASSERT_TRUE(mesh);
  Landmarks landmarks = jointLandmarks(fitted);
  auto again = measureMesh(*mesh, landmarks);
  ASSERT_TRUE(again);
  ASSERT_EQ(again->size(), ms->size());
  for (std::size_t i = 0; i < ms->size(); ++i)
    EXPECT_DOUBLE_EQ((*again)[i].value, (*ms)[i].value);
  landmarks.erase("l_knee");
  auto missing = measureMesh(*mesh, landmarks);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("l_knee"), std::string::npos);
}

// A body whose shins are missing (a scan cut short, an odd pose) has no calf: with a `missing` list the calf
// girth is left out with its reason and every other measurement is still taken, as the station needs to
// deliver the avatar; without the list the calf is an error naming it.
TEST(Measure, OneMeasurementNotTakenDoesNotCostTheOthers) {
  const auto [mesh, landmarks] = genericSkin();
  ASSERT_TRUE(mesh);
  const double knee = landmarks.at("l_knee").y(), ankle = landmarks.at("l_ankle").y();
  // Every triangle of the shins between just above the ankles and just above the knees removed (the calf's
  // planes then reach no skin: the pieces left end centimetres above and below them).
  Mesh cut;
  cut.positions = mesh->positions;
  for (const Tri& t : mesh->triangles) {
    bool shin = true;
    for (int k = 0; k < 3; ++k) {
      const double y = mesh->positions[t[k]].y();
      shin = shin && y > ankle + 0.02 && y < knee + 0.03;
    }
    if (!shin) cut.triangles.push_back(t);
  }
  ASSERT_LT(cut.triangles.size(), mesh->triangles.size());

  auto strict = measureMesh(cut, landmarks);
  ASSERT_FALSE(strict);
  EXPECT_NE(strict.error().message().find("calf girth"), std::string::npos) << strict.error().message();

  std::vector<Missing> missing;
  auto lenient = measureMesh(cut, landmarks, 0.0, &missing);
  ASSERT_TRUE(lenient) << lenient.error().toString();
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0].key, "calf_girth");
  EXPECT_NE(missing[0].reason.find("below the knee"), std::string::npos) << missing[0].reason;
  auto whole = measureMesh(*mesh, landmarks);
  ASSERT_TRUE(whole);
  const std::map<std::string, double> all = byKey(*whole), taken = byKey(*lenient);
  EXPECT_EQ(taken.size(), all.size() - 1);
  EXPECT_FALSE(taken.count("calf_girth"));
  for (const auto& [key, value] : taken)  // the shins play no part in the others
    EXPECT_NEAR(value, all.at(key), 1e-9) << key;
}

// Where a skeleton puts its joints differs between tool chains (our H-Anim centres, MakeHuman's, a lab's):
// the girths and breadths placed by surface landmarks must hardly move when the joints move by centimetres.
TEST(Measure, SurfaceLevelledMeasurementsDoNotHangOnTheJoints) {
  const auto [mesh, landmarks] = genericSkin();
  ASSERT_TRUE(mesh);
  Landmarks moved = landmarks;
  moved["l_shoulder"] += Vec3(-0.01, 0.02, 0.01);  // up, inward and forward
  moved["r_shoulder"] += Vec3(0.01, 0.02, 0.01);
  moved["skullbase"] += Vec3(0.0, 0.015, -0.01);
  moved["l_hip"] += Vec3(0.0, 0.0, 0.035);  // MakeHuman's hip centres sit ~37 mm in front of ours
  moved["r_hip"] += Vec3(0.0, 0.0, 0.035);
  auto a = measureMesh(*mesh, landmarks);
  auto b = measureMesh(*mesh, moved);
  ASSERT_TRUE(a && b);
  const std::map<std::string, double> va = byKey(*a), vb = byKey(*b);
  // With the shoulder-joint level and the crotch on the hip joints' vertical these moved: shoulder breadth
  // 3.6 mm, inseam 5.3 mm (older joint-placed chest and neck levels: 12 and 30 mm).
  for (const char* key : {"chest_girth", "neck_girth", "shoulder_breadth", "inseam", "stature"})
    EXPECT_LT(std::abs(va.at(key) - vb.at(key)), 0.002)
        << key << ": " << va.at(key) << " m with the joints, " << vb.at(key) << " m with the joints moved";
}

// Arm length and the upper-arm girth are taken between landmarks found on the arm's surface (shoulder top
// above the armpit, the limb axes' crossing at the elbow, the hand's start at the wrist), so the joints'
// places only aim the search. Moved as MakeHuman's sit against ours (shoulders 2 cm lateral and 1.5 cm lower,
// elbows 2 cm forward, wrists 1 cm up the forearm), the joint-based arm length moved by 25 mm (the
// joint-placed upper-arm girth by 0.9 mm).
TEST(Measure, ArmMeasurementsDoNotHangOnTheJoints) {
  const auto [mesh, landmarks] = genericSkin();
  ASSERT_TRUE(mesh);
  Landmarks moved = landmarks;
  moved["l_shoulder"] += Vec3(0.02, -0.015, 0.0);
  moved["r_shoulder"] += Vec3(-0.02, -0.015, 0.0);
  moved["l_elbow"] += Vec3(0.0, 0.0, 0.02);
  moved["r_elbow"] += Vec3(0.0, 0.0, 0.02);
  for (const char* side : {"l_", "r_"}) {
    const std::string wrist = std::string(side) + "wrist", elbow = std::string(side) + "elbow";
    moved[wrist] += 0.01 * (landmarks.at(elbow) - landmarks.at(wrist)).normalized();
  }
  auto a = measureMesh(*mesh, landmarks);
  auto b = measureMesh(*mesh, moved);
  ASSERT_TRUE(a) << a.error().toString();
  ASSERT_TRUE(b) << b.error().toString();
  const std::map<std::string, double> va = byKey(*a), vb = byKey(*b);
  for (const char* key : {"arm_length", "upper_arm_girth"})
    EXPECT_LT(std::abs(va.at(key) - vb.at(key)), 0.002)
        << key << ": " << va.at(key) << " m with the joints, " << vb.at(key) << " m with the joints moved";
}

// The arm's landmarks lie where a tape would find them: the shoulder point on the skin on top of the shoulder
// (above the shoulder joint, within a few centimetres of it across), the elbow and the wrist inside the arm
// near their joints; the length between them is the arm's, not the shoulder-to-wrist chord.
TEST(Measure, ArmLandmarksAreOnTheArm) {
  const auto [mesh, landmarks] = genericSkin();
  ASSERT_TRUE(mesh);
  for (const auto& [side, lateral] : {std::pair{"l_", 1.0}, std::pair{"r_", -1.0}}) {
    const Vec3 sh = landmarks.at(std::string(side) + "shoulder"),
               el = landmarks.at(std::string(side) + "elbow"), wr = landmarks.at(std::string(side) + "wrist");
    auto arm = detail::armLandmarks(*mesh, sh, el, wr, lateral, side);
    ASSERT_TRUE(arm) << arm.error().toString();
    EXPECT_GT(arm->shoulder.y(), sh.y() + 0.02) << side;
    EXPECT_LT(arm->shoulder.y(), sh.y() + 0.10) << side;
    EXPECT_LT(std::abs(arm->shoulder.x() - sh.x()), 0.04) << side;
    EXPECT_LT((arm->elbow - el).norm(), 0.03) << side;
    EXPECT_LT((arm->wrist - wr).norm(), 0.03) << side;
    EXPECT_GT(arm->upperAxis.dot((el - sh).normalized()), 0.97) << side;
    const double length = (arm->shoulder - arm->elbow).norm() + (arm->elbow - arm->wrist).norm();
    EXPECT_GT(length, (arm->shoulder - arm->wrist).norm()) << side;
    // Longer than the joints' chain: the shoulder point is on the skin above the joint, the wrist at the
    // hand's start past the wrist joint (66 mm in all on the generic skin).
    EXPECT_NEAR(length, (sh - el).norm() + (el - wr).norm(), 0.08) << side;
  }
}

// The wrist is where the hand begins, not the crease's lowest point: a range scan fills the crease by about a
// millimetre (noise, the fused surface's rounding), the girth profile's bottom is flat to a few millimetres
// over 2 cm, and the narrowest section slid 5-10 mm up the forearm there (the avatar's arm length read that
// much short on four of six MakeHuman bodies); the rise onto the hand is steep and stays. Here the forearm
// and hand skin of MakeHuman's base body gets a scan's noise, 0.8 mm radially (five seeds): the wrist
// landmark spreads by under 3 mm along the forearm (1.0-1.1 mm; the narrowest section spread by 6.1-7.6 mm).
TEST(Measure, ScanNoiseDoesNotMoveTheWrist) {
  STATION_REQUIRE_SHARED(skeleton, "bodies/makehuman/default.mhskel");
  sim::BodyOptions options;
  options.source = sim::BodySource::kMakeHuman;
  options.makehumanDir = skeleton.parent_path();
  auto body = sim::loadBody(options);
  ASSERT_TRUE(body) << body.error().toString();
  std::map<std::string, Vec3> joints;
  for (const sim::NamedPoint& j : body->joints)
    joints[j.name] = j.position;
  for (const auto& [side, lateral] : {std::pair{"l_", 1.0}, std::pair{"r_", -1.0}}) {
    const Vec3 sh = joints.at(std::string(side) + "shoulder"), el = joints.at(std::string(side) + "elbow"),
               wr = joints.at(std::string(side) + "wrist");
    const Vec3 along = (wr - el).normalized();
    double lo = 1e9, hi = -1e9;
    for (unsigned seed = 1; seed <= 5; ++seed) {
      std::mt19937 random(seed);
      std::normal_distribution<double> noise(0.0, 0.0008);
      Mesh noisy = body->mesh;
      for (Vec3& p : noisy.positions) {
        const Vec3 d = p - el;
        const double u = d.dot(along);
        const Vec3 radial = d - u * along;
        if (u < 0.05 || radial.norm() > 0.08 || radial.norm() < 1e-6) continue;
        p += noise(random) * radial.normalized();
      }
      auto arm = detail::armLandmarks(noisy, sh, el, wr, lateral, side);
      ASSERT_TRUE(arm) << arm.error().toString();
      const double u = (arm->wrist - el).dot(along);
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
    EXPECT_LT(hi - lo, 0.003) << side << ": the wrist landmark spread " << 1000 * (hi - lo) << " mm";
  }
}

// An arm the scan lost below the elbow: arm length and upper-arm girth are left out, each naming the arm and
// what was not found; the other measurements are those of the whole body.
TEST(Measure, AnArmWithoutItsForearmIsNamed) {
  const auto [mesh, landmarks] = genericSkin();
  ASSERT_TRUE(mesh);
  // The forearm: every triangle within 4.5 cm of the elbow-wrist bone from 3 cm past the elbow to 3 cm before
  // the wrist.
  const Vec3 elbow = landmarks.at("l_elbow"), wrist = landmarks.at("l_wrist");
  const Vec3 along = (wrist - elbow).normalized();
  Mesh cut;
  cut.positions = mesh->positions;
  for (const Tri& t : mesh->triangles) {
    bool forearm = true;
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = mesh->positions[t[k]] - elbow;
      forearm = forearm && d.dot(along) > 0.03 && d.dot(along) < (wrist - elbow).norm() - 0.03 &&
                (d - d.dot(along) * along).norm() < 0.045;
    }
    if (!forearm) cut.triangles.push_back(t);
  }
  ASSERT_LT(cut.triangles.size(), mesh->triangles.size());
  std::vector<Missing> missing;
  auto lenient = measureMesh(cut, landmarks, 0.0, &missing);
  ASSERT_TRUE(lenient) << lenient.error().toString();
  ASSERT_EQ(missing.size(), 2u);
  for (const Missing& m : missing) {
    EXPECT_TRUE(m.key == "arm_length" || m.key == "upper_arm_girth") << m.key;
    EXPECT_NE(m.reason.find("left arm's forearm"), std::string::npos) << m.reason;
  }
  auto whole = measureMesh(*mesh, landmarks);
  ASSERT_TRUE(whole);
  const std::map<std::string, double> all = byKey(*whole), taken = byKey(*lenient);
  EXPECT_EQ(taken.size(), all.size() - 2);
  // The hip's search reaches the generic body's forearms, which hang beside its hips: within 1 mm there.
  for (const auto& [key, value] : taken)
    EXPECT_NEAR(value, all.at(key), key == "hip_girth" ? 1e-3 : 1e-9) << key;
}

// Our skull base sits 6.5 cm in front of and 2 cm above MakeHuman's: the neck axis the search is aimed along
// tilts by ~18 degrees between the two, and the neck's tightest loop must not follow it.
TEST(Measure, NeckGirthIsTheTightestLoopWhateverTheAxis) {
  const auto [mesh, landmarks] = genericSkin();
  ASSERT_TRUE(mesh);
  Landmarks behind = landmarks;
  behind["skullbase"] += Vec3(0.0, -0.02, -0.065);
  auto a = measureMesh(*mesh, landmarks);
  auto b = measureMesh(*mesh, behind);
  ASSERT_TRUE(a && b);
  double na = 0, nb = 0;
  for (const Measurement& m : *a)
    if (m.key == "neck_girth") na = m.value;
  for (const Measurement& m : *b)
    if (m.key == "neck_girth") nb = m.value;
  EXPECT_GT(na, 0.25);
  EXPECT_LT(std::abs(na - nb), 0.002) << na << " m along our axis, " << nb << " m along MakeHuman's";
}

// The avatar's soles sink 8-22 mm below the booth floor where the truth's stand on it: heights are taken from
// the standing surface (y = 0), so sunken soles change neither stature nor inseam (before: both were measured
// from the mesh's lowest point and grew by the depth the soles sank).
TEST(Measure, HeightsAreFromTheStandingSurfaceNotTheLowestPoint) {
  const auto [mesh, landmarks] = genericSkin();
  ASSERT_TRUE(mesh);
  Mesh sunk = *mesh;
  for (Vec3& p : sunk.positions)
    if (p.y() < 0.02) p.y() -= 0.015;  // the soles 15 mm into the floor
  auto a = measureMesh(*mesh, landmarks);
  auto b = measureMesh(sunk, landmarks);
  ASSERT_TRUE(a) << a.error().toString();
  ASSERT_TRUE(b) << b.error().toString();
  const std::map<std::string, double> va = byKey(*a), vb = byKey(*b);
  const Eigen::AlignedBox3d box = boundingBox(*mesh);
  EXPECT_NEAR(va.at("stature"), box.max().y(), 1e-9);
  for (const char* key : {"stature", "inseam", "shoulder_breadth", "hip_girth"})
    EXPECT_NEAR(vb.at(key), va.at(key), 1e-6) << key;
}

// A scan in another frame is measured from its own standing surface: the same body 1 m higher with floorY = 1
// reads the same, and a floor far from the mesh's lowest point is refused rather than measured from.
TEST(Measure, TheFloorIsTheScansStandingSurface) {
  const auto [mesh, landmarks] = genericSkin();
  ASSERT_TRUE(mesh);
  Mesh raised = *mesh;
  for (Vec3& p : raised.positions)
    p.y() += 1.0;
  Landmarks raisedLandmarks = landmarks;
  for (auto& [name, p] : raisedLandmarks)
    p.y() += 1.0;
  auto a = measureMesh(*mesh, landmarks);
  auto b = measureMesh(raised, raisedLandmarks, 1.0);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t i = 0; i < a->size(); ++i)
    EXPECT_NEAR((*b)[i].value, (*a)[i].value, 1e-6) << (*a)[i].key;
  auto wrongFloor = measureMesh(raised, raisedLandmarks);
  ASSERT_FALSE(wrongFloor);
  EXPECT_NE(wrongFloor.error().message().find("floor"), std::string::npos) << wrongFloor.error().message();
}

// A trunk's underside y = height(x, z) over |x| < halfWidth, |z| < 0.15: an n x n grid of quads, two
// triangles each.
template <class Height>
Mesh undersideGrid(int n, double halfWidth, Height height) {
  Mesh m;
  for (int i = 0; i <= n; ++i)
    for (int k = 0; k <= n; ++k) {
      const double x = -halfWidth + 2 * halfWidth * i / n, z = -0.15 + 0.3 * k / n;
      m.positions.emplace_back(x, height(x, z), z);
    }
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) {
      const std::uint32_t p = i * (n + 1) + k, q = p + n + 1;
      m.triangles.emplace_back(p, q, q + 1);
      m.triangles.emplace_back(p, q + 1, p + 1);
    }
  return m;
}

// The crotch is the low point of the saddle between the legs, wherever the hip joints' depth starts the
// search: a trunk whose underside is a parabola in z (lowest at z = 0.02) over two legs.
TEST(Measure, CrotchIsTheSaddlesLowPoint) {
  // Underside y = 0.8 + 4 (z - 0.02)^2 over |x| < 0.05, |z| < 0.15.
  const Mesh m = undersideGrid(60, 0.05, [](double, double z) { return 0.8 + 4 * (z - 0.02) * (z - 0.02); });
  for (double zStart : {-0.06, 0.0, 0.05}) {
    auto c = crotchHeight(m, 0.0, zStart, 0.3);
    ASSERT_TRUE(c) << c.error().toString();
    EXPECT_NEAR(*c, 0.8, 0.0005) << "search started at z = " << zStart;
  }
  EXPECT_FALSE(crotchHeight(m, 0.3, 0.0, 0.3));  // no trunk above that line
}

// Across the body the crotch is the top of the gap between the thighs, whose sides fall by about a
// centimetre per centimetre (MakeHuman's: 12.5 mm within 10 mm of the midline): the hip joints' midpoint a
// few millimetres off that top must not lower the crotch (the line through it measured 2 mm low at 4 mm,
// and a millimetre of hip shift moved the inseam by 3 mm).
TEST(Measure, CrotchIsTheTopOfTheGapBetweenTheThighs) {
  // Underside y = 0.8 + 4 (z - 0.02)^2 - 125 (x - 0.004)^2 over |x| < 0.02, |z| < 0.15.
  const Mesh m = undersideGrid(80, 0.02, [](double x, double z) {
    return 0.8 + 4 * (z - 0.02) * (z - 0.02) - 125 * (x - 0.004) * (x - 0.004);
  });
  for (double x : {-0.004, 0.0, 0.004, 0.009}) {
    auto c = crotchHeight(m, x, 0.0, 0.3);
    ASSERT_TRUE(c) << c.error().toString();
    EXPECT_NEAR(*c, 0.8, 0.0003) << "search started at x = " << x;
  }
  // Only the gap's top near the start counts: a search allowed no width stays on its line.
  auto line = crotchHeight(m, 0.0, 0.0, 0.3, 0.15, 0.0);
  ASSERT_TRUE(line);
  EXPECT_NEAR(*line, 0.8 - 125 * 0.004 * 0.004, 0.0003);
}

}  // namespace
}  // namespace station::measure
