// Ray caster rates on the 27k-triangle MakeHuman body: camera rays (plain Embree reference, single calls,
// batch), normal projection from the vertices, closest points (single vs batch) and BVH build.
// Rates are items/s (rays, lines, queries or triangles per second).
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numeric>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/meshio/mesh_io.h"
#include "core/raycast/ray_caster.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

constexpr const char* kBodyFile = "bodies/makehuman/base_body_only.obj";
constexpr double kDecimetresToMetres = 0.1;
constexpr int kImageWidth = 640, kImageHeight = 480;
constexpr float kFocalPixels = 525.0f;
constexpr float kCameraDistanceMetres = 2.5f;

// The body in metres, or nullptr when the shared data is absent (loaded once).
const Mesh* body() {
  static const std::optional<Mesh> mesh = []() -> std::optional<Mesh> {
    const auto path = testing::sharedDataFile(kBodyFile);
    if (!path) return std::nullopt;
    auto read = readMesh(*path);
    if (!read) return std::nullopt;
    for (Vec3& p : read->positions)
      p *= kDecimetresToMetres;
    return std::move(*read);
  }();
  return mesh ? &*mesh : nullptr;
}

bool skipWithoutBody(benchmark::State& state) {
  if (body()) return false;
  state.SkipWithError("shared data bodies/makehuman/base_body_only.obj not found (set STATION_DATA_DIR)");
  return true;
}

RayCaster& caster(bool robust) {
  static std::unique_ptr<RayCaster> casters[2];
  auto& slot = casters[robust ? 1 : 0];
  if (!slot) {
    RayCasterOptions options;
    options.robust = robust;
    slot = std::make_unique<RayCaster>(std::move(RayCaster::build(*body(), options)).value());
  }
  return *slot;
}

// A 640x480 pinhole image from 2.5 m in front of the body (the visitor faces +Z), row by row.
const std::vector<Ray>& cameraRays() {
  static const std::vector<Ray> rays = [] {
    const Eigen::AlignedBox3d box = [] {
      Eigen::AlignedBox3d b;
      for (const Vec3& p : body()->positions)
        b.extend(p);
      return b;
    }();
    const Eigen::Vector3f centre = box.center().cast<float>();
    const Eigen::Vector3f eye = centre + Eigen::Vector3f(0, 0, kCameraDistanceMetres);
    std::vector<Ray> out;
    out.reserve(kImageWidth * kImageHeight);
    for (int y = 0; y < kImageHeight; ++y) {
      for (int x = 0; x < kImageWidth; ++x) {
        // Camera +X = world +X, camera +Y (down) = world -Y, camera +Z (forward) = world -Z.
        const float cx = (x + 0.5f - kImageWidth / 2.0f) / kFocalPixels;
        const float cy = (y + 0.5f - kImageHeight / 2.0f) / kFocalPixels;
        Ray ray;
        ray.origin = eye;
        ray.direction = Eigen::Vector3f(cx, -cy, -1.0f);
        out.push_back(ray);
      }
    }
    return out;
  }();
  return rays;
}

// Per-vertex unit normals (area weighted) of the body.
const std::vector<Eigen::Vector3f>& vertexNormals() {
  static const std::vector<Eigen::Vector3f> normals = [] {
    const Mesh& mesh = *body();
    std::vector<Vec3> sum(mesh.positions.size(), Vec3::Zero());
    for (const Tri& t : mesh.triangles) {
      const Vec3 n =
          (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
      for (int k = 0; k < 3; ++k)
        sum[t[k]] += n;
    }
    std::vector<Eigen::Vector3f> out;
    for (const Vec3& n : sum)
      out.push_back(n.norm() > 0 ? Eigen::Vector3f(n.normalized().cast<float>()) : Eigen::Vector3f::UnitY());
    return out;
  }();
  return normals;
}

// Line origins: the vertices themselves (offset 0) or moved along the normal by up to +-1 cm, as a fitted
// body's vertices sit near a scan.
std::vector<Eigen::Vector3f> lineOrigins(bool offset) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> along(-0.01f, 0.01f);
  std::vector<Eigen::Vector3f> origins;
  const auto& normals = vertexNormals();
  for (std::size_t i = 0; i < body()->positions.size(); ++i) {
    origins.push_back(body()->positions[i].cast<float>() + (offset ? along(rng) : 0.0f) * normals[i]);
  }
  return origins;
}

