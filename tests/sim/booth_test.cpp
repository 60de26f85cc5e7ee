// The simulated booth end to end: rig presets and errors, determinism, geometric and material holes,
// ground truth files, and the preview writer.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/fs.h"
#include "core/meshio/mesh_io.h"
#include "sim/preview.h"
#include "sim/sim_config.h"
#include "sim/truth.h"
#include "tests/sim/fixtures.h"
#include "tests/support/test_data.h"

namespace station::sim {
namespace {

using testing::coarseBody;
using testing::smallBooth;
using testing::smallBoothOptions;

TEST(Rig, PresetsHaveTheRightHeadsAndPhotos) {
  RigOptions o;
  o.preset = RigPreset::kTowers4x2;
  auto four = makeRig(o);
  ASSERT_TRUE(four);
  EXPECT_EQ(four->heads.size(), 8u);
  EXPECT_EQ(four->photos.size(), 6u);
  o.preset = RigPreset::kTowers8x2;
  auto eight = makeRig(o);
  ASSERT_TRUE(eight);
  EXPECT_EQ(eight->heads.size(), 16u);
  o.preset = RigPreset::kTurntable;
  o.turntableSteps = 5;
  auto turn = makeRig(o);
  ASSERT_TRUE(turn);
  EXPECT_EQ(turn->heads.size(), 10u);
  // Every head looks towards the booth axis: its optical axis points inwards.
  for (const RangeHead& h : eight->heads) {
    const Eigen::Vector3d axis = h.camera.worldFromCamera.linear().col(2);
    const Eigen::Vector3d inward =
        -Eigen::Vector3d(h.camera.centreWorld().x(), 0, h.camera.centreWorld().z());
    EXPECT_GT(axis.dot(inward.normalized()), 0.9) << h.name;
  }
  // The front body camera stands in front of the visitor (+Z), the left one at the visitor's left (+X).
  EXPECT_GT(eight->photos[0].camera.centreWorld().z(), 2.0);
  EXPECT_GT(eight->photos[1].camera.centreWorld().x(), 2.0);
}

TEST(Rig, NoHeadsIsAnErrorNamingTheKey) {
  RigOptions o;
  o.preset = RigPreset::kNone;
  auto rig = makeRig(o);
  ASSERT_FALSE(rig);
  EXPECT_NE(rig.error().message().find("sim.rig"), std::string::npos);
  EXPECT_NE(rig.error().message().find("no range heads"), std::string::npos);
}

TEST(Rig, HeadThatSeesNothingIsNamed) {
  SimOptions o = smallBoothOptions();
  o.rig.preset = RigPreset::kNone;
  o.rig.extraHeads.push_back(makeHead("t0_low", {0, 1, 1.3}, {0, 1, 0}, 64, 48, 58, 0.4, 3.0));
  o.rig.extraHeads.push_back(makeHead("sky", {0, 1, 1.3}, {0, 1, 3}, 64, 48, 58, 0.4, 3.0));
  auto booth = SimBooth::create(coarseBody(), o);
  ASSERT_FALSE(booth);
  EXPECT_NE(booth.error().message().find("'sky'"), std::string::npos) << booth.error().message();
  EXPECT_NE(booth.error().message().find("sees nothing"), std::string::npos);
}

TEST(Booth, SameSeedGivesBitIdenticalFramesAndPhotos) {
  const SimOptions o = smallBoothOptions("harsh");
  auto a = SimBooth::create(coarseBody(), o);
  auto b = SimBooth::create(coarseBody(), o);
  ASSERT_TRUE(a && b);
  for (std::size_t h = 0; h < 2; ++h) {
    auto fa = (*a)->rangeFrame(h, 3);
    auto fb = (*b)->rangeFrame(h, 3);
    ASSERT_TRUE(fa && fb);
    EXPECT_EQ(fa->depth, fb->depth);
    EXPECT_EQ(fa->holeMask, fb->holeMask);
  }
  EXPECT_EQ(*(*a)->photo(0).value(), *(*b)->photo(0).value());
  SimOptions other = o;
  other.seed = 43;
  auto c = SimBooth::create(coarseBody(), other);
  ASSERT_TRUE(c);
  EXPECT_NE((*a)->rangeFrame(0, 3)->depth, (*c)->rangeFrame(0, 3)->depth);
  // Different frames of one head differ too (fresh noise per frame).
  EXPECT_NE((*a)->rangeFrame(0, 3)->depth, (*a)->rangeFrame(0, 4)->depth);
}

TEST(Booth, DepthMatchesTheBodyWithinNoise) {
  auto booth = smallBooth("ideal");
  ASSERT_TRUE(booth);
  auto frame = booth->rangeFrame(0, 0);
  ASSERT_TRUE(frame);
  // Back-project every return and check it lies on the reference surface.
  const CameraModel& cam = booth->rig().heads[0].camera;
  std::size_t checked = 0;
  double worst = 0;
  for (int y = 0; y < cam.height; y += 3) {
    for (int x = 0; x < cam.width; x += 3) {
      const std::uint16_t d = frame->depth.at(x, y);
      if (!d) continue;
      const Eigen::Vector3d ray = cam.rayCamera({x + 0.5, y + 0.5});
      const Eigen::Vector3d p = cam.worldFromCamera * (ray * (d * 0.001 / ray.z()));
      const ClosestPoint cp = booth->caster().closestPoint(p.cast<float>(), 0.05f);
      ASSERT_TRUE(cp.found());
      worst = std::max(worst, static_cast<double>(cp.distance));
      ++checked;
    }
  }
  EXPECT_GT(checked, 100u);
  EXPECT_LT(worst, 0.002);
}

TEST(Booth, HairLosesReturnsSkinAndClothesKeepThem) {
  auto booth = smallBooth("structured-light");
  ASSERT_TRUE(booth);
  std::size_t hairPixels = 0, hairHoles = 0, otherPixels = 0, otherHoles = 0;
  for (std::size_t h = 0; h < booth->rig().heads.size(); ++h) {
    auto render = booth->idealRender(h);
    auto frame = booth->rangeFrame(h, 0);
    ASSERT_TRUE(render && frame);
    const SurfaceInfo surface = booth->surfaceOf(**render);
    for (int y = 0; y < frame->ideal.height(); ++y) {
      for (int x = 0; x < frame->ideal.width(); ++x) {
        if (!frame->ideal.at(x, y)) continue;
        const bool hole = frame->holeMask.at(x, y) != 0;
        if (surface.hair.at(x, y)) {
          ++hairPixels;
          hairHoles += hole;
        } else {
          ++otherPixels;
          otherHoles += hole;
        }
      }
    }
  }
  ASSERT_GT(hairPixels, 50u);
  EXPECT_GT(static_cast<double>(hairHoles) / hairPixels, 0.8);
  EXPECT_LT(static_cast<double>(otherHoles) / otherPixels, 0.35);
}

TEST(Booth, SilhouetteLosesMoreThanTheInterior) {
  auto booth = smallBooth("structured-light");
  ASSERT_TRUE(booth);
  auto frame = booth->rangeFrame(0, 0);
  ASSERT_TRUE(frame);
  const DepthImage& ideal = frame->ideal;
  std::size_t edge = 0, edgeHoles = 0, inner = 0, innerHoles = 0;
  for (int y = 2; y < ideal.height() - 2; ++y) {
    for (int x = 2; x < ideal.width() - 2; ++x) {
      if (!ideal.at(x, y)) continue;
      bool nearEmpty = false;
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx)
          nearEmpty |= ideal.at(x + dx, y + dy) == 0;
      }
      const bool hole = frame->holeMask.at(x, y) != 0;
      (nearEmpty ? edge : inner)++;
      (nearEmpty ? edgeHoles : innerHoles) += hole;
    }
  }
  ASSERT_GT(edge, 50u);
  ASSERT_GT(inner, 200u);
  EXPECT_GT(static_cast<double>(edgeHoles) / edge, 2.0 * static_cast<double>(innerHoles) / inner);
}

