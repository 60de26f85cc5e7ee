// Range fusion quality and speed, side by side with Open3D's ScalableTSDFVolume on the same frames.
//
// BM_FusionQualityVsOpen3d (one iteration): every MakeHuman body of ../shared/data/bodies/makehuman in the
// default booth (towers8x2, 640x480) with the structured-light noise preset, frame 0 of every head. Our
// fuseRange and Open3D (tools/bench_fusion_open3d.py, run once for all bodies) fuse the same degraded
// frames at the same voxel size and truncation; both meshes are measured the same way against the posed
// truth mesh: scan -> truth distance (mean, p95) on the observed surface, completeness = share of truth
// points seen by some head in the ideal renders that lie within 5 mm of the scan, holes by region (the
// body material: skin, shirt, trousers, shoes, hair). Writes JSON to $STATION_FUSION_BENCH_JSON or
// <repo>/build/fusion_bench.json and a markdown table beside it (.md). $STATION_FUSION_BENCH_BODIES limits
// the bodies (comma list), $STATION_PYTHON picks the interpreter (default /usr/bin/python3),
// $STATION_FUSION_BENCH_SET overrides fusion options ("fusion.voxel_size=0.003;fusion.carve=false") and
// $STATION_FUSION_BENCH_NO_OPEN3D skips the peer (tuning runs).
// BM_FuseRange: our fusion alone on male_average, timed by Google Benchmark.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "acquisition/fusion/fusion.h"
#include "core/meshio/mesh_io.h"
#include "core/raycast/ray_caster.h"
#include "sim/booth.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

using acquisition::DepthView;
using acquisition::FusionOptions;

const std::vector<std::string> kBodies = {
    "base", "male_average", "female_average", "male_heavy_short", "female_slim_tall", "female_heavy"};
constexpr double kCompleteMetres = 0.005;  // a truth point within 5 mm of the scan is covered

// One simulated capture of one body.
struct Capture {
  std::string name;
  std::shared_ptr<sim::SimBooth> booth;
  std::vector<DepthImage> frames;
  std::vector<DepthView> views;
  std::vector<Eigen::Vector3f> visible;  // truth points seen by some head in the ideal renders
  std::vector<std::string> region;       // material of each visible point
};

std::optional<std::filesystem::path> makehumanDir() {
  const auto skel = testing::sharedDataFile("bodies/makehuman/default.mhskel");
  if (!skel) return std::nullopt;
  return skel->parent_path();
}

Result<std::unique_ptr<Capture>> makeCapture(const std::string& body, const std::filesystem::path& dir) {
  sim::SimOptions o;
  o.body.source = sim::BodySource::kMakeHuman;
  o.body.makehumanDir = dir;
  o.body.makehumanPreset = body;
  o.rig.preset = sim::RigPreset::kTowers8x2;
  o.rig.photos = false;
  o.noisePreset = "structured-light";
  o.noise = *sim::noisePreset(o.noisePreset);
  o.seed = 7;
  STATION_ASSIGN_OR_RETURN(auto booth, sim::SimBooth::create(o));
  auto c = std::make_unique<Capture>();
  c->name = body;
  c->booth = booth;
  const auto& heads = booth->rig().heads;
  const Mesh& truth = booth->body().mesh;
  for (std::size_t h = 0; h < heads.size(); ++h) {
    STATION_ASSIGN_OR_RETURN(sim::DegradedFrame f, booth->rangeFrame(h, 0));
    c->frames.push_back(std::move(f.depth));
    DepthView v;
    v.deviceId = heads[h].name;
    v.calibration.camera = heads[h].camera;
    c->views.push_back(v);
    STATION_ASSIGN_OR_RETURN(auto ideal, booth->idealRender(h));
    for (int y = 0; y < ideal->triangle.height(); y += 2) {
      for (int x = 0; x < ideal->triangle.width(); x += 2) {
        const std::uint32_t t = ideal->triangle.at(x, y);
        if (t == Hit::kNoHit) continue;
        const float u = ideal->barycentric.at(x, y, 0), w = ideal->barycentric.at(x, y, 1);
        const Tri& tri = truth.triangles[t];
        const Vec3 p =
            (1 - u - w) * truth.positions[tri[0]] + u * truth.positions[tri[1]] + w * truth.positions[tri[2]];
        c->visible.push_back(p.cast<float>());
        const auto& mats = booth->body().materials;
        c->region.push_back(tri[0] < mats.size() ? sim::materialName(mats[tri[0]]) : "unknown");
      }
    }
  }
  for (std::size_t h = 0; h < heads.size(); ++h)
    c->views[h].depth = &c->frames[h];
  return c;
}

