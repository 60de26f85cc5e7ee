// fuseRange on synthetic scenes: accuracy, holes, floating blobs, confidence, orientation and bad inputs.
#include <gtest/gtest.h>

#include <cmath>

#include "acquisition/fusion/fusion.h"
#include "acquisition/fusion/marching_cubes.h"
#include "tests/acquisition/fusion/fusion_fixtures.h"

namespace station::acquisition {
namespace {

using testing::makeSphere;
using testing::renderViews;
using testing::ringEyes;

const Vec3 kCentre(0.0, 1.0, 0.0);
constexpr double kRadius = 0.25;

// Views of a sphere from a ring plus one from above and one from below.
std::unique_ptr<testing::RenderedViews> sphereAllRound() {
  std::vector<Vec3> eyes = ringEyes(kCentre, 1.0, 6);
  eyes.push_back(kCentre + Vec3(0, 1.0, 0));
  eyes.push_back(kCentre + Vec3(0, -0.9, 0.001));
  return renderViews(makeSphere(kCentre, kRadius), eyes, kCentre);
}

TEST(MarchingCubesTable, EveryCaseHasClosedLoopsUsingEachCrossingEdgeOnce) {
  for (int c = 1; c < 255; ++c) {
    int crossing = 0;
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < 8; ++k) {
        if ((k >> a) & 1) continue;
        if (((c >> k) & 1) != ((c >> (k | (1 << a))) & 1)) ++crossing;
      }
    }
    std::size_t used = 0;
    for (const auto& loop : detail::marchingCubesCase(c))
      used += loop.size();
    EXPECT_EQ(used, static_cast<std::size_t>(crossing)) << "case " << c;
  }
  EXPECT_TRUE(detail::marchingCubesCase(0).empty());
  EXPECT_TRUE(detail::marchingCubesCase(255).empty());
}

TEST(FuseRange, SphereFromEightViewsIsAccurateClosedAndOutward) {
  auto views = sphereAllRound();
  FusionOptions o;
  auto scan = fuseRange(views->views, o);
  ASSERT_TRUE(scan) << scan.error().toString();
  const auto err = testing::sphereError(scan->mesh, kCentre, kRadius);
  EXPECT_LT(err.mean, 0.25 * o.voxelSize);
  EXPECT_LT(err.max, 1.0 * o.voxelSize);
  const EdgeReport edges = analyseEdges(scan->mesh);
  EXPECT_EQ(edges.nonManifoldEdges, 0u);
  EXPECT_EQ(edges.misorientedEdges, 0u);
  EXPECT_EQ(edges.boundaryEdges, 0u) << "eight views see the whole sphere: the surface must be closed";
  EXPECT_GT(signedVolume(scan->mesh), 0.0);
  EXPECT_NEAR(signedVolume(scan->mesh), 4.0 / 3.0 * M_PI * std::pow(kRadius, 3), 0.02 * 0.0654);
  ASSERT_TRUE(scan->mesh.hasNormals());
  double outward = 0;
  for (std::size_t v = 0; v < scan->mesh.vertexCount(); ++v) {
    outward += scan->mesh.normals[v].cast<double>().dot((scan->mesh.positions[v] - kCentre).normalized());
  }
  EXPECT_GT(outward / scan->mesh.vertexCount(), 0.98);
  EXPECT_EQ(scan->confidence.size(), scan->mesh.vertexCount());
  EXPECT_EQ(scan->viewCount.size(), scan->mesh.vertexCount());
  EXPECT_GT(scan->stats.blocks, 0u);
  EXPECT_GT(scan->stats.bytes, 0u);
}

TEST(FuseRange, FinerVoxelsStayWithinAFractionOfAVoxel) {
  auto views = sphereAllRound();
  FusionOptions o;
  o.voxelSize = 0.003;
  auto scan = fuseRange(views->views, o);
  ASSERT_TRUE(scan) << scan.error().toString();
  const auto err = testing::sphereError(scan->mesh, kCentre, kRadius);
  EXPECT_LT(err.mean, 0.25 * o.voxelSize);
}

TEST(FuseRange, UnseenSideStaysOpen) {
  auto views = renderViews(makeSphere(kCentre, kRadius), {kCentre + Vec3(0, 0, 1.0)}, kCentre);
  auto scan = fuseRange(views->views, FusionOptions{});
  ASSERT_TRUE(scan) << scan.error().toString();
  double minZ = 1e9;
  for (const Vec3& p : scan->mesh.positions)
    minZ = std::min(minZ, p.z() - kCentre.z());
  EXPECT_GT(minZ, -0.03) << "the back of the sphere was never seen: no sheet may close it";
  EXPECT_GT(analyseEdges(scan->mesh).boundaryEdges, 100u) << "the scan must be open where nothing was seen";
  const auto err = testing::sphereError(scan->mesh, kCentre, kRadius);
  EXPECT_LT(err.mean, 0.001);
}