TEST(Booth, GeometryHidesPartsOfTheBodyFromEveryHead) {
  auto booth = smallBooth("ideal");
  ASSERT_TRUE(booth);
  const Mesh& m = booth->body().mesh;
  std::vector<bool> seen(m.vertexCount(), false);
  for (std::size_t h = 0; h < booth->rig().heads.size(); ++h) {
    auto frame = booth->rangeFrame(h, 0);
    ASSERT_TRUE(frame);
    const CameraModel& cam = booth->rig().heads[h].camera;
    const Eigen::Isometry3d cameraFromWorld = cam.worldFromCamera.inverse();
    for (std::size_t v = 0; v < m.vertexCount(); ++v) {
      const Eigen::Vector3d pc = cameraFromWorld * m.positions[v];
      auto px = cam.projectCamera(pc);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() >= cam.width || px->y() >= cam.height) continue;
      const std::uint16_t d = frame->depth.at(static_cast<int>(px->x()), static_cast<int>(px->y()));
      if (d && std::abs(d * 0.001 - pc.z()) < 0.015) seen[v] = true;
    }
  }
  std::size_t hidden = 0, hiddenCrotch = 0;
  for (std::size_t v = 0; v < m.vertexCount(); ++v) {
    if (seen[v]) continue;
    ++hidden;
    const Vec3& p = m.positions[v];
    if (std::abs(p.x()) < 0.07 && p.y() > 0.6 && p.y() < 0.85) ++hiddenCrotch;
  }
  EXPECT_GT(hidden, m.vertexCount() / 100);
  EXPECT_GT(hiddenCrotch, 10u);
}

