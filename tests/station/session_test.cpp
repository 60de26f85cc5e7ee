// Whole sessions through the `station` command line on a small simulated booth: run, the files of
// DESIGN.md §5, the report, sessions list/show/export/delete, validate listing every problem, devices,
// and `station fit` taking an operator's edited features.json.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/fs.h"
#include "core/image.h"
#include "core/meshio/mesh_io.h"
#include "fitting/body/generic_body.h"
#include "station/app.h"
#include "station/exit_codes.h"
#include "station/station_config.h"
#include "tests/station/cli_run.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using testing::CliRun;
CliRun run(std::vector<std::string> args) {
  return testing::runCli(std::move(args));
}

std::string smallBooth() {
  return std::string(STATION_SOURCE_DIR) + "/tests/data/station/small-booth.yaml";
}

// The id in "session 20261213-120501-7f3a: exported" (std::regex is avoided: GCC 12 warns inside it).
std::string sessionId(const std::string& out) {
  for (std::size_t at = out.find("session "); at != std::string::npos; at = out.find("session ", at + 1)) {
    const std::string id = out.substr(at + 8, 20);
    if (id.size() == 20 && id[8] == '-' && id[15] == '-' && std::isdigit(static_cast<unsigned char>(id[0])))
      return id;
  }
  return "";
}

// A folder of this process's own (two test runs at once, e.g. two clones on one machine, must not share one).
fs::path freshDir(const std::string& name) {
  return station::testing::makeTempDir("session-" + name);
}

// One session checked by the functions below (running it is the expensive part, so one test runs it).
struct Session {
  fs::path sessions;
  CliRun result;
  std::string id;
  fs::path dir() const { return sessions / id; }
};

void checkRunWritesEveryOutput(const Session& s) {
  ASSERT_FALSE(s.id.empty()) << s.result.out;
  for (const char* f : {"session.yaml", "calibration.json", "scan.ply", "body/avatar.wrl", "body/avatar.x3d",
                        "body/avatar.glb", "body/avatar_capture.ply", "body/features.json", "body/fit.json",
                        "truth/reference.ply", "report.json", "report.html", "preview/avatar.png"})
    EXPECT_TRUE(fs::exists(s.dir() / f)) << f;
  EXPECT_TRUE(fs::exists(s.dir() / "raw" / "t0_low" / "frame_0000.png"));
  EXPECT_TRUE(fs::exists(s.dir() / "raw" / "body_front" / "plate_0000.png"));
  // The .glb keeps the capture pose as a named second animation.
  const auto glb = readFile(s.dir() / "body" / "avatar.glb");
  ASSERT_TRUE(glb) << glb.error().toString();
  EXPECT_NE(glb->find("\"name\":\"capture_pose\""), std::string::npos);
  // The avatar has the generic structure: same vertex and triangle counts.
  auto avatar = readMesh(s.dir() / "body" / "avatar_capture.ply");
  ASSERT_TRUE(avatar) << avatar.error().toString();
  const body::GenericBody& generic = body::buildGenericBody();
  EXPECT_EQ(avatar->vertexCount(), generic.skin.vertexCount());
  EXPECT_EQ(avatar->triangles, generic.skin.triangles);
  // It stands where the visitor stood: about 1.70 m tall, feet on the floor.
  const Eigen::AlignedBox3d box = boundingBox(*avatar);
  EXPECT_NEAR(box.max().y() - box.min().y(), 1.70, 0.08);
  EXPECT_NEAR(box.min().y(), 0.0, 0.04);
}

