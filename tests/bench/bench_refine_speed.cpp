// Speed of range refinement + post-processing + measurement on a 500k-triangle scan (issue 7: together
// <= 500 ms on 2 cores), next to the floor any implementation pays on the same scan: building its Embree
// scene, and one closestPoints pass of the avatar's vertices against it.
//
// The scan is what the towers8x2 rig sees of the MakeHuman male_average truth body (triangles no head sees
// within 78 degrees of incidence are holes, confidence from the best incidence, ~0.5 mm noise), subdivided
// 1 -> 4 twice and then centroid-split until it has exactly 500 000 triangles. The start body is the
// generic body scaled to the stature and posed from the truth joint directions (a photo-clone stand-in;
// tests/bench/bench_refine.cpp measures accuracy with a more faithful one). Skips without shared data.
//
//   station_bench --benchmark_filter=Refine --benchmark_out=build/refine_bench.json
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <random>

#include "core/raycast/ray_caster.h"
#include "fitting/hanim/hanim.h"
#include "fitting/measure/measure.h"
#include "fitting/post/post.h"
#include "fitting/refine/refine.h"
#include "fitting/refine/stages.h"
#include "sim/booth.h"
#include "tests/support/subdivide.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

constexpr std::size_t kScanTriangles = 500000;

// CPU time of the whole process (every thread), ms: on a shared machine wall time alone says little.
double processCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * (u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-3 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// The benchmark's inputs, built once per binary.
struct RefineBench {
  Mesh scan;
  std::vector<float> confidence;
  avatar::FittedBody start;
};

// Splits evenly spaced triangles at their centroid (1 -> 3, same surface) until there are `target`.
void centroidSplitTo(Mesh& m, std::vector<float>& confidence, std::size_t target) {
  if (m.triangles.size() >= target) return;
  const std::size_t splits = (target - m.triangles.size()) / 2;
  const std::size_t original = m.triangles.size();
  for (std::size_t k = 0; k < splits; ++k) {
    const std::size_t t = k * original / splits;
    const Tri tri = m.triangles[t];
    const auto c = static_cast<std::uint32_t>(m.positions.size());
    m.positions.push_back((m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3.0);
    confidence.push_back((confidence[tri[0]] + confidence[tri[1]] + confidence[tri[2]]) / 3.0f);
    m.triangles[t] = Tri(tri[0], tri[1], c);
    m.triangles.emplace_back(tri[1], tri[2], c);
    m.triangles.emplace_back(tri[2], tri[0], c);
  }
}

Result<std::unique_ptr<RefineBench>> makeBench() {
  const auto skel = testing::sharedDataFile("bodies/makehuman/default.mhskel");
  if (!skel) return Error(ErrorCode::kNotFound, "shared data bodies/makehuman not found");
  sim::SimOptions o;
  o.body.source = sim::BodySource::kMakeHuman;
  o.body.makehumanDir = skel->parent_path();
  o.body.makehumanPreset = "male_average";
  o.rig.preset = sim::RigPreset::kTowers8x2;
  o.rig.photos = false;
  STATION_ASSIGN_OR_RETURN(auto booth, sim::SimBooth::create(o));
  const Mesh& truth = booth->body().mesh;
  // Visibility and confidence per truth triangle from the ideal renders of every head.
  std::vector<float> bestCos(truth.triangles.size(), 0.0f);
  for (std::size_t h = 0; h < booth->rig().heads.size(); ++h) {
    STATION_ASSIGN_OR_RETURN(auto render, booth->idealRender(h));
    for (int y = 0; y < render->triangle.height(); ++y)
      for (int x = 0; x < render->triangle.width(); ++x) {
        const std::uint32_t t = render->triangle.at(x, y);
        if (t < truth.triangles.size() && !render->backFace.at(x, y))
          bestCos[t] = std::max(bestCos[t], render->cosIncidence.at(x, y));
      }
  }
  constexpr double kPi = 3.14159265358979323846;
  const auto cosFull = static_cast<float>(std::cos(78.0 * kPi / 180.0));
  const auto cosStart = static_cast<float>(std::cos(62.0 * kPi / 180.0));
  auto bench = std::make_unique<RefineBench>();
  bench->scan.positions = truth.positions;
  std::vector<float> vertexCos(truth.positions.size(), 0.0f);
  for (std::size_t t = 0; t < truth.triangles.size(); ++t) {
    if (bestCos[t] < cosFull) continue;
    bench->scan.triangles.push_back(truth.triangles[t]);
    for (int k = 0; k < 3; ++k)
      vertexCos[truth.triangles[t][k]] = std::max(vertexCos[truth.triangles[t][k]], bestCos[t]);
  }
  const std::vector<Vec3f> normals = computeVertexNormals(truth);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, 0.0005);
  for (std::size_t v = 0; v < truth.positions.size(); ++v) {
    bench->scan.positions[v] += gauss(rng) * normals[v].cast<double>();
    bench->confidence.push_back(
        0.2f + 0.8f * std::clamp((vertexCos[v] - cosFull) / (cosStart - cosFull), 0.0f, 1.0f));
  }
  while (4 * bench->scan.triangles.size() <= kScanTriangles)
    testing::midpointSubdivide(bench->scan, bench->confidence);
  centroidSplitTo(bench->scan, bench->confidence, kScanTriangles);
  bench->scan.normals = computeVertexNormals(bench->scan);
  // Start: generic body at the stature, posed from the truth joint directions.
  const body::GenericBody& g = body::buildGenericBody();
  avatar::FittedBody& f = bench->start;
  f = avatar::genericFitted(g);
  const Eigen::AlignedBox3d tb = boundingBox(truth), gb = boundingBox(g.skin);
  refine::scaleFitted(f, (tb.max().y() - tb.min().y()) / (gb.max().y() - gb.min().y()));
  std::map<std::string, Vec3> tj;
  for (const auto& p : booth->body().joints)
    tj[p.name] = p.position;
  auto jid = [](const char* name) { return *hanim::jointIndex(name); };
  if (tj.count("l_hip") && tj.count("r_hip")) {
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> c, avatar::captureJointCentres(f));
    f.pose.rootTranslation += 0.5 * (tj["l_hip"] + tj["r_hip"]) - 0.5 * (c[jid("l_hip")] + c[jid("r_hip")]);
  }
  const std::vector<std::pair<const char*, const char*>> links = {
      {"vl5", "skullbase"},      {"l_shoulder", "l_elbow"}, {"l_elbow", "l_wrist"},
      {"r_shoulder", "r_elbow"}, {"r_elbow", "r_wrist"},    {"l_hip", "l_knee"},
      {"l_knee", "l_ankle"},     {"r_hip", "r_knee"},       {"r_knee", "r_ankle"}};
  for (const auto& [a, b] : links) {
    if (!tj.count(a) || !tj.count(b)) continue;
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> c, avatar::captureJointCentres(f));
    const Vec3 dc = (c[jid(b)] - c[jid(a)]).normalized(), dt = (tj[b] - tj[a]).normalized();
    STATION_TRY(
        refine::rotateJointWorld(f, jid(a), Eigen::Quaterniond::FromTwoVectors(dc, dt).toRotationMatrix()));
  }
  f.provenance.assign(f.provenance.size(), avatar::Provenance::kPhoto);
  return bench;
}