TEST(Truth, WritesReferenceJointsLandmarksIdealFramesAndHoles) {
  auto booth = smallBooth("structured-light");
  ASSERT_TRUE(booth);
  const auto dir = station::testing::makeTempDir("sim_truth");
  ASSERT_TRUE(writeTruth(*booth, dir));
  auto reference = readMesh(dir / "reference.ply");
  ASSERT_TRUE(reference) << reference.error().toString();
  EXPECT_EQ(reference->vertexCount(), booth->body().mesh.vertexCount());
  EXPECT_NEAR((reference->positions[10] - booth->body().mesh.positions[10]).norm(), 0.0, 1e-6);
  auto joints = nlohmann::json::parse(*readFile(dir / "joints.json"));
  EXPECT_TRUE(joints["joints"].contains("l_elbow"));
  auto landmarks = nlohmann::json::parse(*readFile(dir / "landmarks.json"));
  EXPECT_TRUE(landmarks["landmarks"].contains("crown"));
  auto rig = nlohmann::json::parse(*readFile(dir / "rig.json"));
  EXPECT_EQ(rig["range_heads"].size(), booth->rig().heads.size());
  const std::string head = booth->rig().heads[0].name;
  auto ideal = readPng16(dir / "ideal" / (head + ".png"));
  auto holes = readImage8(dir / "holes" / (head + ".png"), true);
  ASSERT_TRUE(ideal && holes);
  EXPECT_EQ(*ideal, booth->rangeFrame(0, 0)->ideal);
  EXPECT_EQ(holes->channels(), 1);
}