TEST(FuseRange, GapBetweenTwoSpheresIsNotBridged) {
  // Two spheres 3 cm apart seen from the front and back only: the gap between them is never seen from the
  // side, and the fusion must not invent a sheet across it.
  Mesh scene = makeSphere(Vec3(-0.17, 1.0, 0), 0.155);
  appendMesh(scene, makeSphere(Vec3(0.17, 1.0, 0), 0.155));
  auto views = renderViews(scene, {Vec3(0, 1.0, 1.2), Vec3(0, 1.0, -1.2)}, Vec3(0, 1.0, 0));
  auto scan = fuseRange(views->views, FusionOptions{});
  ASSERT_TRUE(scan) << scan.error().toString();
  std::size_t inGap = 0;
  for (const Vec3& p : scan->mesh.positions) {
    if (std::abs(p.x()) < 0.006 && std::abs(p.y() - 1.0) < 0.1) ++inGap;
  }
  EXPECT_EQ(inGap, 0u);
  EXPECT_GE(connectedComponents(scan->mesh).count(), 2u);
}

TEST(FuseRange, FloatingBlobIsRemoved) {
  Mesh scene = makeSphere(kCentre, kRadius);
  const Vec3 blob = kCentre + Vec3(0.45, 0.2, 0);
  appendMesh(scene, makeSphere(blob, 0.015, 12, 24));
  std::vector<Vec3> eyes = ringEyes(kCentre, 1.0, 6);
  auto views = renderViews(scene, eyes, kCentre);
  auto scan = fuseRange(views->views, FusionOptions{});
  ASSERT_TRUE(scan) << scan.error().toString();
  for (const Vec3& p : scan->mesh.positions)
    ASSERT_GT((p - blob).norm(), 0.05) << "blob vertex kept";
  EXPECT_GE(scan->stats.componentsRemoved, 1u);
  EXPECT_EQ(connectedComponents(scan->mesh).count(), 1u);
}

TEST(FuseRange, PhantomSeenByOneViewIsCarvedByAViewThatSeesThrough) {
  // View 0 (at +Z) reports a 3 cm disc 10 cm in front of the sphere where view 1 (at 60 degrees) sees the
  // sphere through it. Component removal is off, so only carving can remove the phantom.
  auto views = renderViews(makeSphere(kCentre, kRadius), ringEyes(kCentre, 1.0, 6), kCentre);
  const Vec3 c1 = ringEyes(kCentre, 1.0, 6)[1];
  const Vec3 s1 = kCentre + kRadius * (c1 - kCentre).normalized();
  const Vec3 phantom = s1 + 0.1 * (c1 - s1).normalized();
  const CameraModel& cam0 = views->views[0].calibration.camera;
  const auto centre = cam0.project(phantom);
  ASSERT_TRUE(centre && cam0.width > centre->x() && centre->x() > 0);
  const Vec3 inCamera = cam0.worldFromCamera.inverse() * phantom;
  const double radiusPx = 0.015 * cam0.fx / inCamera.z();
  for (int y = 0; y < cam0.height; ++y) {
    for (int x = 0; x < cam0.width; ++x) {
      if (std::hypot(x + 0.5 - centre->x(), y + 0.5 - centre->y()) < radiusPx) {
        views->images[0].at(x, y) = static_cast<std::uint16_t>(std::lround(inCamera.z() * 1000));
      }
    }
  }
  FusionOptions o;
  o.minComponentShare = 0;
  const auto near = [&](const Scan& scan) {
    std::size_t n = 0;
    for (const Vec3& p : scan.mesh.positions)
      n += (p - phantom).norm() < 0.03 ? 1 : 0;
    return n;
  };
  auto carved = fuseRange(views->views, o);
  ASSERT_TRUE(carved) << carved.error().toString();
  EXPECT_EQ(near(*carved), 0u) << "the phantom survived carving";
  o.carve = false;
  auto kept = fuseRange(views->views, o);
  ASSERT_TRUE(kept) << kept.error().toString();
  EXPECT_GT(near(*kept), 20u) << "without carving the phantom must appear (else this test proves nothing)";
}

