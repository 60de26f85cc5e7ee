// features.json: writing and reading the feature points (nlohmann json).
#include <nlohmann/json.hpp>

#include <cmath>

#include "fitting/photo/features.h"

namespace station::photo {

const char* featureSourceName(FeatureSource source) {
  return source == FeatureSource::kOperator ? "operator" : "auto";
}

const FeaturePoint* ViewFeatures::find(const std::string& name) const {
  for (const FeaturePoint& p : points)
    if (p.name == name) return &p;
  return nullptr;
}

void ViewFeatures::set(const FeaturePoint& point) {
  for (FeaturePoint& p : points) {
    if (p.name == point.name) {
      p = point;
      return;
    }
  }
  points.push_back(point);
}

const ViewFeatures* Features::find(const std::string& name) const {
  for (const ViewFeatures& v : views)
    if (v.view == name) return &v;
  return nullptr;
}

ViewFeatures* Features::find(const std::string& name) {
  for (ViewFeatures& v : views)
    if (v.view == name) return &v;
  return nullptr;
}

ViewFeatures& Features::view(const std::string& name) {
  if (ViewFeatures* v = find(name)) return *v;
  views.push_back(ViewFeatures{name, {}});
  return views.back();
}

std::string featuresToJson(const Features& features) {
  nlohmann::ordered_json root;
  root["format"] = "station photo features";
  root["version"] = 1;
  root["note"] =
      "pixels of each view's photo (x right, y down); edit x/y and set source to operator, then re-run";
  nlohmann::ordered_json views = nlohmann::ordered_json::object();
  for (const ViewFeatures& v : features.views) {
    nlohmann::ordered_json points = nlohmann::ordered_json::object();
    for (const FeaturePoint& p : v.points) {
      points[p.name] = {{"x", std::round(p.pixel.x() * 100.0) / 100.0},
                        {"y", std::round(p.pixel.y() * 100.0) / 100.0},
                        {"confidence", std::round(p.confidence * 1000.0) / 1000.0},
                        {"source", featureSourceName(p.source)}};
    }
    views[v.view] = points;
  }
  root["views"] = views;
  nlohmann::ordered_json skeleton = nlohmann::ordered_json::object();
  for (const SkeletonPoint& s : features.skeleton)
    skeleton[s.name] = {std::round(s.position.x() * 1e5) / 1e5, std::round(s.position.y() * 1e5) / 1e5,
                        std::round(s.position.z() * 1e5) / 1e5};
  root["skeleton"] = skeleton;
  const Posture& q = features.posture;
  root["posture_deg"] = {
      {"l_shoulder_abduction", q.lShoulderAbductionDeg}, {"r_shoulder_abduction", q.rShoulderAbductionDeg},
      {"l_elbow_flexion", q.lElbowFlexionDeg},           {"r_elbow_flexion", q.rElbowFlexionDeg},
      {"l_hip_abduction", q.lHipAbductionDeg},           {"r_hip_abduction", q.rHipAbductionDeg},
      {"l_elbow_outward", q.lElbowOutwardDeg},           {"r_elbow_outward", q.rElbowOutwardDeg},
      {"l_shoulder_flexion", q.lShoulderFlexionDeg},     {"r_shoulder_flexion", q.rShoulderFlexionDeg}};
  return root.dump(2) + "\n";
}

Result<Features> featuresFromJson(const std::string& text, const std::string& fileName) {
  nlohmann::json root = nlohmann::json::parse(text, nullptr, false);
  if (root.is_discarded() || !root.is_object()) {
    return Error(ErrorCode::kParse, fileName +
                                        ": not a JSON object (expected the features.json written by "
                                        "photo-cloning)");
  }
  Features out;
  if (!root.contains("views")) return out;
  const nlohmann::json& views = root["views"];
  if (!views.is_object()) return Error(ErrorCode::kParse, fileName + ": 'views' must be an object of views");
  for (auto it = views.begin(); it != views.end(); ++it) {
    const std::string where = fileName + ": views." + it.key();
    if (!it.value().is_object()) return Error(ErrorCode::kParse, where + " must be an object of points");
    ViewFeatures& vf = out.view(it.key());
    for (auto p = it.value().begin(); p != it.value().end(); ++p) {
      const nlohmann::json& v = p.value();
      const std::string at = where + "." + p.key();
      if (!v.is_object() || !v.contains("x") || !v.contains("y") || !v["x"].is_number() ||
          !v["y"].is_number()) {
        return Error(ErrorCode::kParse, at + ": needs numbers 'x' and 'y' (pixels)");
      }
      FeaturePoint fp;
      fp.name = p.key();
      fp.pixel = {v["x"].get<double>(), v["y"].get<double>()};
      if (!std::isfinite(fp.pixel.x()) || !std::isfinite(fp.pixel.y()))
        return Error(ErrorCode::kParse, at + ": x and y must be finite");
      fp.source = FeatureSource::kOperator;
      if (v.contains("source")) {
        if (!v["source"].is_string()) return Error(ErrorCode::kParse, at + ": 'source' must be a string");
        const std::string s = v["source"].get<std::string>();
        if (s == "auto") {
          fp.source = FeatureSource::kAuto;
        } else if (s != "operator") {
          return Error(ErrorCode::kParse,
                       at + ": 'source' must be \"auto\" or \"operator\", not \"" + s + "\"");
        }
      }
      fp.confidence = fp.source == FeatureSource::kOperator ? 1.0 : 0.0;
      if (v.contains("confidence") && v["confidence"].is_number() && fp.source == FeatureSource::kAuto)
        fp.confidence = v["confidence"].get<double>();
      vf.set(fp);
    }
  }
  return out;
}

}  // namespace station::photo