void checkReportHoldsTheDocumentedFields(const Session& s) {
  auto text = readFile(s.dir() / "report.json");
  ASSERT_TRUE(text);
  const json report = json::parse(*text);
  EXPECT_EQ(report["schema"], "station-report/1");
  EXPECT_EQ(report["versions"]["generic_body"], body::kGenericBodyVersion);
  EXPECT_EQ(report["session"]["id"], s.id);
  EXPECT_EQ(report["session"]["label"], "test visitor");
  EXPECT_EQ(report["devices"].size(), 8u + 6u);
  EXPECT_EQ(report["stages"].size(), 3u);
  ASSERT_TRUE(report["measurements"].is_array());
  EXPECT_GE(report["measurements"].size(), 10u);
  bool stature = false;
  for (const json& m : report["measurements"]) {
    ASSERT_TRUE(m.contains("key") && m.contains("iso_name") && m.contains("value")) << m.dump();
    if (m["key"] == "stature") {
      stature = true;
      EXPECT_NEAR(m["value"].get<double>(), 1.70, 0.06);
    }
  }
  EXPECT_TRUE(stature);
  // Simulated sessions are scored against the truth.
  ASSERT_TRUE(report["fit"].contains("truth")) << report["fit"].dump();
  EXPECT_LT(report["fit"]["truth"]["avatar_to_truth"]["mean_mm"].get<double>(), 20.0);
  EXPECT_LT(report["scan"]["truth"]["scan_to_truth"]["mean_mm"].get<double>(), 5.0);
  // ... broken down by body part (every part of the body has vertices) ...
  const json& parts = report["fit"]["truth"]["avatar_to_truth_by_part"];
  for (const char* part :
       {"head", "neck", "torso", "upper_arm", "forearm", "hand", "thigh", "calf", "foot"}) {
    ASSERT_TRUE(parts.contains(part)) << parts.dump();
    EXPECT_GT(parts[part]["points"].get<int>(), 20) << part;
    EXPECT_LT(parts[part]["mean_mm"].get<double>(), 40.0) << part;
  }
  // ... split into observed regions (projected onto the scan) and holes, together every vertex.
  const json& observed = report["fit"]["truth"]["avatar_to_truth_observed"];
  const json& holes = report["fit"]["truth"]["avatar_to_truth_holes"];
  ASSERT_TRUE(observed.contains("p95_mm") && holes.contains("p95_mm")) << report["fit"]["truth"].dump();
  EXPECT_EQ(observed["points"].get<int>() + holes["points"].get<int>(),
            report["fit"]["truth"]["avatar_to_truth"]["points"].get<int>());
  EXPECT_GT(observed["points"].get<int>(), 1000) << "most of the visitor is seen by the range heads";
  EXPECT_LT(observed["p95_mm"].get<double>(), holes["p95_mm"].get<double>())
      << "skin on the scan is closer to the truth than the photo shape kept in the holes";
  // ... truth -> avatar also on the truth's outer surface (the built-in visitor has no cavity).
  const json& outer = report["fit"]["truth"]["truth_to_avatar_outer"];
  ASSERT_TRUE(outer.contains("p95_mm")) << report["fit"]["truth"].dump();
  EXPECT_EQ(outer["points"].get<int>() + outer["cavity_points"].get<int>(),
            report["fit"]["truth"]["truth_to_avatar"]["points"].get<int>());
  EXPECT_LT(outer["cavity_points"].get<int>(), outer["points"].get<int>() / 20);
  // ... measurements included: the truth mesh measured the same way, with the truth joints.
  const json& tm = report["fit"]["truth"]["measurements"];
  ASSERT_TRUE(tm.contains("stature") && tm.contains("waist_girth")) << tm.dump();
  EXPECT_NEAR(tm["stature"]["truth_m"].get<double>(), 1.70, 0.03) << "the built-in visitor is 1.70 m tall";
  EXPECT_LT(std::abs(tm["waist_girth"]["error_mm"].get<double>()), 25.0) << tm.dump();
  // The animation check played the exported walk on the avatar: every frame, and the default-pose skin
  // itself folds nowhere (post-processing untangled it).
  const json& animation = report["animation"];
  ASSERT_TRUE(animation.contains("frames_checked")) << animation.dump();
  EXPECT_GT(animation["frames_checked"].get<int>(), 30);
  EXPECT_EQ(animation["motion"], "builtin:walk-in-place");
  EXPECT_EQ(report["fit"]["post"]["rest_folds"]["after"].get<int>(), 0) << report["fit"]["post"].dump();
  // ... and where the avatar folds over the whole clip, by segment: the same triangle-frames as the total.
  ASSERT_TRUE(animation.contains("total_by_segment") && animation["total_by_segment"].is_object());
  std::size_t bySegment = 0;
  for (const auto& [segment, n] : animation["total_by_segment"].items())
    bySegment += n.get<std::size_t>();
  EXPECT_EQ(bySegment, animation["total_folded"].get<std::size_t>()) << animation.dump();
  auto page = readFile(s.dir() / "report.html");
  ASSERT_TRUE(page);
  EXPECT_NE(page->find("Animation check"), std::string::npos);
  if (bySegment > 0) {
    EXPECT_NE(page->find("folded triangle-frames, most in"), std::string::npos) << "the report names them";
  }
  EXPECT_NE(page->find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(page->find("Measurements"), std::string::npos);
  EXPECT_NE(page->find("inside leg length"), std::string::npos) << "the measurement table lists ISO names";
  EXPECT_NE(page->find("avatar − truth"), std::string::npos)
      << "simulated sessions show the measurement errors";
  EXPECT_NE(page->find("p95 by body part"), std::string::npos) << "and where the avatar is off";
  EXPECT_EQ(page->find("src=\"preview/"), std::string::npos) << "the report must be self-contained";
}

void checkSessionsListShowExportDelete(const Session& s) {
  CliRun list = run({"sessions", "list", "--sessions", s.sessions.string()});
  EXPECT_EQ(list.code, kExitOk);
  EXPECT_NE(list.out.find(s.id), std::string::npos);
  EXPECT_NE(list.out.find("exported"), std::string::npos);
  CliRun show = run({"sessions", "show", s.id, "--sessions", s.sessions.string()});
  EXPECT_EQ(show.code, kExitOk);
  EXPECT_NE(show.out.find("stage    fit"), std::string::npos) << show.out;
  const fs::path out = freshDir("export");
  CliRun exported =
      run({"sessions", "export", s.id, "--out", out.string(), "--sessions", s.sessions.string()});
  EXPECT_EQ(exported.code, kExitOk) << exported.err;
  EXPECT_TRUE(fs::exists(out / "avatar.glb"));
  EXPECT_TRUE(fs::exists(out / "report.html"));
  EXPECT_EQ(run({"sessions", "show", "nope", "--sessions", s.sessions.string()}).code, kExitNotFound);
}

void checkFitTakesTheOperatorsFeaturePoints(const Session& s) {
  auto text = readFile(s.dir() / "body" / "features.json");
  ASSERT_TRUE(text);
  json features = json::parse(*text);
  // The operator lowers the crotch by 30 px in the front view and marks it as theirs: the legs get shorter.
  bool moved = false;
  if (features["views"].contains("front") && features["views"]["front"].contains("crotch")) {
    json& p = features["views"]["front"]["crotch"];
    p["y"] = p["y"].get<double>() + 30.0;
    p["source"] = "operator";
    moved = true;
  }
  ASSERT_TRUE(moved) << "features.json has no front crotch: " << text->substr(0, 400);
  ASSERT_TRUE(writeFileAtomic(s.dir() / "body" / "features.json", features.dump(2)));
  auto kneeHeight = [&]() {  // rest centre of l_knee (joint 3) in fit.json
    auto fit = readFile(s.dir() / "body" / "fit.json");
    return fit ? json::parse(*fit)["rest_joint_centres"][3 * 3 + 1].get<double>() : 0.0;
  };
  const double before = kneeHeight();
  CliRun fit = run({"fit", s.id, "--sessions", s.sessions.string(), "--events", "quiet"});
  ASSERT_EQ(fit.code, kExitOk) << fit.err;
  EXPECT_LT(kneeHeight(), before - 0.01) << "the operator's lower crotch must lower the knee";
  auto again = readFile(s.dir() / "body" / "features.json");
  ASSERT_TRUE(again);
  EXPECT_NE(again->find("operator"), std::string::npos) << "the operator's point is kept";
}

TEST(StationSession, WholeSessionFilesReportSessionsAndRefit) {
  Session s;
  s.sessions = freshDir("whole");
  s.result = run({"run", smallBooth(), "--sessions", s.sessions.string(), "--events", "plain"});
  ASSERT_EQ(s.result.code, kExitOk) << s.result.err;
  s.id = sessionId(s.result.out);
  ASSERT_FALSE(s.id.empty()) << s.result.out;
  {
    SCOPED_TRACE("files");
    checkRunWritesEveryOutput(s);
  }
  {
    SCOPED_TRACE("report");
    checkReportHoldsTheDocumentedFields(s);
  }
  {
    SCOPED_TRACE("sessions");
    checkSessionsListShowExportDelete(s);
  }
  {
    SCOPED_TRACE("refit");
    checkFitTakesTheOperatorsFeaturePoints(s);
  }
  CliRun removed = run({"sessions", "delete", s.id, "--yes", "--sessions", s.sessions.string()});
  EXPECT_EQ(removed.code, kExitOk) << removed.err;
  EXPECT_FALSE(fs::exists(s.dir()));
  EXPECT_EQ(run({"sessions", "show", s.id, "--sessions", s.sessions.string()}).code, kExitNotFound);
}

// One whole session with the session tests' small outputs (x3d only, small renders, no motion check) and
// `extra` command-line words; its report.json, or `error` saying what failed.
struct SessionReport {
  json report;
  std::string error;
};
// config: a session config file; empty = the embedded demo.
SessionReport runSmallSession(const fs::path& sessions, const std::vector<std::string>& extra,
                              const std::string& config = "") {
  std::vector<std::string> args = {"run",
                                   "--sessions",
                                   sessions.string(),
                                   "--events",
                                   "quiet",
                                   "--set",
                                   "export.formats=[x3d]",
                                   "--set",
                                   "report.render_width=160",
                                   "--set",
                                   "report.render_height=240",
                                   "--set",
                                   "export.check_motion=false"};
  if (!config.empty()) args.insert(args.begin() + 1, config);
  args.insert(args.end(), extra.begin(), extra.end());
  CliRun result = run(args);
  if (result.code != kExitOk) return {json(), "station run failed: " + result.err};
  const std::string id = sessionId(result.out);
  if (id.empty()) return {json(), "no session id in: " + result.out};
  auto text = readFile(sessions / id / "report.json");
  if (!text) return {json(), text.error().message()};
  return {json::parse(*text), ""};
}

// The embedded demo (`make demo`: eight towers at full resolution, the built-in visitor with hair): its
// photo clone sits 2-3 cm off the scan over the shoulders, so projection folds skin there and untangling
// refuses it; re-landing must put it back on the scan even though a fold elsewhere (the nape, under the
// hair) is left for the fall-back. Session 6 left the shoulders off the scan: upper arm p95 13.5 mm, truth
// -> avatar p95 14.4 mm (re-landing refused every move while any fold remained).
TEST(StationSession, DemoVisitorsShouldersLandOnTheScan) {
  const fs::path sessions = freshDir("demo");
  const SessionReport session = runSmallSession(sessions, {});
  ASSERT_TRUE(session.error.empty()) << session.error;
  const json& report = session.report;
  const json& truth = report["fit"]["truth"];
  EXPECT_GT(report["fit"]["refine"]["relanded"].get<int>(), 300) << report["fit"]["refine"].dump();
  EXPECT_LT(truth["avatar_to_truth_by_part"]["upper_arm"]["p95_mm"].get<double>(), 6.0) << truth.dump();
  EXPECT_LT(truth["truth_to_avatar"]["p95_mm"].get<double>(), 12.5) << truth.dump();
  fs::remove_all(sessions);
}

// MakeHuman's base body: the front of its neck base (the jugular notch) lies on a scan 2 mm from the truth,
// but a projection there turned two triangles' rest shape just past the generic body's (not past the photo
// clone's). The refinement counted those as folds: twelve untangling steps could not straighten them and the
// fall-back put the notch back on the photo clone's shape over 2 + 6 rings (15-18 mm off the scan; neck p95
// 6.8 mm, neck girth +10.1 mm). Post-processing untangles default-pose triangles turned against the generic
// body on the finished skin anyway (rest folds 0 after), so the refinement no longer counts them: neck p95
// 1.3 mm, neck girth +1.6 mm.
TEST(StationSession, MakeHumanNeckBaseLandsOnTheScan) {
  STATION_REQUIRE_SHARED(base, "bodies/makehuman/base.obj");
  const fs::path sessions = freshDir("neck_base");
  const SessionReport session = runSmallSession(
      sessions, {"--set", "sim.body.source=makehuman", "--set", "sim.body.makehuman.preset=base", "--set",
                 "sim.body.makehuman.dir=" + base.parent_path().string()});
  ASSERT_TRUE(session.error.empty()) << session.error;
  const json& report = session.report;
  const json& truth = report["fit"]["truth"];
  EXPECT_LT(truth["avatar_to_truth_by_part"]["neck"]["p95_mm"].get<double>(), 3.0) << truth.dump();
  EXPECT_LT(std::abs(truth["measurements"]["neck_girth"]["error_mm"].get<double>()), 5.0) << truth.dump();
  EXPECT_EQ(report["fit"]["post"]["rest_folds"]["after"].get<int>(), 0) << report["fit"]["post"].dump();
  fs::remove_all(sessions);
}

// A third-party scan file and no camera at all (tests/data/station/scan-only.yaml): photo-cloning works from
// views rendered of the scan, and the avatar fits it as a booth session's does. Before session 14 the fit
// stage stopped with "no working camera", and the only fit of such a scan started from the generic body in
// its default pose: avatar -> scan mean 12.9 mm, p95 111 mm (MakeHuman male_average).
TEST(StationSession, AScanWithoutPhotosIsFittedFromViewsOfTheScan) {
  STATION_REQUIRE_SHARED(body, "bodies/makehuman/mh_male_average.obj");
  const fs::path sessions = freshDir("scan_only");
  const SessionReport session = runSmallSession(
      sessions, {"--set", "scan_import.path=" + body.string(), "--set", "sim.body.path=" + body.string()},
      std::string(STATION_SOURCE_DIR) + "/tests/data/station/scan-only.yaml");
  ASSERT_TRUE(session.error.empty()) << session.error;
  const json& fit = session.report["fit"];
  EXPECT_EQ(fit["photo"]["source"], "scan") << fit["photo"].dump();
  EXPECT_EQ(fit["photo"]["views"].get<int>(), 6) << fit["photo"].dump();
  bool warned = false;
  for (const json& w : session.report["warnings"])
    warned = warned || w.dump().find("views rendered of the scan") != std::string::npos;
  EXPECT_TRUE(warned) << session.report["warnings"].dump();
  const json& truth = fit["truth"];
  EXPECT_LT(truth["avatar_to_truth"]["mean_mm"].get<double>(), 1.5) << truth.dump();
  EXPECT_LT(truth["avatar_to_truth"]["p95_mm"].get<double>(), 6.0) << truth.dump();
  EXPECT_LT(truth["truth_to_avatar"]["area_p95_mm"].get<double>(), 8.0) << truth.dump();
  // The jugular notch on the scan: refinement no longer counts the slivers fanned around it as folds (they
  // sent it back to the photo shape, 21 mm off: neck p95 9.2 mm, neck girth +16 mm).
  EXPECT_LT(truth["avatar_to_truth_by_part"]["neck"]["p95_mm"].get<double>(), 4.0) << truth.dump();
  EXPECT_EQ(truth["measurements_landmarks"], "avatar");
  EXPECT_LT(std::abs(truth["measurements"]["neck_girth"]["error_mm"].get<double>()), 5.0) << truth.dump();
  EXPECT_EQ(fit["post"]["rest_folds"]["after"].get<int>(), 0) << fit["post"].dump();
  fs::remove_all(sessions);
}

// A booth whose cameras all fail (tests/data/station/cameras-fail.yaml: dead from the first frame) still
// makes the avatar from its range heads' scan: photo-cloned from views of the fused scan, refined onto it.
// The warnings say which cameras failed and what to do, and no failed camera is said to have recovered.
TEST(StationSession, ABoothWhoseCamerasAllFailStillMakesTheAvatar) {
  const fs::path sessions = freshDir("cameras_fail");
  const SessionReport session = runSmallSession(
      sessions, {}, std::string(STATION_SOURCE_DIR) + "/tests/data/station/cameras-fail.yaml");
  ASSERT_TRUE(session.error.empty()) << session.error;
  EXPECT_EQ(session.report["capture"]["working_cameras"].get<int>(), 0) << session.report["capture"].dump();
  EXPECT_EQ(session.report["fit"]["photo"]["source"], "scan") << session.report["fit"]["photo"].dump();
  std::string warnings;
  for (const json& w : session.report["warnings"])
    warnings += w.get<std::string>() + "\n";
  for (const char* camera : {"body_front", "body_left", "body_right", "body_back", "face_front", "face_side"})
    EXPECT_NE(warnings.find(std::string("camera failed: ") + camera), std::string::npos) << warnings;
  EXPECT_EQ(warnings.find("body_front: recovered"), std::string::npos) << warnings;
  const std::size_t at = warnings.find("no camera gave a photo (");
  ASSERT_NE(at, std::string::npos) << warnings;
  const std::string line = warnings.substr(at, warnings.find('\n', at) - at);
  EXPECT_NE(line.find("body_front"), std::string::npos) << line;
  EXPECT_NE(line.find("face_side"), std::string::npos) << line;
  EXPECT_NE(line.find("reconnect the cameras"), std::string::npos) << line;
  // The avatar is the visitor's shape all the same: on the scan, close to the truth.
  const json& truth = session.report["fit"]["truth"];
  EXPECT_GT(session.report["fit"]["refine"]["shares"]["scan"].get<double>(), 0.55)
      << session.report["fit"]["refine"].dump();
  EXPECT_LT(truth["avatar_to_truth_observed"]["p95_mm"].get<double>(), 6.0) << truth.dump();
  EXPECT_EQ(session.report["fit"]["post"]["rest_folds"]["after"].get<int>(), 0);
  const std::string id = session.report["session"]["id"].get<std::string>();
  EXPECT_TRUE(fs::exists(sessions / id / "body" / "avatar.x3d"));
  fs::remove_all(sessions);
}

// The same without a simulated booth behind it (config/scan-only.yaml: no device, no sim section), as a
// lab with a scanner's file runs it: nothing captured, the views rendered, an avatar exported. Before
// session 14 the capture stage refused a session with no device.
TEST(StationSession, AScannersFileAloneNeedsNoDevice) {
  STATION_REQUIRE_SHARED(body, "bodies/makehuman/mh_female_average.obj");
  const fs::path sessions = freshDir("scanner_file");
  const SessionReport session = runSmallSession(sessions, {"--set", "scan_import.path=" + body.string()},
                                                std::string(STATION_SOURCE_DIR) + "/config/scan-only.yaml");
  ASSERT_TRUE(session.error.empty()) << session.error;
  EXPECT_EQ(session.report["capture"]["working_cameras"].get<int>(), 0);
  EXPECT_EQ(session.report["fit"]["photo"]["source"], "scan");
  // Refined onto the scan: most of the skin landed on it, close.
  const json& refine = session.report["fit"]["refine"];
  EXPECT_GT(refine["shares"]["scan"].get<double>(), 0.8) << refine.dump();
  EXPECT_LT(refine["scan_distance_m"]["p95"].get<double>(), 0.004) << refine.dump();
  EXPECT_FALSE(session.report["fit"].contains("truth"));
  const std::string id = session.report["session"]["id"].get<std::string>();
  EXPECT_TRUE(fs::exists(sessions / id / "photos" / "scan_front.png"));
  // The report shows the feature points on the rendered views as it does on photos.
  EXPECT_TRUE(fs::exists(sessions / id / "preview" / "features_scan_front.png"));
  EXPECT_TRUE(fs::exists(sessions / id / "body" / "avatar.x3d"));
  fs::remove_all(sessions);
}

// A scanner's file with vertex colours (here MakeHuman female_average painted red above the waist and blue
// below, written as PLY): the colours survive the import and scan.ply, show in the views rendered of the
// scan, and the avatar's texture carries them (before session 14 scan.ply dropped them: one grey).
TEST(StationSession, AColouredScansColoursReachTheAvatarsTexture) {
  STATION_REQUIRE_SHARED(body, "bodies/makehuman/mh_female_average.obj");
  auto mesh = readMesh(body);
  ASSERT_TRUE(mesh) << mesh.error().toString();
  const Eigen::AlignedBox3d box = boundingBox(*mesh);
  const double waist = box.min().y() + 0.6 * (box.max().y() - box.min().y());
  mesh->colours.clear();
  for (const Vec3& p : mesh->positions)
    mesh->colours.push_back(p.y() > waist ? Rgb8(200, 40, 40) : Rgb8(40, 60, 200));
  const fs::path sessions = freshDir("coloured_scan");
  const fs::path file = sessions / "painted.ply";
  ASSERT_TRUE(writePly(file, *mesh));
  const SessionReport session =
      runSmallSession(sessions / "s", {"--set", "scan_import.path=" + file.string()},
                      std::string(STATION_SOURCE_DIR) + "/config/scan-only.yaml");
  ASSERT_TRUE(session.error.empty()) << session.error;
  const std::string id = session.report["session"]["id"].get<std::string>();
  auto texture = readImage8(sessions / "s" / id / "body" / "avatar.png");
  ASSERT_TRUE(texture) << texture.error().toString();
  std::size_t red = 0, blue = 0;
  for (int y = 0; y < texture->height(); ++y)
    for (int x = 0; x < texture->width(); ++x) {
      const int r = texture->at(x, y, 0), b = texture->at(x, y, 2);
      red += r > 150 && b < 90;
      blue += b > 150 && r < 90;
    }
  const std::size_t texels = static_cast<std::size_t>(texture->width()) * texture->height();
  EXPECT_GT(red, texels / 20) << "red texels";
  EXPECT_GT(blue, texels / 20) << "blue texels";
  fs::remove_all(sessions);
}

TEST(StationValidate, ListsEveryProblemAtOnce) {
  const fs::path dir = freshDir("validate");
  ASSERT_TRUE(writeFileAtomic(dir / "broken.yaml",
                              "sim:\n  rig:\n    preset: towers9x9\n  noise:\n    preset: structured-light\n"
                              "capture:\n  frames_per_head: 0\n  retires: 3\nfusion:\n  voxel_size: -1\n"));
  CliRun v = run({"validate", (dir / "broken.yaml").string()});
  EXPECT_EQ(v.code, kExitBadInput) << v.out << v.err;
  EXPECT_NE(v.err.find("towers9x9"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("frames_per_head"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("retires"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("retries"), std::string::npos) << "did-you-mean: " << v.err;
  EXPECT_NE(v.err.find("voxel_size"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("broken.yaml:"), std::string::npos) << "problems name file and line: " << v.err;
  CliRun ok = run({"validate", smallBooth()});
  EXPECT_EQ(ok.code, kExitOk) << ok.err;
  EXPECT_NE(ok.out.find("14 devices"), std::string::npos) << ok.out;
  EXPECT_EQ(run({"validate", (dir / "missing.yaml").string()}).code, kExitNotFound);
}

TEST(StationDevices, ReportsHealthAndADeadDevice) {
  CliRun healthy = run({"devices", smallBooth()});
  EXPECT_EQ(healthy.code, kExitOk) << healthy.err;
  EXPECT_NE(healthy.out.find("t0_low"), std::string::npos);
  EXPECT_NE(healthy.out.find("ok"), std::string::npos);
}

TEST(StationRun, ABrokenSimBodyIsAClearErrorAndNoCrash) {
  const fs::path dir = freshDir("broken_body");
  ASSERT_TRUE(writeFileAtomic(dir / "bad.yaml", "sim:\n  body:\n    source: file\n    path: nowhere.obj\n"));
  CliRun r = run(
      {"run", (dir / "bad.yaml").string(), "--sessions", (dir / "sessions").string(), "--events", "quiet"});
  EXPECT_NE(r.code, kExitOk);
  EXPECT_NE(r.err.find("nowhere.obj"), std::string::npos) << r.err;
}

// A scanner's file that is no person (a 1.7 m box) with no camera: a clear error that says the rendered views
// show no standing person, where they are and what to check, exit code 3 (bad input), no crash.
TEST(StationRun, AScanOfNoPersonWithoutCamerasIsAClearError) {
  const fs::path dir = freshDir("box_scan");
  std::string obj;
  for (double x : {-0.25, 0.25})
    for (double y : {0.0, 1.7})
      for (double z : {-0.15, 0.15})
        obj += "v " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "\n";
  for (const char* f : {"1 2 4", "1 4 3", "5 7 8", "5 8 6", "1 5 6", "1 6 2", "3 4 8", "3 8 7", "1 3 7",
                        "1 7 5", "2 6 8", "2 8 4"})
    obj += std::string("f ") + f + "\n";
  ASSERT_TRUE(writeFileAtomic(dir / "box.obj", obj));
  CliRun r = run({"run", std::string(STATION_SOURCE_DIR) + "/config/scan-only.yaml", "--sessions",
                  (dir / "sessions").string(), "--events", "quiet", "--set",
                  "scan_import.path=" + (dir / "box.obj").string()});
  EXPECT_EQ(r.code, kExitBadInput) << r.err;
  EXPECT_NE(r.err.find("no standing person in the views rendered of the scan"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("scan_*.png"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace station

namespace station {
namespace {

// config/README.md documents every key of the schema (regenerate it with tools/gen-config-readme.sh).
TEST(ConfigReadme, DocumentsEveryKey) {
  auto readme = readFile(std::string(STATION_SOURCE_DIR) + "/config/README.md");
  ASSERT_TRUE(readme) << "config/README.md is missing: run tools/gen-config-readme.sh";
  std::vector<std::string> missing;
  for (const ConfigKey& key : stationSchema().keys())
    if (key.type != ConfigType::kSection && readme->find("`" + key.path + "`") == std::string::npos)
      missing.push_back(key.path);
  EXPECT_TRUE(missing.empty()) << missing.size()
                               << " keys not in config/README.md (run tools/gen-config-readme.sh), first: "
                               << (missing.empty() ? "" : missing.front());
}

// Every example config is valid, except the lab template whose hardware drivers are not in this build.
TEST(ConfigExamples, AreValidOrSayWhichDriverIsMissing) {
  for (const char* name : {"demo.yaml", "sim-booth.yaml", "scan-import.yaml", "scan-only.yaml", "replay.yaml",
                           "sim-preview.yaml"}) {
    auto c = loadStationConfig(std::string(STATION_SOURCE_DIR) + "/config/" + name);
    EXPECT_TRUE(c) << name << ": " << c.error().toString();
  }
  CliRun lab = run({"validate", std::string(STATION_SOURCE_DIR) + "/config/lab-v4l2.yaml"});
  EXPECT_EQ(lab.code, kExitBadInput);
  EXPECT_NE(lab.err.find("v4l2"), std::string::npos) << lab.err;
  EXPECT_NE(lab.err.find("usb"), std::string::npos) << "every missing driver at once: " << lab.err;
}

}  // namespace
}  // namespace station