// Points near the surface: uniform on the triangles (area weighted), moved up to +-2 cm along the face
// normal; in random order unless `meshOrder`.
const std::vector<Eigen::Vector3f>& nearSurfacePoints(bool meshOrder) {
  static const std::vector<Eigen::Vector3f> sorted = [] {
    const Mesh& mesh = *body();
    std::vector<double> cumulative;
    double total = 0;
    for (const Tri& t : mesh.triangles) {
      total += 0.5 * (mesh.positions[t[1]] - mesh.positions[t[0]])
                         .cross(mesh.positions[t[2]] - mesh.positions[t[0]])
                         .norm();
      cumulative.push_back(total);
    }
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<std::pair<std::size_t, Eigen::Vector3f>> samples;
    for (int i = 0; i < 100000; ++i) {
      const std::size_t t = std::min<std::size_t>(
          std::lower_bound(cumulative.begin(), cumulative.end(), unit(rng) * total) - cumulative.begin(),
          mesh.triangles.size() - 1);
      double u = unit(rng), v = unit(rng);
      if (u + v > 1) u = 1 - u, v = 1 - v;
      const Vec3 a = mesh.positions[mesh.triangles[t][0]], b = mesh.positions[mesh.triangles[t][1]],
                 c = mesh.positions[mesh.triangles[t][2]];
      const Vec3 n = (b - a).cross(c - a).normalized();
      const Vec3 p = a + u * (b - a) + v * (c - a) + (unit(rng) * 0.04 - 0.02) * n;
      samples.emplace_back(t, p.cast<float>());
    }
    std::sort(samples.begin(), samples.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<Eigen::Vector3f> out;
    for (const auto& s : samples)
      out.push_back(s.second);
    return out;
  }();
  static const std::vector<Eigen::Vector3f> shuffled = [] {
    std::vector<Eigen::Vector3f> out = sorted;
    std::shuffle(out.begin(), out.end(), std::mt19937(3));
    return out;
  }();
  return meshOrder ? sorted : shuffled;
}

void reportHits(benchmark::State& state, std::size_t items, std::size_t hits) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * items));
  state.counters["items"] = static_cast<double>(items);
  state.counters["hit_fraction"] = items ? static_cast<double>(hits) / static_cast<double>(items) : 0.0;
}

// (a) The reference: a plain Embree scene (default flags) and rtcIntersect1 in a loop on one thread.
void BM_CameraRays_EmbreeReference(benchmark::State& state) {
  if (skipWithoutBody(state)) return;
  const Mesh& mesh = *body();
  RTCDevice device = rtcNewDevice(nullptr);
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.positions.size()));
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      vertices[3 * i + k] = static_cast<float>(mesh.positions[i][k]);
  }
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k)
      indices[3 * t + k] = mesh.triangles[t][k];
  }
  rtcCommitGeometry(geometry);
  RTCScene scene = rtcNewScene(device);
  rtcAttachGeometry(scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene);

  const auto& rays = cameraRays();
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (const Ray& r : rays) {
      RTCRayHit rh;
      rh.ray.org_x = r.origin.x();
      rh.ray.org_y = r.origin.y();
      rh.ray.org_z = r.origin.z();
      rh.ray.tnear = 0.0f;
      rh.ray.dir_x = r.direction.x();
      rh.ray.dir_y = r.direction.y();
      rh.ray.dir_z = r.direction.z();
      rh.ray.time = 0.0f;
      rh.ray.tfar = std::numeric_limits<float>::infinity();
      rh.ray.mask = 0xFFFFFFFFu;
      rh.ray.id = 0;
      rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &rh);
      hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
    }
    benchmark::DoNotOptimize(hits);
  }
  reportHits(state, rays.size(), hits);
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
}
BENCHMARK(BM_CameraRays_EmbreeReference)->Unit(benchmark::kMillisecond)->UseRealTime();

// (b) RayCaster::closestHit in a loop on one thread. Arg: robust.
void BM_CameraRays_ClosestHitLoop(benchmark::State& state) {
  if (skipWithoutBody(state)) return;
  const RayCaster& rc = caster(state.range(0) != 0);
  const auto& rays = cameraRays();
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (const Ray& r : rays)
      hits += rc.closestHit(r).hit();
    benchmark::DoNotOptimize(hits);
  }
  reportHits(state, rays.size(), hits);
}
BENCHMARK(BM_CameraRays_ClosestHitLoop)
    ->ArgName("robust")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// (c) RayCaster::closestHits: packets of 16 on all cores. Arg: robust.
void BM_CameraRays_ClosestHitsBatch(benchmark::State& state) {
  if (skipWithoutBody(state)) return;
  const RayCaster& rc = caster(state.range(0) != 0);
  const auto& rays = cameraRays();
  std::vector<Hit> hits(rays.size());
  for (auto _ : state) {
    rc.closestHits(rays, hits);
    benchmark::DoNotOptimize(hits.data());
  }
  reportHits(state, rays.size(),
             std::count_if(hits.begin(), hits.end(), [](const Hit& h) { return h.hit(); }));
}
BENCHMARK(BM_CameraRays_ClosestHitsBatch)
    ->ArgName("robust")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Visibility: occludedBatch on the camera rays. Arg: robust.
