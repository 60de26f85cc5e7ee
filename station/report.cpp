#include "station/report.h"

#include <algorithm>
#include <functional>
#include <sstream>
#include <system_error>

#include "core/fs.h"
#include "core/log.h"
#include "fitting/body/generic_body.h"
#include "fitting/photo/features.h"
#include "fitting/photo/photo_clone.h"
#include "station/previews.h"
#include "station/viewer.h"

namespace station {

namespace fs = std::filesystem;
using nlohmann::json;

std::string base64(std::string_view bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

json readStage(const SessionLayout& layout, const std::string& name) {
  auto text = readFile(layout.stage(name));
  if (!text) return json();
  try {
    return json::parse(*text);
  } catch (const std::exception&) {
    return json();
  }
}

std::string html(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number(const json& value, int decimals = 1) {
  if (!value.is_number()) return "–";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << value.get<double>();
  return s.str();
}

// An <img> with the PNG inlined, or nothing when the file is absent.
std::string image(const SessionLayout& layout, const std::string& relative, const std::string& alt) {
  auto bytes = readFile(layout.dir / relative);
  if (!bytes) return "";
  return "<img alt=\"" + html(alt) + "\" src=\"data:image/png;base64," + base64(*bytes) + "\">";
}

// Photos with the feature points drawn over them: preview/features_<camera>.png.
json drawFeatures(const SessionLayout& layout) {
  json out = json::array();
  auto text = readFile(layout.features());
  if (!text) return out;
  auto features = photo::featuresFromJson(*text, layout.features().string());
  if (!features) return out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(layout.photos(), ec)) {
    const std::string camera = e.path().stem().string();
    const std::string prefix = SessionLayout::kScanViewPrefix;  // a view rendered of the scan
    const bool scanView = camera.rfind(prefix, 0) == 0;
    const photo::ViewFeatures* view =
        features->find(scanView ? camera.substr(prefix.size()) : photo::canonicalViewName(camera));
    if (!view) continue;
    auto photoImage = readImage8(e.path());
    if (!photoImage) continue;
    std::vector<Eigen::Vector2d> automatic, edited;
    for (const photo::FeaturePoint& p : view->points)
      (p.source == photo::FeatureSource::kOperator ? edited : automatic).push_back(p.pixel);
    const int radius = std::max(4, photoImage->width() / 160);
    drawMarkers(*photoImage, automatic, Rgb8(230, 30, 30), radius);
    drawMarkers(*photoImage, edited, Rgb8(20, 160, 230), radius);
    const std::string name = "preview/features_" + camera + ".png";
    if (writePng(layout.dir / name, *photoImage))
      out.push_back({{"view", camera}, {"file", name}, {"points", view->points.size()}});
  }
  return out;
}

}  // namespace

namespace detail {

// The measurements; with a simulated truth ({key: {truth_m, error_mm}}), the truth's value and the error too;
// then each measurement not taken ([{key, reason}]) with its reason.
std::string measurementTableHtml(const json& measurements, const json& truth, const json& missing) {
  const bool anyMissing = missing.is_array() && !missing.empty();
  if ((!measurements.is_array() || measurements.empty()) && !anyMissing) return "<p>No measurements.</p>";
  const bool withTruth = truth.is_object() && !truth.contains("error") && !truth.empty();
  std::string t = "<table><tr><th>measurement</th><th>ISO 8559-1</th><th>value</th>" +
                  std::string(withTruth ? "<th>truth</th><th>avatar − truth</th>" : "") + "</tr>";
  for (const json& m : measurements) {
    const std::string unit = m.value("unit", "m");
    const double value = m.value("value", 0.0);
    const std::string key = m.value("key", "");
    t += "<tr><td>" + html(key) + "</td><td>" + html(m.value("iso_name", m.value("isoName", ""))) +
         "</td><td class=num>" +
         (unit == "m" ? number(value * 100, 1) + " cm" : number(value, 3) + " " + html(unit)) + "</td>";
    if (withTruth) {
      if (truth.contains(key))
        t += "<td class=num>" + number(truth[key].value("truth_m", 0.0) * 100, 1) + " cm</td><td class=num>" +
             number(truth[key].value("error_mm", 0.0), 1) + " mm</td>";
      else
        t += "<td></td><td></td>";
    }
    t += "</tr>";
  }
  if (anyMissing)
    for (const json& m : missing)
      t += "<tr><td>" + html(m.value("key", "")) + "</td><td colspan=" + (withTruth ? "4" : "2") +
           ">not measured: " + html(m.value("reason", "")) + "</td></tr>";
  return t + "</table>";
}

}  // namespace detail

namespace {

std::string qualityTable(const json& fit, const json& fuse) {
  std::string t = "<table><tr><th>figure</th><th>value</th></tr>";
  auto row = [&](const std::string& name, const std::string& value) {
    t += "<tr><td>" + html(name) + "</td><td class=num>" + value + "</td></tr>";
  };
  if (fit.contains("provenance"))
    for (auto& [k, v] : fit["provenance"].items())
      row("share of vertices from " + k, number(v.get<double>() * 100, 1) + " %");
  if (fit.contains("truth")) {
    const json& truth = fit["truth"];
    if (truth.contains("avatar_to_truth")) {
      row("avatar → truth, mean", number(truth["avatar_to_truth"]["mean_mm"], 2) + " mm");
      row("avatar → truth, p95", number(truth["avatar_to_truth"]["p95_mm"], 2) + " mm");
      row("truth → avatar, p95", number(truth["truth_to_avatar"]["p95_mm"], 2) + " mm");
    }
    if (truth.contains("truth_to_avatar_outer"))
      row("truth → avatar on its outer surface (cavities left out), p95",
          number(truth["truth_to_avatar_outer"]["p95_mm"], 2) + " mm");
    if (truth.contains("avatar_to_truth_observed") && truth.contains("avatar_to_truth_holes")) {
      const json &o = truth["avatar_to_truth_observed"], &h = truth["avatar_to_truth_holes"];
      row("avatar → truth on the scan (observed), mean / p95",
          number(o["mean_mm"], 2) + " / " + number(o["p95_mm"], 2) + " mm");
      row("avatar → truth in holes (photo shape), mean / p95",
          number(h["mean_mm"], 2) + " / " + number(h["p95_mm"], 2) + " mm");
    }
    if (truth.contains("avatar_to_truth_by_part")) {
      std::string parts;
      for (auto& [part, v] : truth["avatar_to_truth_by_part"].items())
        parts += (parts.empty() ? "" : ", ") + part + " " + number(v["p95_mm"], 1);
      row("avatar → truth p95 by body part (mm)", html(parts));
    }
    if (truth.contains("joints"))
      row("joint centres vs truth, mean", number(truth["joints"]["mean_mm"], 1) + " mm");
  }
  if (fuse.contains("truth")) {
    row("scan → truth, mean", number(fuse["truth"]["scan_to_truth"]["mean_mm"], 2) + " mm");
    row("scan → truth, p95", number(fuse["truth"]["scan_to_truth"]["p95_mm"], 2) + " mm");
    row("truth within 5 mm of the scan",
        number(fuse["truth"]["truth_to_scan"]["within_tolerance"].get<double>() * 100, 1) + " %");
  }
  return t + "</table>";
}

}  // namespace

namespace {

// The motion check: does the avatar play its motion without folding where the generic body does not?
std::string animationSection(const json& a) {
  if (!a.is_object() || !a.contains("frames_checked")) return "";
  std::string t = "<h2>Animation check</h2><p>Motion <code>" + html(a.value("motion", "")) + "</code>, " +
                  std::to_string(a["frames_checked"].get<std::size_t>()) +
                  " frames played on the avatar and " +
                  "on the generic body (linear blend skinning, as the viewers do): ";
  const std::size_t worst = a["worst_folded"].get<std::size_t>();
  if (worst == 0) return t + "no triangle folds that the generic body does not fold too.</p>";
  std::string segments;
  for (auto& [segment, n] : a["worst_frame_by_segment"].items())
    segments += (segments.empty() ? "" : ", ") + segment + " " + std::to_string(n.get<std::size_t>());
  t += std::to_string(a["frames_with_folds"].get<std::size_t>()) + " frames fold, at worst " +
       std::to_string(worst) + " triangles (frame " + std::to_string(a["worst_frame"].get<std::size_t>()) +
       ", " + number(a["worst_frame_seconds"], 2) + " s: " + html(segments) + ").";
  // Where the folds are over the whole clip: the segments with the most folded triangle-frames.
  if (a.contains("total_by_segment") && a["total_by_segment"].is_object() && !a["total_by_segment"].empty()) {
    std::vector<std::pair<std::size_t, std::string>> totals;
    for (auto& [segment, n] : a["total_by_segment"].items())
      totals.emplace_back(n.get<std::size_t>(), segment);
    std::sort(totals.begin(), totals.end(), std::greater<>());
    std::string most;
    for (std::size_t i = 0; i < totals.size() && i < 6; ++i)
      most += (most.empty() ? "" : ", ") + totals[i].second + " " + std::to_string(totals[i].first);
    t += " Over the clip " + std::to_string(a.value("total_folded", std::size_t{0})) +
         " folded triangle-frames, most in " + html(most) + ".";
  }
  return t + "</p>";
}

// measurementsJson's object {key: {iso, unit, value}} as the report's array of {key, iso_name, value, unit}.
json measurementArray(const json& measurements) {
  if (measurements.is_array()) return measurements;
  json out = json::array();
  if (!measurements.is_object()) return out;
  for (const auto& [key, m] : measurements.items())
    out.push_back({{"key", key},
                   {"iso_name", m.value("iso", "")},
                   {"value", m.value("value", 0.0)},
                   {"unit", m.value("unit", "m")}});
  return out;
}

}  // namespace

Result<json> buildReportJson(const StageContext& context, const json& files, const json& animation) {
  const SessionLayout& l = context.layout;
  const json capture = readStage(l, "capture"), fuse = readStage(l, "fuse"), fit = readStage(l, "fit");
  json stages = json::array();
  for (const auto& [name, s] :
       {std::pair<const char*, const json&>{"capture", capture}, {"fuse", fuse}, {"fit", fit}}) {
    if (!s.is_null())
      stages.push_back({{"stage", name},
                        {"seconds", s.value("seconds", 0.0)},
                        {"peak_rss_bytes", s.value("peak_rss_bytes", 0)}});
  }
  json warnings = json::array();
  for (const json* s : {&capture, &fuse, &fit})
    if (s->contains("warnings"))
      for (const json& w : (*s)["warnings"])
        warnings.push_back(w);
  // Sessions fitted before the fit stage kept its warnings (photo-cloning's among them) had only these.
  if (!fit.contains("warnings") && fit.contains("photo") && fit["photo"].contains("warnings"))
    for (const json& w : fit["photo"]["warnings"])
      warnings.push_back(w);
  if (animation.is_object() && animation.contains("warning"))
    warnings.push_back("export: " + animation["warning"].get<std::string>());
  return json{
      {"schema", kReportSchema},
      {"versions",
       {{"station", STATION_VERSION},
        {"generic_body", body::kGenericBodyVersion},
        {"config", l.config().filename().string()}}},
      {"session", {{"id", context.sessionId}, {"label", context.config.config.getString("session.label")}}},
      {"devices", capture.value("devices", json::array())},
      {"capture",
       {{"working_range_heads", capture.value("working_range_heads", 0)},
        {"working_cameras", capture.value("working_cameras", 0)}}},
      {"scan", fuse},
      {"fit", fit},
      {"measurements", measurementArray(fit.value("measurements", json()))},
      {"stages", stages},
      {"animation", animation},
      {"warnings", warnings},
      {"files", files}};
}

Status writeReport(const StageContext& context, const exporter::AvatarExport& avatar, const json& filesIn,
                   const json& animation) {
  const SessionLayout& l = context.layout;
  json files = filesIn;
  files["features_overlays"] = drawFeatures(l);
  STATION_ASSIGN_OR_RETURN(json report, buildReportJson(context, files, animation));
  STATION_TRY(writeFileAtomic(l.report(), report.dump(2) + "\n"));
  if (!context.config.config.getBool("report.html")) return {};

  std::string page =
      "<!DOCTYPE html><html lang=en><head><meta charset=utf-8><title>Session " + html(context.sessionId) +
      "</title><style>body{font:15px/1.4 system-ui,sans-serif;margin:24px;color:#222;max-width:1400px}"
      "h1{font-size:22px}h2{font-size:18px;margin-top:28px;border-bottom:1px solid #ddd}"
      "img{max-width:100%;border:1px solid #ddd;margin:4px 0}table{border-collapse:collapse}"
      "td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}td.num{text-align:right}"
      ".warn{background:#fff4d6;padding:8px;border-left:4px solid #e0a800}"
      "x3d-canvas{width:480px;height:640px;display:block;border:1px solid #ccc}</style></head><body>";
  page += "<h1>Booth session " + html(context.sessionId) +
          "</h1><p>Visitor: " + html(report["session"]["label"].get<std::string>()) +
          " · station " STATION_VERSION " · generic body v" + std::to_string(body::kGenericBodyVersion) +
          "</p>";
  if (!report["warnings"].empty()) {
    page += "<div class=warn><b>Warnings</b><ul>";
    for (const json& w : report["warnings"])
      page += "<li>" + html(w.get<std::string>()) + "</li>";
    page += "</ul></div>";
  }
  page +=
      "<h2>Avatar (textured, capture pose)</h2>" + image(l, "preview/avatar.png", "avatar front side back");
  page += "<h2>Scan, photo-cloned body, provenance</h2>" + image(l, "preview/scan.png", "fused scan") +
          image(l, "preview/photo_clone.png", "photo-cloned body") +
          image(l, "preview/provenance.png",
                "provenance: green scan, yellow blended, blue photo, magenta feature");
  page +=
      "<p>Provenance colours: green = scan, yellow = blended, blue = photo, magenta = feature region.</p>";
  page += "<h2>Scan-to-avatar distance</h2>" + image(l, "preview/error.png", "distance heat map") + "<br>" +
          image(l, "preview/error_legend.png", "legend") + "<br>0 mm … 10 mm and more (grey: no scan)";
  page +=
      "<h2>Feature points on the photos</h2><p>Red: found automatically; blue: placed by the operator "
      "(edit body/features.json and run <code>station fit " +
      html(context.sessionId) + "</code>).</p>";
  for (const json& f : files["features_overlays"])
    page += image(l, f["file"].get<std::string>(), f["view"].get<std::string>());
  if (files.contains("beside_photos") && !files["beside_photos"].empty()) {
    page += "<h2>Photos beside the avatar seen by the same camera</h2>";
    for (const json& f : files["beside_photos"])
      page += image(l, f["file"].get<std::string>(), f["view"].get<std::string>());
  }
  const json* truthMeasurements = nullptr;
  if (report.contains("fit") && report["fit"].contains("truth") &&
      report["fit"]["truth"].contains("measurements"))
    truthMeasurements = &report["fit"]["truth"]["measurements"];
  page += "<h2>Measurements</h2>" +
          detail::measurementTableHtml(
              report["measurements"], truthMeasurements ? *truthMeasurements : json(),
              report.contains("fit") ? report["fit"].value("measurements_missing", json()) : json());
  page += "<h2>Fit quality</h2>" + qualityTable(report["fit"], report["scan"]);
  page += animationSection(report["animation"]);
  page +=
      "<h2>Devices</h2><table><tr><th>id</th><th>kind</th><th>frames</th><th>retries</th><th>state</th></tr>";
  for (const json& d : report["devices"])
    page += "<tr><td>" + html(d.value("id", "")) + "</td><td>" + html(d.value("kind", "")) +
            "</td><td class=num>" + std::to_string(d.value("frames", 0)) + "</td><td class=num>" +
            std::to_string(d.value("retries", 0)) + "</td><td>" +
            (d.value("failed", false) ? "failed: " + html(d.value("error", "")) : std::string("ok")) +
            "</td></tr>";
  page += "</table><h2>Stages</h2><table><tr><th>stage</th><th>seconds</th><th>peak memory</th></tr>";
  for (const json& s : report["stages"])
    page += "<tr><td>" + html(s["stage"].get<std::string>()) + "</td><td class=num>" +
            number(s["seconds"], 2) + "</td><td class=num>" +
            std::to_string(s["peak_rss_bytes"].get<std::int64_t>() >> 20) + " MiB</td></tr>";
  page += "</table><h2>3D viewer</h2>";
  auto viewer = embeddedViewer(avatar, l.texture());
  if (viewer) {
    page += *viewer;
  } else {
    page += "<p>" + html(viewer.error().message()) + "</p>";
    context.warn("export", viewer.error().message());
  }
  page += "</body></html>\n";
  STATION_TRY(writeFileAtomic(l.reportHtml(), page));
  if (!viewer) return {};
  return writeFileAtomic(l.dir / "viewer.html", standaloneViewerPage(*viewer));
}

}  // namespace station
