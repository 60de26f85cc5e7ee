#pragma once
// The session report: report.json (documented schema, docs/report-schema.md) gathered from the stage
// summaries, and report.html, self-contained (renders and photos inlined, an embedded X_ITE viewer that
// plays the avatar's motion when X_ITE was bundled at build time).

#include <nlohmann/json.hpp>

#include "core/result.h"
#include "fitting/export/export.h"
#include "station/pipeline.h"

namespace station {

inline constexpr const char* kReportSchema = "station-report/1";

// Builds report.json from stages/*.json and the session index, then report.html (when report.html is on).
// `animation` is the export stage's motion check (motionFoldsJson; null when none ran).
Status writeReport(const StageContext& context, const exporter::AvatarExport& avatar,
                   const nlohmann::json& files, const nlohmann::json& animation = nullptr);

// The report as JSON (what report.json holds), from a session folder's stage summaries and the export
// stage's files and motion check (its "warning", when present, joins the report's warnings).
Result<nlohmann::json> buildReportJson(const StageContext& context, const nlohmann::json& files,
                                       const nlohmann::json& animation = nullptr);

// Standard base64 of bytes (for data: URLs).
std::string base64(std::string_view bytes);

namespace detail {
// report.html's measurement table: every measurement taken (report.json "measurements"), with a simulated
// truth ({key: {truth_m, error_mm}}) its truth and error too, then every measurement not taken
// (fit.measurements_missing, [{key, reason}]) as a "not measured: reason" row.
std::string measurementTableHtml(const nlohmann::json& measurements, const nlohmann::json& truth,
                                 const nlohmann::json& missing);
}  // namespace detail

}  // namespace station