const RefineBench* refineBench(benchmark::State& state) {
  static const auto bench = []() -> std::shared_ptr<RefineBench> {
    auto b = makeBench();
    return b ? std::shared_ptr<RefineBench>(std::move(*b)) : nullptr;
  }();
  if (!bench) state.SkipWithError("shared data bodies/makehuman not found (or the booth failed)");
  return bench.get();
}

// What the station runs: one scan index shared by refinement and post-processing, then measurements.
void BM_RefinePostMeasure(benchmark::State& state) {
  const RefineBench* b = refineBench(state);
  if (b == nullptr) return;
  const body::GenericBody& g = body::buildGenericBody();
  double index = 0, refine = 0, post = 0, measure = 0, align = 0, posture = 0, lengths = 0, project = 0,
         cpu = 0;
  for (auto _ : state) {
    avatar::FittedBody f = b->start;
    const double cpu0 = processCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    auto scanIndex = refine::buildScanIndex(b->scan, b->confidence);
    const auto t1 = std::chrono::steady_clock::now();
    auto rr = scanIndex ? refine::refineToScan(g, *scanIndex, refine::RefineOptions{}, f)
                        : Result<refine::RefineReport>(scanIndex.error());
    const auto t2 = std::chrono::steady_clock::now();
    auto pr =
        rr ? post::postProcess(g, &*scanIndex, post::PostOptions{}, f) : Result<post::PostReport>(rr.error());
    const auto t3 = std::chrono::steady_clock::now();
    auto mr = pr ? measure::measureAvatar(g, f) : Result<std::vector<measure::Measurement>>(pr.error());
    const auto t4 = std::chrono::steady_clock::now();
    cpu += processCpuMs() - cpu0;
    if (!mr) {
      state.SkipWithError(mr.error().toString().c_str());
      return;
    }
    auto ms = [](auto a, auto z) { return std::chrono::duration<double, std::milli>(z - a).count(); };
    index += ms(t0, t1);
    refine += ms(t1, t2);
    post += ms(t2, t3);
    measure += ms(t3, t4);
    align += rr->alignMs;
    posture += rr->postureMs;
    lengths += rr->lengthsMs;
    project += rr->projectMs;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["index_ms"] = index / n;
  state.counters["refine_ms"] = refine / n;
  state.counters["align_ms"] = align / n;
  state.counters["posture_ms"] = posture / n;
  state.counters["lengths_ms"] = lengths / n;
  state.counters["project_ms"] = project / n;
  state.counters["post_ms"] = post / n;
  state.counters["measure_ms"] = measure / n;
  state.counters["cpu_ms_all_threads"] = cpu / n;
  state.counters["scan_triangles"] = static_cast<double>(b->scan.triangles.size());
}
BENCHMARK(BM_RefinePostMeasure)
    ->Name("BM_RefinePostMeasure/500k")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Floor 1: building the robust Embree scene of the scan alone.
void BM_RefineFloorEmbreeBuild(benchmark::State& state) {
  const RefineBench* b = refineBench(state);
  if (b == nullptr) return;
  for (auto _ : state) {
    auto caster = RayCaster::build(b->scan);
    benchmark::DoNotOptimize(caster);
  }
}
BENCHMARK(BM_RefineFloorEmbreeBuild)
    ->Name("BM_RefineFloorEmbreeBuild/500k")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Floor 2: one closestPoints pass of the start avatar's capture vertices against the scan (4 cm radius).
void BM_RefineFloorClosestPoints(benchmark::State& state) {
  const RefineBench* b = refineBench(state);
  if (b == nullptr) return;
  auto caster = RayCaster::build(b->scan);
  auto pos = avatar::capturePositions(body::buildGenericBody(), b->start);
  if (!caster || !pos) {
    state.SkipWithError("ray caster or capture positions failed");
    return;
  }
  std::vector<Vec3f> points(pos->size());
  for (std::size_t v = 0; v < points.size(); ++v)
    points[v] = (*pos)[v].cast<float>();
  std::vector<ClosestPoint> out(points.size());
  for (auto _ : state) {
    caster->closestPoints(points, 0.04f, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points.size()));
}
BENCHMARK(BM_RefineFloorClosestPoints)
    ->Name("BM_RefineFloorClosestPoints/500k")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace station