// Scan quality against the capture's truth.
nlohmann::json evaluate(const Mesh& scanIn, const Capture& c) {
  nlohmann::json j;
  Mesh scan = scanIn;
  removeDegenerateTriangles(scan, 1e-14);
  j["vertices"] = scan.vertexCount();
  j["triangles"] = scan.triangleCount();
  if (scan.empty()) {
    j["error"] = "empty mesh";
    return j;
  }
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(scan.vertexCount());
  for (const Vec3& p : scan.positions)
    pts.push_back(p.cast<float>());
  std::vector<ClosestPoint> cp(pts.size());
  c.booth->caster().closestPoints(pts, 1.0f, cp);
  std::vector<double> d;
  d.reserve(cp.size());
  for (const ClosestPoint& q : cp)
    d.push_back(q.found() ? q.distance : 1.0);
  double mean = 0;
  for (double x : d)
    mean += x;
  mean /= static_cast<double>(d.size());
  std::sort(d.begin(), d.end());
  j["mean_mm"] = mean * 1000;
  j["p95_mm"] = d[d.size() * 95 / 100] * 1000;
  j["max_mm"] = d.back() * 1000;

  auto caster = RayCaster::build(scan);
  if (!caster) {
    j["error"] = caster.error().toString();
    return j;
  }
  std::vector<ClosestPoint> back(c.visible.size());
  caster->closestPoints(c.visible, static_cast<float>(kCompleteMetres), back);
  std::map<std::string, std::pair<std::size_t, std::size_t>> byRegion;  // visible, missing
  std::size_t covered = 0;
  for (std::size_t i = 0; i < back.size(); ++i) {
    auto& r = byRegion[c.region[i]];
    ++r.first;
    if (back[i].found() && back[i].distance <= kCompleteMetres) {
      ++covered;
    } else {
      ++r.second;
    }
  }
  j["completeness"] =
      static_cast<double>(covered) / static_cast<double>(std::max<std::size_t>(1, back.size()));
  nlohmann::json holes;
  for (const auto& [name, counts] : byRegion) {
    holes[name] = {{"visible_points", counts.first},
                   {"hole_share", static_cast<double>(counts.second) / static_cast<double>(counts.first)}};
  }
  j["holes_by_region"] = holes;
  return j;
}

// Writes frames and calibrations for the Open3D script; returns the index JSON.
Status writeFrames(const Capture& c, const std::filesystem::path& dir, nlohmann::json& index) {
  nlohmann::json body;
  body["name"] = c.name;
  std::filesystem::create_directories(dir / c.name);
  for (const DepthView& v : c.views) {
    const std::string rel = c.name + "/" + v.deviceId + ".png";
    STATION_TRY(writePng16(dir / rel, *v.depth));
    const CameraModel& cam = v.calibration.camera;
    const Eigen::Matrix4d m = cam.worldFromCamera.inverse().matrix();
    nlohmann::json e = nlohmann::json::array();
    for (int r = 0; r < 4; ++r)
      e.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
    body["views"].push_back({{"depth", rel},
                             {"width", cam.width},
                             {"height", cam.height},
                             {"fx", cam.fx},
                             {"fy", cam.fy},
                             {"cx", cam.cx},
                             {"cy", cam.cy},
                             {"depth_scale", v.calibration.depthScaleMetres},
                             {"camera_from_world", e}});
  }
  index["bodies"].push_back(body);
  return ok();
}

