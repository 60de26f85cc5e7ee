#include <gtest/gtest.h>

#include <sstream>

#include "core/fs.h"
#include "core/image.h"
#include "fitting/animation/skeleton.h"
#include "station/app.h"
#include "station/exit_codes.h"
#include "station/motion_source.h"
#include "tests/station/cli_run.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

using testing::CliRun;
CliRun run(std::vector<std::string> args) {
  return testing::runCli(std::move(args));
}

// A 1.8 m tall thin box (0.3 x 1.8 x 0.2 m) in millimetres, as ASCII OBJ.
// A 300 x 1800 x 200 mm box (millimetres), moved `dz` mm along z.
std::string boxObj(int dz = 0) {
  std::string obj;
  for (int i = 0; i < 8; ++i) {
    obj += "v " + std::to_string((i & 1) * 300) + " " + std::to_string(((i >> 1) & 1) * 1800) + " " +
           std::to_string(((i >> 2) & 1) * 200 + dz) + "\n";
  }
  return obj + "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
}

TEST(StationCli, HelpAndVersion) {
  CliRun help = run({"--help"});
  EXPECT_EQ(help.code, kExitOk);
  EXPECT_NE(help.out.find("info"), std::string::npos);
  CliRun version = run({"version"});
  EXPECT_EQ(version.code, kExitOk);
  EXPECT_NE(version.out.find("station "), std::string::npos);
  CliRun subHelp = run({"info", "--help"});
  EXPECT_EQ(subHelp.code, kExitOk);
  EXPECT_NE(subHelp.out.find("--units"), std::string::npos) << subHelp.out;
}

TEST(StationCli, UsageErrors) {
  EXPECT_EQ(run({}).code, kExitUsage);
  EXPECT_EQ(run({"frobnicate"}).code, kExitUsage);
  EXPECT_EQ(run({"info"}).code, kExitUsage);
  EXPECT_EQ(run({"--log-level", "loud", "version"}).code, kExitUsage);
}

