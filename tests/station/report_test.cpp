// report.html's measurement table: what an operator reads when a measurement could not be taken.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "station/report.h"

namespace station {
namespace {

using nlohmann::json;

// One measurement taken and one not (a calf plane that cut no section): the table lists the first with its
// value, truth and error, and the second as "not measured" with the reason the fit stage gave, so the
// operator sees which measurement is missing and why instead of a table that silently lacks a row.
TEST(ReportMeasurements, AMeasurementNotTakenIsARowWithItsReason) {
  const json taken =
      json::array({{{"key", "waist_girth"}, {"iso_name", "waist girth"}, {"value", 0.8123}, {"unit", "m"}}});
  const json truth = {{"waist_girth", {{"truth_m", 0.8100}, {"error_mm", 2.3}}}};
  const json missing =
      json::array({{{"key", "calf_girth"}, {"reason", "measure: calf girth: no section below the knee"}}});
  const std::string html = detail::measurementTableHtml(taken, truth, missing);
  EXPECT_NE(html.find("<td>waist_girth</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("81.2 cm"), std::string::npos) << html;
  EXPECT_NE(html.find("81.0 cm"), std::string::npos) << html;
  EXPECT_NE(html.find("2.3 mm"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>calf_girth</td><td colspan=4>not measured: measure: calf girth: no section below "
                      "the knee</td>"),
            std::string::npos)
      << html;
  // Without a truth (a real booth) the row spans the two remaining columns.
  const std::string real = detail::measurementTableHtml(taken, json(), missing);
  EXPECT_NE(real.find("<td>calf_girth</td><td colspan=2>not measured:"), std::string::npos) << real;
  EXPECT_EQ(real.find("avatar − truth"), std::string::npos) << real;
  // Nothing measured and nothing missing: said in words.
  EXPECT_EQ(detail::measurementTableHtml(json::array(), json(), json::array()), "<p>No measurements.</p>");
  // Only missing ones: still a table with their rows.
  const std::string none = detail::measurementTableHtml(json::array(), json(), missing);
  EXPECT_NE(none.find("not measured"), std::string::npos) << none;
}

// A reason holding markup is escaped, not injected into the page.
TEST(ReportMeasurements, ReasonsAreEscaped) {
  const json missing = json::array({{{"key", "neck_girth"}, {"reason", "<script>x</script> & more"}}});
  const std::string html = detail::measurementTableHtml(json::array(), json(), missing);
  EXPECT_EQ(html.find("<script>"), std::string::npos) << html;
  EXPECT_NE(html.find("&lt;script&gt;"), std::string::npos) << html;
}

}  // namespace
}  // namespace station