std::vector<std::string> selectedBodies() {
  const char* env = std::getenv("STATION_FUSION_BENCH_BODIES");
  if (!env || !*env) return kBodies;
  std::vector<std::string> out;
  std::stringstream ss(env);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Fusion options: defaults plus $STATION_FUSION_BENCH_SET overrides ("fusion.key=value;fusion.key=value").
Result<FusionOptions> benchOptions(std::vector<std::string>& overrides) {
  const char* env = std::getenv("STATION_FUSION_BENCH_SET");
  std::stringstream ss(env ? env : "");
  std::string item;
  while (std::getline(ss, item, ';')) {
    if (!item.empty()) overrides.push_back(item);
  }
  static const ConfigSchema schema = acquisition::fusionConfigSchema();
  STATION_ASSIGN_OR_RETURN(Config config, Config::parse("{}", "STATION_FUSION_BENCH_SET", schema, overrides));
  return acquisition::fusionOptionsFromConfig(config);
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

void BM_FusionQualityVsOpen3d(benchmark::State& state) {
  const auto dir = makehumanDir();
  if (!dir) {
    state.SkipWithError("shared data bodies/makehuman not found (set STATION_DATA_DIR)");
    return;
  }
  std::vector<std::string> overrides;
  auto parsed = benchOptions(overrides);
  if (!parsed) {
    state.SkipWithError(parsed.error().toString().c_str());
    return;
  }
  const FusionOptions options = *parsed;
  const std::filesystem::path framesDir = testing::makeTempDir("fusion_bench");
  for (auto _ : state) {
    std::vector<std::unique_ptr<Capture>> captures;
    nlohmann::json index;
    index["voxel_size"] = options.voxelSize;
    index["truncation_voxels"] = options.truncationVoxels;
    index["repeats"] = 3;
    nlohmann::json report;
    report["noise_preset"] = "structured-light";
    report["rig"] = "towers8x2 640x480, frame 0 of 16 heads, seed 7";
    report["voxel_size"] = options.voxelSize;
    report["truncation_voxels"] = options.truncationVoxels;
    report["option_overrides"] = overrides;
    report["cores"] = std::thread::hardware_concurrency();
    report["completeness_tolerance_mm"] = kCompleteMetres * 1000;
    for (const std::string& body : selectedBodies()) {
      auto c = makeCapture(body, *dir);
      if (!c) {
        state.SkipWithError(("capture of " + body + " failed: " + c.error().toString()).c_str());
        return;
      }
      if (Status s = writeFrames(**c, framesDir, index); !s) {
        state.SkipWithError(s.error().toString().c_str());
        return;
      }
      captures.push_back(std::move(*c));
    }
    {
      std::ofstream f(framesDir / "index.json");
      f << index.dump();
    }
    // Open3D first (its own process), so our runs are not measured while it loads.
    const char* py = std::getenv("STATION_PYTHON");
    const std::string python = py && *py ? py : "/usr/bin/python3";
    const std::string cmd =
        python + " " + STATION_SOURCE_DIR + "/tools/bench_fusion_open3d.py " + framesDir.string();
    const bool skipPeer = std::getenv("STATION_FUSION_BENCH_NO_OPEN3D") != nullptr;  // quick tuning runs
    const int rc = skipPeer ? -1 : std::system(cmd.c_str());
    nlohmann::json o3d;
    {
      std::ifstream f(framesDir / "open3d.json");
      if (rc == 0 && f) o3d = nlohmann::json::parse(f, nullptr, false);
    }
    if (o3d.is_discarded() || o3d.is_null())
      o3d = {{"error", "tools/bench_fusion_open3d.py failed (exit " + std::to_string(rc) + ")"}};
    report["open3d_version"] = o3d.value("version", "");
    if (o3d.contains("error")) report["open3d_error"] = o3d["error"];

    double sumOurs = 0, sumTheirs = 0;
    std::ostringstream md;
    md << "| body | ours s | Open3D s | ours mean mm | Open3D mean mm | ours p95 mm | Open3D p95 mm | ours "
          "complete % | Open3D complete % | ours MiB |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < captures.size(); ++i) {
      const Capture& c = *captures[i];
      nlohmann::json row;
      row["body"] = c.name;
      row["truth_visible_points"] = c.visible.size();
      double best = 1e9;
      Result<acquisition::Scan> scan = Error(ErrorCode::kInternal, "not run");
      for (int r = 0; r < 3; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        scan = acquisition::fuseRange(c.views, options);
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        if (!scan) break;
      }
      nlohmann::json ours;
      if (scan) {
        ours = evaluate(scan->mesh, c);
        ours["seconds"] = best;
        ours["blocks"] = scan->stats.blocks;
        ours["bytes"] = scan->stats.bytes;
        ours["components_removed"] = scan->stats.componentsRemoved;
        ours["seconds_stages"] = {{"filter", scan->stats.filterSeconds},
                                  {"integrate", scan->stats.integrateSeconds},
                                  {"extract", scan->stats.extractSeconds},
                                  {"cleanup", scan->stats.cleanupSeconds}};
        sumOurs += best;
      } else {
        ours["error"] = scan.error().toString();
      }
      row["station"] = ours;
      nlohmann::json theirs;
      if (o3d.contains("bodies") && i < o3d["bodies"].size()) {
        const nlohmann::json& ob = o3d["bodies"][i];
        auto mesh = readMesh(ob.value("mesh", ""));
        if (mesh) {
          theirs = evaluate(*mesh, c);
        } else {
          theirs["error"] = mesh.error().toString();
        }
        theirs["seconds"] = ob.value("seconds", 0.0);
        theirs["seconds_integrate"] = ob.value("seconds_integrate", 0.0);
        theirs["seconds_extract"] = ob.value("seconds_extract", 0.0);
        sumTheirs += ob.value("seconds", 0.0);
      }
      row["open3d"] = theirs;
      report["bodies"].push_back(row);
      const auto num = [](const nlohmann::json& j, const char* k, double scale, int digits) {
        return j.contains(k) ? fixed(j[k].get<double>() * scale, digits) : std::string("-");
      };
      md << "| " << c.name << " | " << num(ours, "seconds", 1, 3) << " | " << num(theirs, "seconds", 1, 3)
         << " | " << num(ours, "mean_mm", 1, 2) << " | " << num(theirs, "mean_mm", 1, 2) << " | "
         << num(ours, "p95_mm", 1, 2) << " | " << num(theirs, "p95_mm", 1, 2) << " | "
         << num(ours, "completeness", 100, 1) << " | " << num(theirs, "completeness", 100, 1) << " | "
         << (ours.contains("bytes") ? fixed(ours["bytes"].get<double>() / (1024.0 * 1024.0), 0) : "-")
         << " |\n";
    }
    report["total_seconds"] = {{"station", sumOurs}, {"open3d", sumTheirs}};
    const char* out = std::getenv("STATION_FUSION_BENCH_JSON");
    const std::filesystem::path jsonPath =
        out && *out ? std::filesystem::path(out)
                    : std::filesystem::path(STATION_SOURCE_DIR) / "build" / "fusion_bench.json";
    std::filesystem::create_directories(jsonPath.parent_path());
    std::ofstream(jsonPath) << report.dump(1) << "\n";
    std::filesystem::path mdPath = jsonPath;
    mdPath.replace_extension(".md");
    std::ofstream(mdPath) << md.str();
    std::cout << md.str() << "written " << jsonPath << "\n";
    state.counters["station_s"] = sumOurs;
    state.counters["open3d_s"] = sumTheirs;
  }
}
BENCHMARK(BM_FusionQualityVsOpen3d)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_FuseRange(benchmark::State& state) {
  const auto dir = makehumanDir();
  if (!dir) {
    state.SkipWithError("shared data bodies/makehuman not found (set STATION_DATA_DIR)");
    return;
  }
  static const std::unique_ptr<Capture> capture = [&]() -> std::unique_ptr<Capture> {
    auto c = makeCapture("male_average", *dir);
    return c ? std::move(*c) : nullptr;
  }();
  if (!capture) {
    state.SkipWithError("capture failed");
    return;
  }
  for (auto _ : state) {
    auto scan = acquisition::fuseRange(capture->views, FusionOptions{});
    benchmark::DoNotOptimize(scan);
  }
}
BENCHMARK(BM_FuseRange)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace station