TEST(StationCli, InfoOnASmallMesh) {
  const auto dir = testing::makeTempDir("cli");
  ASSERT_TRUE(writeFileAtomic(dir / "box.obj", boxObj()));
  CliRun r = run({"info", (dir / "box.obj").string()});
  EXPECT_EQ(r.code, kExitOk) << r.err;
  EXPECT_NE(r.out.find("vertices:    8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("triangles:   12"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1.800 m along y (unit: mm, detected)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("closed:      yes"), std::string::npos) << r.out;
  CliRun json = run({"info", "--json", (dir / "box.obj").string()});
  EXPECT_NE(json.out.find("\"unit\":\"mm\""), std::string::npos) << json.out;
  CliRun missing = run({"info", (dir / "nope.ply").string()});
  EXPECT_EQ(missing.code, kExitNotFound);
  EXPECT_NE(missing.err.find("nope.ply"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(StationCli, RenderMeshFilesAndAHeightBand) {
  const auto dir = testing::makeTempDir("cli_render");
  ASSERT_TRUE(writeFileAtomic(dir / "box.obj", boxObj()));
  CliRun r = run({"render", (dir / "box.obj").string(), (dir / "box.obj").string(), "--out",
                  (dir / "box.png").string(), "--tile-width", "40", "--tile-height", "60"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  auto png = readImage8(dir / "box.png");
  ASSERT_TRUE(png) << png.error().toString();
  EXPECT_EQ(png->width(), 2 * 3 * 40);  // two files, front / side / back each
  EXPECT_EQ(png->height(), 60);
  // The box fills the middle of the front tile: its pixel differs from the corner's background.
  const int dx =
      std::abs(png->at(20, 30, 0) - png->at(0, 0, 0)) + std::abs(png->at(20, 30, 1) - png->at(0, 0, 1));
  EXPECT_GT(dx, 20) << "the front view shows nothing at its centre";
  // A band with no triangle in it is a usage error that says where the mesh is.
  CliRun empty = run(
      {"render", (dir / "box.obj").string(), "--out", (dir / "e.png").string(), "--y-range", "2.5", "3.0"});
  EXPECT_EQ(empty.code, kExitUsage);
  EXPECT_NE(empty.err.find("no triangle between heights"), std::string::npos) << empty.err;
  CliRun missing = run({"render", (dir / "nope.ply").string(), "--out", (dir / "n.png").string()});
  EXPECT_EQ(missing.code, kExitNotFound);
  // An unreadable format is bad input (not a usage error).
  ASSERT_TRUE(writeFileAtomic(dir / "box.xyz", "1 2 3\n"));
  CliRun format = run({"render", (dir / "box.xyz").string(), "--out", (dir / "x.png").string()});
  EXPECT_EQ(format.code, kExitBadInput) << format.err;
  std::filesystem::remove_all(dir);
}

TEST(StationCli, RenderAnErrorMapAgainstAReference) {
  const auto dir = testing::makeTempDir("cli_heat");
  ASSERT_TRUE(writeFileAtomic(dir / "box.obj", boxObj()));
  ASSERT_TRUE(writeFileAtomic(dir / "moved.obj", boxObj(20)));
  // The same box is 0 mm from the reference (blue), the moved one 20 mm (red at a 10 mm full scale).
  CliRun r = run({"render", (dir / "box.obj").string(), (dir / "moved.obj").string(), "--heat",
                  (dir / "box.obj").string(), "--heat-max", "10", "--out", (dir / "heat.png").string(),
                  "--tile-width", "40", "--tile-height", "60"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  auto png = readImage8(dir / "heat.png");
  ASSERT_TRUE(png) << png.error().toString();
  const int same = 20, moved = 3 * 40 + 20;  // the centre of each file's front tile
  EXPECT_GT(png->at(same, 30, 2), png->at(same, 30, 0) + 30) << "on the reference: blue";
  EXPECT_GT(png->at(moved, 30, 0), png->at(moved, 30, 2) + 30) << "20 mm off: red";
  // A missing reference names the option.
  CliRun missing = run({"render", (dir / "box.obj").string(), "--heat", (dir / "nope.ply").string(), "--out",
                        (dir / "n.png").string()});
  EXPECT_EQ(missing.code, kExitNotFound);
  EXPECT_NE(missing.err.find("--heat"), std::string::npos) << missing.err;
  std::filesystem::remove_all(dir);
}

TEST(StationCli, InfoOnMakeHumanBody) {
  STATION_REQUIRE_SHARED(body, "bodies/makehuman/base_body_only.obj");
  CliRun r = run({"info", body.string()});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_NE(r.out.find("vertices:    13380"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("triangles:   26756"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unit: dm, detected"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("height:      1.6"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace station

namespace station {
namespace {

// The exported motion is retargeted onto the avatar's own centres: a visitor with 20% longer legs travels
// 20% farther (root motion scaled by leg length), and the poses are the same.
TEST(ExportMotion, RootMotionFollowsTheAvatarsLegs) {
  STATION_REQUIRE_SHARED(path, "motion/cmu/cmu_12_01_walk.bvh");
  const animation::Skeleton& standard = animation::hanimSkeleton();
  std::vector<Eigen::Vector3d> tall = standard.centres;
  for (Eigen::Vector3d& c : tall)
    c *= 1.2;  // every height and width 1.2 times (the feet stay on the floor)
  const auto a = loadExportMotion(path.string(), 30, standard.centres);
  const auto b = loadExportMotion(path.string(), 30, tall);
  ASSERT_TRUE(a && b) << (a ? b.error().toString() : a.error().toString());
  ASSERT_EQ(a->frameCount, b->frameCount);
  const Eigen::Vector3d travelA = a->rootTranslation.back() - a->rootTranslation.front();
  const Eigen::Vector3d travelB = b->rootTranslation.back() - b->rootTranslation.front();
  EXPECT_GT(travelA.norm(), 1.0);
  EXPECT_NEAR(travelB.norm() / travelA.norm(), 1.2, 0.01);
  EXPECT_TRUE(a->frame(50)[*standard.find("l_knee")].isApprox(b->frame(50)[*standard.find("l_knee")], 1e-6));
  const auto missing = loadExportMotion("/nonexistent/walk.bvh", 30, standard.centres);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().toString().find("/nonexistent/walk.bvh"), std::string::npos);
}

}  // namespace
}  // namespace station