TEST(Preview, WritesEveryDepthFramePhotoPlateAndTruth) {
  auto booth = smallBooth("structured-light");
  ASSERT_TRUE(booth);
  const auto dir = station::testing::makeTempDir("sim_preview");
  auto summary = writeSimPreview(*booth, dir);
  ASSERT_TRUE(summary) << summary.error().toString();
  EXPECT_EQ(summary->depthFrames, booth->rig().heads.size());
  EXPECT_EQ(summary->photos, 6u);
  EXPECT_GT(summary->holeFraction, 0.01);
  EXPECT_LT(summary->holeFraction, 0.5);
  for (const RangeHead& h : booth->rig().heads) {
    EXPECT_TRUE(std::filesystem::exists(dir / "depth" / (h.name + ".png"))) << h.name;
    EXPECT_TRUE(std::filesystem::exists(dir / "raw" / (h.name + ".png"))) << h.name;
  }
  for (const char* p : {"body_front", "body_left", "body_right", "body_back", "face_front", "face_side"}) {
    auto photo = readImage8(dir / "photos" / (std::string(p) + ".png"));
    ASSERT_TRUE(photo) << p;
    auto plate = readImage8(dir / "plates" / (std::string(p) + ".png"));
    ASSERT_TRUE(plate) << p;
    EXPECT_NE(*photo, *plate) << p;  // the visitor is in the photo, not in the plate
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "truth" / "reference.ply"));
  EXPECT_TRUE(std::filesystem::exists(dir / "body_preview.png"));
}

TEST(SimConfig, ParsesPoseTargetsHeadsAndNoiseOverrides) {
  const ConfigSchema schema = simConfigSchema();
  const std::string yaml = R"(
sim:
  seed: 9
  body:
    source: builtin
    pose: {l_elbow: 45, r_hip: [0, 0, -10]}
  rig:
    preset: none
    heads:
      - {name: front, position: [0, 1, 1.4], target: [0, 1, 0]}
  noise:
    preset: tof
    hair_dropout: 0.25
)";
  auto config = Config::parse(yaml, "test.yaml", schema);
  ASSERT_TRUE(config) << config.error().toString();
  auto o = simOptionsFromConfig(*config, "");
  ASSERT_TRUE(o) << o.error().toString();
  EXPECT_EQ(o->seed, 9u);
  ASSERT_EQ(o->body.pose.size(), 2u);
  EXPECT_TRUE(o->body.pose[0].single);
  EXPECT_EQ(o->body.pose[0].angleDeg, 45);
  EXPECT_FALSE(o->body.pose[1].single);
  EXPECT_EQ(o->body.pose[1].eulerDeg.z(), -10);
  ASSERT_EQ(o->rig.extraHeads.size(), 1u);
  EXPECT_EQ(o->rig.extraHeads[0].name, "front");
  EXPECT_EQ(o->noise.hairDropout, 0.25);
  EXPECT_EQ(o->noise.flyingPixelProbability, noisePreset("tof")->flyingPixelProbability);
}

TEST(SimConfig, UnknownPresetAndMissingPathNameTheKey) {
  const ConfigSchema schema = simConfigSchema();
  auto bad =
      Config::parse("sim:\n  rig:\n    preset: towers3x3\n  noise:\n    preset: laser\n", "bad.yaml", schema);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("sim.rig.preset"), std::string::npos) << bad.error().message();
  EXPECT_NE(bad.error().message().find("sim.noise.preset"), std::string::npos) << bad.error().message();
  auto noPath = Config::parse("sim:\n  body:\n    source: file\n", "nopath.yaml", schema);
  ASSERT_TRUE(noPath);
  auto o = simOptionsFromConfig(*noPath, "");
  ASSERT_FALSE(o);
  EXPECT_NE(o.error().message().find("sim.body.path"), std::string::npos);
}

TEST(SimConfig, ExampleConfigIsValid) {
  const ConfigSchema schema = simConfigSchema();
  auto config =
      Config::load(std::filesystem::path(STATION_SOURCE_DIR) / "config" / "sim-preview.yaml", schema);
  ASSERT_TRUE(config) << config.error().toString();
  auto o = simOptionsFromConfig(*config, "");
  ASSERT_TRUE(o) << o.error().toString();
  EXPECT_EQ(o->rig.preset, RigPreset::kTowers8x2);
}

}  // namespace
}  // namespace station::sim