void BM_CameraRays_OccludedBatch(benchmark::State& state) {
  if (skipWithoutBody(state)) return;
  const RayCaster& rc = caster(state.range(0) != 0);
  const auto& rays = cameraRays();
  std::vector<std::uint8_t> blocked(rays.size());
  for (auto _ : state) {
    rc.occludedBatch(rays, blocked);
    benchmark::DoNotOptimize(blocked.data());
  }
  reportHits(state, rays.size(), std::count(blocked.begin(), blocked.end(), 1));
}
BENCHMARK(BM_CameraRays_OccludedBatch)
    ->ArgName("robust")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Normal projection from every body vertex along its normal: single calls on one thread.
// Args: robust, offset (0 = from the vertex itself, 1 = moved up to +-1 cm along the normal).
void BM_NormalProjection_Loop(benchmark::State& state) {
  if (skipWithoutBody(state)) return;
  const RayCaster& rc = caster(state.range(0) != 0);
  const auto origins = lineOrigins(state.range(1) != 0);
  const auto& normals = vertexNormals();
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (std::size_t i = 0; i < origins.size(); ++i)
      hits += rc.nearestAlongLine(origins[i], normals[i], 0.1f).hit();
    benchmark::DoNotOptimize(hits);
  }
  reportHits(state, origins.size(), hits);
}
BENCHMARK(BM_NormalProjection_Loop)
    ->ArgNames({"robust", "offset"})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({0, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same with nearestAlongLines (packets on all cores).
void BM_NormalProjection_Batch(benchmark::State& state) {
  if (skipWithoutBody(state)) return;
  const RayCaster& rc = caster(state.range(0) != 0);
  const auto origins = lineOrigins(state.range(1) != 0);
  const auto& normals = vertexNormals();
  std::vector<Hit> hits(origins.size());
  for (auto _ : state) {
    rc.nearestAlongLines(origins, normals, 0.1f, hits);
    benchmark::DoNotOptimize(hits.data());
  }
  reportHits(state, origins.size(),
             std::count_if(hits.begin(), hits.end(), [](const Hit& h) { return h.hit(); }));
}
BENCHMARK(BM_NormalProjection_Batch)
    ->ArgNames({"robust", "offset"})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Args({0, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// closestPoint in a loop on one thread, 100k points within 2 cm of the surface.
// Arg: meshOrder (1 = points grouped by triangle, 0 = random order).
void BM_ClosestPoint_Loop(benchmark::State& state) {
  if (skipWithoutBody(state)) return;
  const RayCaster& rc = caster(true);
  const auto& points = nearSurfacePoints(state.range(0) != 0);
  double sum = 0;
  for (auto _ : state) {
    sum = 0;
    for (const auto& p : points)
      sum += rc.closestPoint(p).distance;
    benchmark::DoNotOptimize(sum);
  }
  reportHits(state, points.size(), points.size());
  state.counters["mean_distance_mm"] = 1000.0 * sum / static_cast<double>(points.size());
}
BENCHMARK(BM_ClosestPoint_Loop)
    ->ArgName("meshOrder")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// closestPoints: Morton-sorted, on all cores.
void BM_ClosestPoints_Batch(benchmark::State& state) {
  if (skipWithoutBody(state)) return;
  const RayCaster& rc = caster(true);
  const auto& points = nearSurfacePoints(state.range(0) != 0);
  std::vector<ClosestPoint> out(points.size());
  for (auto _ : state) {
    rc.closestPoints(points, std::numeric_limits<float>::infinity(), out);
    benchmark::DoNotOptimize(out.data());
  }
  reportHits(state, points.size(), points.size());
}
BENCHMARK(BM_ClosestPoints_Batch)
    ->ArgName("meshOrder")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// RayCaster::build (copy, validation, device and BVH). Args: robust, highQualityBuild.
void BM_Build(benchmark::State& state) {
  if (skipWithoutBody(state)) return;
  RayCasterOptions options;
  options.robust = state.range(0) != 0;
  options.highQualityBuild = state.range(1) != 0;
  for (auto _ : state) {
    auto built = RayCaster::build(*body(), options);
    benchmark::DoNotOptimize(built);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * body()->triangles.size()));
  state.counters["triangles"] = static_cast<double>(body()->triangles.size());
}
BENCHMARK(BM_Build)
    ->ArgNames({"robust", "high"})
    ->Args({1, 0})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace station