TEST(FuseRange, FloorIsCutAway) {
  Mesh scene = makeSphere(Vec3(0, 0.26, 0), kRadius);
  Mesh floor;
  floor.positions = {Vec3(-1, 0, -1), Vec3(1, 0, -1), Vec3(1, 0, 1), Vec3(-1, 0, 1)};
  floor.triangles = {Tri(0, 2, 1), Tri(0, 3, 2)};
  appendMesh(scene, floor);
  std::vector<Vec3> eyes;
  for (const Vec3& e : ringEyes(Vec3(0, 0.26, 0), 1.0, 4))
    eyes.push_back(e + Vec3(0, 0.5, 0));
  auto views = renderViews(scene, eyes, Vec3(0, 0.26, 0));
  auto scan = fuseRange(views->views, FusionOptions{});
  ASSERT_TRUE(scan) << scan.error().toString();
  double minY = 1e9;
  for (const Vec3& p : scan->mesh.positions)
    minY = std::min(minY, p.y());
  EXPECT_GE(minY, FusionOptions{}.floorCutMetres);
  EXPECT_GT(scan->stats.floorTrianglesRemoved, 0u);
}

TEST(FuseRange, ConfidenceIsHigherWhereMoreViewsSee) {
  // Two views 90 degrees apart: the 45 degree band is seen by both, the front only by one.
  auto views = renderViews(makeSphere(kCentre, kRadius),
                           {kCentre + Vec3(0, 0, 1.0), kCentre + Vec3(1.0, 0, 0)}, kCentre);
  auto scan = fuseRange(views->views, FusionOptions{});
  ASSERT_TRUE(scan) << scan.error().toString();
  double confBoth = 0, confOne = 0, viewsBoth = 0, viewsOne = 0;
  int nBoth = 0, nOne = 0;
  const Vec3 both = Vec3(1, 0, 1).normalized();
  const Vec3 one = Vec3(-0.5, 0, 1).normalized();
  for (std::size_t v = 0; v < scan->mesh.vertexCount(); ++v) {
    const Vec3 d = (scan->mesh.positions[v] - kCentre).normalized();
    if (d.dot(both) > 0.97) {
      confBoth += scan->confidence[v];
      viewsBoth += scan->viewCount[v];
      ++nBoth;
    } else if (d.dot(one) > 0.97) {
      confOne += scan->confidence[v];
      viewsOne += scan->viewCount[v];
      ++nOne;
    }
  }
  ASSERT_GT(nBoth, 10);
  ASSERT_GT(nOne, 10);
  EXPECT_GT(confBoth / nBoth, confOne / nOne + 0.05);
  EXPECT_NEAR(viewsBoth / nBoth, 2.0, 0.3);
  EXPECT_NEAR(viewsOne / nOne, 1.0, 0.3);
  for (float c : scan->confidence) {
    ASSERT_GE(c, 0.0f);
    ASSERT_LE(c, 1.0f);
  }
}

TEST(FuseRange, BadInputsGiveClearErrors) {
  auto good = renderViews(makeSphere(kCentre, kRadius), {kCentre + Vec3(0, 0, 1.0)}, kCentre);
  {
    auto r = fuseRange({}, FusionOptions{});
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message().find("no depth views"), std::string::npos) << r.error().message();
  }
  {
    DepthView v = good->views[0];
    v.depth = nullptr;
    auto r = fuseRange(std::span<const DepthView>(&v, 1), FusionOptions{});
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message().find("'cam0'"), std::string::npos) << r.error().message();
  }
  {
    DepthImage zero(320, 240, 1, 0);
    DepthView v = good->views[0];
    v.depth = &zero;
    auto r = fuseRange(std::span<const DepthView>(&v, 1), FusionOptions{});
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message().find("valid pixel"), std::string::npos) << r.error().message();
  }
  {
    DepthView v = good->views[0];
    v.calibration.camera.width = 640;
    v.calibration.camera.height = 480;
    auto r = fuseRange(std::span<const DepthView>(&v, 1), FusionOptions{});
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message().find("320x240"), std::string::npos) << r.error().message();
    EXPECT_NE(r.error().message().find("640x480"), std::string::npos) << r.error().message();
  }
  {
    DepthView v = good->views[0];
    v.calibration.depthScaleMetres = 0;
    auto r = fuseRange(std::span<const DepthView>(&v, 1), FusionOptions{});
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message().find("depthScaleMetres"), std::string::npos) << r.error().message();
  }
  {
    FusionOptions o;
    o.voxelSize = 0;
    auto r = fuseRange(good->views, o);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message().find("fusion.voxel_size"), std::string::npos) << r.error().message();
  }
  {
    FusionOptions o;
    o.maxMemoryMb = 1;
    o.voxelSize = 0.001;
    auto r = fuseRange(good->views, o);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message().find("fusion.max_memory_mb"), std::string::npos) << r.error().message();
  }
}

}  // namespace
}  // namespace station::acquisition
