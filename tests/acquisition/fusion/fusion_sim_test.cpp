// The built-in visitor in the simulated booth (towers8x2 at 320x240, structured-light noise): the fused
// surface lies within 1.5 mm of the true posed body on average (no data files needed).
#include <gtest/gtest.h>

#include <algorithm>

#include "acquisition/fusion/fusion.h"
#include "core/raycast/ray_caster.h"
#include "sim/booth.h"

namespace station::acquisition {
namespace {

TEST(FuseRangeSim, BuiltinVisitorStructuredLightWithinOneAndAHalfMillimetres) {
  sim::SimOptions so;
  so.noisePreset = "structured-light";
  auto noise = sim::noisePreset(so.noisePreset);
  ASSERT_TRUE(noise);
  so.noise = *noise;
  so.seed = 7;
  so.rig.photos = false;
  // Half the default resolution and a coarser body keep the test fast under the sanitizers; the default rig
  // (640x480) and the MakeHuman bodies are measured by the fusion benchmark.
  so.rig.width = 320;
  so.rig.height = 240;
  so.body.builtinGridMetres = 0.02;
  auto booth = sim::SimBooth::create(so);
  ASSERT_TRUE(booth) << booth.error().toString();
  const auto& heads = (*booth)->rig().heads;
  std::vector<DepthImage> frames;
  frames.reserve(heads.size());
  std::vector<DepthView> views;
  for (std::size_t h = 0; h < heads.size(); ++h) {
    auto f = (*booth)->rangeFrame(h, 0);
    ASSERT_TRUE(f) << f.error().toString();
    frames.push_back(std::move(f->depth));
    DepthView v;
    v.deviceId = heads[h].name;
    v.calibration.camera = heads[h].camera;
    views.push_back(v);
  }
  for (std::size_t h = 0; h < heads.size(); ++h)
    views[h].depth = &frames[h];
  auto scan = fuseRange(views, FusionOptions{});
  ASSERT_TRUE(scan) << scan.error().toString();

  std::vector<Eigen::Vector3f> points;
  for (const Vec3& p : scan->mesh.positions)
    points.push_back(p.cast<float>());
  std::vector<ClosestPoint> closest(points.size());
  (*booth)->caster().closestPoints(points, 0.5f, closest);
  std::vector<double> d;
  for (const ClosestPoint& c : closest)
    d.push_back(c.found() ? c.distance : 0.5);
  double mean = 0;
  for (double x : d)
    mean += x;
  mean /= static_cast<double>(d.size());
  std::sort(d.begin(), d.end());
  const double p95 = d[d.size() * 95 / 100];
  RecordProperty("mean_mm", std::to_string(mean * 1000));
  RecordProperty("p95_mm", std::to_string(p95 * 1000));
  EXPECT_LT(mean, 0.0015) << "p95 " << p95;
  EXPECT_LT(p95, 0.006);
  const EdgeReport edges = analyseEdges(scan->mesh);
  EXPECT_EQ(edges.nonManifoldEdges, 0u);
  EXPECT_EQ(edges.misorientedEdges, 0u);
  EXPECT_GT(scan->mesh.vertexCount(), 40000u);
  std::cout << "fused " << scan->mesh.vertexCount() << " vertices in " << scan->stats.seconds << " s; mean "
            << mean * 1000 << " mm, p95 " << p95 * 1000 << " mm\n";
}

}  // namespace
}  // namespace station::acquisition
