#include "fitting/avatar/avatar_io.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

#include "core/fs.h"

namespace station::avatar {

using nlohmann::json;

namespace {

json points(const std::vector<Vec3>& list) {
  json flat = json::array();
  for (const Vec3& p : list) {
    flat.push_back(p.x());
    flat.push_back(p.y());
    flat.push_back(p.z());
  }
  return flat;
}

Result<std::vector<Vec3>> pointsFrom(const json& j, const std::string& field, std::size_t count,
                                     const std::string& name) {
  const json& flat = j.at(field);
  if (!flat.is_array() || flat.size() != 3 * count) {
    return Error(ErrorCode::kParse, name + ": " + field + " must hold " + std::to_string(count) +
                                        " points (" + std::to_string(3 * count) + " numbers)");
  }
  std::vector<Vec3> out(count);
  for (std::size_t i = 0; i < count; ++i)
    out[i] = Vec3(flat[3 * i].get<double>(), flat[3 * i + 1].get<double>(), flat[3 * i + 2].get<double>());
  return out;
}

}  // namespace

std::string fittedToJson(const FittedBody& fitted) {
  json rotations = json::array();
  for (const Eigen::Quaterniond& q : fitted.pose.rotations)
    rotations.push_back({q.w(), q.x(), q.y(), q.z()});
  json provenance = json::array();
  for (Provenance p : fitted.provenance)
    provenance.push_back(static_cast<int>(p));
  json distances = json::array();
  for (float d : fitted.scanDistance)
    distances.push_back(std::isfinite(d) ? json(d) : json(nullptr));
  const json j = {{"format", "station fitted body"},
                  {"generic_body_version", body::kGenericBodyVersion},
                  {"units", "m"},
                  {"rest_positions", points(fitted.restPositions)},
                  {"rest_joint_centres", points(fitted.restJointCentres)},
                  {"pose",
                   {{"rotations_wxyz", rotations},
                    {"root_translation",
                     {fitted.pose.rootTranslation.x(), fitted.pose.rootTranslation.y(),
                      fitted.pose.rootTranslation.z()}}}},
                  {"provenance", provenance},
                  {"scan_distance", distances}};
  return j.dump() + "\n";
}

Result<FittedBody> fittedFromJson(const std::string& text, const std::string& name,
                                  const body::GenericBody& body) {
  try {
    const json j = json::parse(text);
    const int version = j.at("generic_body_version").get<int>();
    if (version != body::kGenericBodyVersion) {
      return Error(ErrorCode::kUnsupported, name + ": fitted on generic body version " +
                                                std::to_string(version) + ", this station has version " +
                                                std::to_string(body::kGenericBodyVersion) +
                                                " (re-fit the session with `station fit ID`)");
    }
    FittedBody f;
    STATION_ASSIGN_OR_RETURN(f.restPositions,
                             pointsFrom(j, "rest_positions", body.skin.positions.size(), name));
    STATION_ASSIGN_OR_RETURN(f.restJointCentres,
                             pointsFrom(j, "rest_joint_centres", body.jointCentres.size(), name));
    for (const json& q : j.at("pose").at("rotations_wxyz"))
      f.pose.rotations.emplace_back(q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>(),
                                    q.at(3).get<double>());
    const json& t = j.at("pose").at("root_translation");
    f.pose.rootTranslation = Vec3(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>());
    for (const json& p : j.at("provenance")) {
      const int value = p.get<int>();
      if (value < 0 || value > static_cast<int>(Provenance::kFeature))
        return Error(ErrorCode::kParse, name + ": provenance value " + std::to_string(value) + " is unknown");
      f.provenance.push_back(static_cast<Provenance>(value));
    }
    for (const json& d : j.at("scan_distance"))
      f.scanDistance.push_back(d.is_null() ? std::numeric_limits<float>::quiet_NaN() : d.get<float>());
    if (Status s = checkFitted(body, f); !s) return s.error().withContext(name);
    return f;
  } catch (const std::exception& e) {
    return Error(ErrorCode::kParse, name + ": not a fitted body: " + e.what());
  }
}

Status writeFitted(const std::filesystem::path& path, const FittedBody& fitted) {
  return writeFileAtomic(path, fittedToJson(fitted));
}

Result<FittedBody> readFitted(const std::filesystem::path& path, const body::GenericBody& body) {
  STATION_ASSIGN_OR_RETURN(const std::string text, readFile(path));
  return fittedFromJson(text, path.string(), body);
}

}  // namespace station::avatar
