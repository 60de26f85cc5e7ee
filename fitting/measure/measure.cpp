// measureMesh / measureAvatar: the measurement list of README.md from plane sections and joint centres.
#include "fitting/measure/measure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "fitting/hanim/hanim.h"
#include "fitting/measure/section.h"

namespace station::measure {
namespace {

// Landmarks indexed by LOA-2 joint (aliases resolved).
struct Joints {
  std::vector<std::optional<Vec3>> byIndex = std::vector<std::optional<Vec3>>(hanim::kJointCount);
  Result<Vec3> get(const char* name) const {
    const auto index = hanim::jointIndex(name);
    if (index && byIndex[*index]) return *byIndex[*index];
    return Error(ErrorCode::kInvalidArgument, std::string("measure: landmark '") + name +
                                                  "' is missing; pass every joint README.md lists");
  }
};

Result<double> girthOrError(const Mesh& mesh, const Vec3& point, const Vec3& normal, const char* what) {
  auto g = convexGirth(mesh, point, normal);
  if (!g)
    return Error(ErrorCode::kFailedPrecondition,
                 std::string("measure: ") + what + ": " + g.error().message());
  return *g;
}

// Extreme girth over horizontal sections between y0 and y1 (step 1 cm) through (x, ., z).
Result<double> extremeHorizontalGirth(const Mesh& mesh, double x, double z, double y0, double y1,
                                      bool largest, const char* what) {
  double best = largest ? 0.0 : std::numeric_limits<double>::infinity();
  bool any = false;
  for (double y = y0; y <= y1 + 1e-9; y += 0.01) {
    auto g = convexGirth(mesh, Vec3(x, y, z), Vec3::UnitY());
    if (!g) continue;
    any = true;
    best = largest ? std::max(best, *g) : std::min(best, *g);
  }
  if (!any)
    return Error(ErrorCode::kFailedPrecondition,
                 std::string("measure: ") + what + ": no section of the mesh between the heights searched");
  return best;
}

// The horizontal section's piece around (x, y, z) and its girth and front-most z; NaN girth when none.
struct TorsoLevel {
  double girth = std::numeric_limits<double>::quiet_NaN();
  double front = -std::numeric_limits<double>::infinity();
  double left = -std::numeric_limits<double>::infinity();  // largest x of the piece
  double right = std::numeric_limits<double>::infinity();  // smallest x of the piece
};
TorsoLevel torsoLevel(const Mesh& mesh, double x, double y, double z) {
  const detail::Section s = detail::cut(mesh, Vec3(x, y, z), Vec3::UnitY());
  const int piece = detail::pieceAround(s, 0.3);
  TorsoLevel out;
  if (piece < 0) return out;
  out.girth = detail::hullPerimeter(s, piece);
  for (std::size_t i = 0; i < s.a.size(); ++i) {
    if (s.piece[i] != piece) continue;
    for (const Eigen::Vector2d& q : {s.a[i], s.b[i]}) {
      const Vec3 p = s.origin + q.x() * s.e1 + q.y() * s.e2;
      out.front = std::max(out.front, p.z());
      out.left = std::max(out.left, p.x());
      out.right = std::min(out.right, p.x());
    }
  }
  return out;
}

}  // namespace

Result<double> convexGirth(const Mesh& mesh, const Vec3& point, const Vec3& normal, double maxRadius) {
  if (mesh.empty()) return Error(ErrorCode::kInvalidArgument, "measure: the mesh is empty");
  if (!(normal.norm() > 0) || !point.allFinite())
    return Error(ErrorCode::kInvalidArgument, "measure: the section plane needs a finite point and a normal");
  const detail::Section s = detail::cut(mesh, point, normal);
  const int piece = detail::pieceAround(s, maxRadius);
  if (piece < 0)
    return Error(ErrorCode::kNotFound, "the plane through (" + std::to_string(point.x()) + ", " +
                                           std::to_string(point.y()) + ", " + std::to_string(point.z()) +
                                           ") cuts no part of the mesh near that point");
  return detail::hullPerimeter(s, piece);
}

Result<double> crotchHeight(const Mesh& mesh, double x, double z, double minHeight) {
  double best = std::numeric_limits<double>::infinity();
  for (const Tri& t : mesh.triangles) {
    const Vec3& a = mesh.positions[t[0]];
    const Vec3& b = mesh.positions[t[1]];
    const Vec3& c = mesh.positions[t[2]];
    // Barycentric of (x, z) in the triangle's xz projection.
    const double det = (b.x() - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (b.z() - a.z());
    if (std::abs(det) < 1e-16) continue;
    const double u = ((x - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (z - a.z())) / det;
    const double v = ((b.x() - a.x()) * (z - a.z()) - (x - a.x()) * (b.z() - a.z())) / det;
    if (u < 0 || v < 0 || u + v > 1) continue;
    const double y = a.y() + u * (b.y() - a.y()) + v * (c.y() - a.y());
    if (y > minHeight) best = std::min(best, y);
  }
  if (!std::isfinite(best))
    return Error(ErrorCode::kNotFound,
                 "measure: no surface above the floor between the legs (crotch not found)");
  return best;
}

Result<std::vector<Measurement>> measureMesh(const Mesh& mesh, const Landmarks& landmarks) {
  if (mesh.empty()) return Error(ErrorCode::kInvalidArgument, "measure: the mesh is empty");
  Joints j;
  for (const auto& [name, p] : landmarks) {
    const auto index = hanim::jointIndex(name);
    if (index) j.byIndex[*index] = p;
  }
  STATION_ASSIGN_OR_RETURN(const Vec3 skull, j.get("skullbase"));
  STATION_ASSIGN_OR_RETURN(const Vec3 shL, j.get("l_shoulder"));
  STATION_ASSIGN_OR_RETURN(const Vec3 shR, j.get("r_shoulder"));
  STATION_ASSIGN_OR_RETURN(const Vec3 elL, j.get("l_elbow"));
  STATION_ASSIGN_OR_RETURN(const Vec3 elR, j.get("r_elbow"));
  STATION_ASSIGN_OR_RETURN(const Vec3 wrL, j.get("l_wrist"));
  STATION_ASSIGN_OR_RETURN(const Vec3 wrR, j.get("r_wrist"));
  STATION_ASSIGN_OR_RETURN(const Vec3 hipL, j.get("l_hip"));
  STATION_ASSIGN_OR_RETURN(const Vec3 hipR, j.get("r_hip"));
  STATION_ASSIGN_OR_RETURN(const Vec3 knL, j.get("l_knee"));
  STATION_ASSIGN_OR_RETURN(const Vec3 knR, j.get("r_knee"));
  STATION_ASSIGN_OR_RETURN(const Vec3 anL, j.get("l_ankle"));
  STATION_ASSIGN_OR_RETURN(const Vec3 anR, j.get("r_ankle"));
  const Eigen::AlignedBox3d box = boundingBox(mesh);
  const double floor = box.min().y();
  const Vec3 midSh = 0.5 * (shL + shR), midHip = 0.5 * (hipL + hipR);
  const double torso = midSh.y() - midHip.y();
  std::vector<Measurement> out;
  auto add = [&](const char* key, const char* iso, double value) { out.push_back({key, iso, value, "m"}); };

  add("stature", "stature", box.max().y() - floor);
  STATION_ASSIGN_OR_RETURN(const double crotch,
                           crotchHeight(mesh, midHip.x(), midHip.z(), floor + 0.3 * (midHip.y() - floor)));
  add("inseam", "inside leg length", crotch - floor);
  {
    // The smallest girth perpendicular to the neck axis between 20 % and 60 % of the way from the skull base
    // to the shoulders (a tape slid down the neck): where the smallest is does not hang on the landmarks.
    double best = std::numeric_limits<double>::infinity();
    for (double s = 0.2; s <= 0.6 + 1e-9; s += 0.05) {
      auto g = convexGirth(mesh, skull + s * (midSh - skull), skull - midSh, 0.12);
      if (g) best = std::min(best, *g);
    }
    if (!std::isfinite(best))
      return Error(ErrorCode::kFailedPrecondition, "measure: neck girth: no section of the neck");
    add("neck_girth", "neck girth", best);
  }
  const double zTorso = 0.5 * (midSh.z() + midHip.z());
  {
    // At the level of the chest's (bust's) greatest forward prominence between 10 % and 45 % of the way
    // from the shoulder joints down to the hip joints: a surface landmark, like the bust points. Under the
    // arms: levels where the torso's piece still reaches past both shoulder joints (arms joined to it above
    // the armpits) do not count.
    TorsoLevel bust;
    const double xOut = std::max(shL.x(), shR.x()), xIn = std::min(shL.x(), shR.x());
    for (double s = 0.10; s <= 0.45 + 1e-9; s += 0.02) {
      const TorsoLevel l = torsoLevel(mesh, midSh.x(), midSh.y() - s * torso, zTorso);
      if (l.left > xOut && l.right < xIn) continue;
      if (std::isfinite(l.girth) && l.front > bust.front) bust = l;
    }
    if (!std::isfinite(bust.girth))
      return Error(ErrorCode::kFailedPrecondition, "measure: chest girth: no section of the torso");
    add("chest_girth", "chest girth / bust girth", bust.girth);
  }
  {
    STATION_ASSIGN_OR_RETURN(const double g,
                             extremeHorizontalGirth(mesh, midHip.x(), zTorso, midHip.y() + 0.25 * torso,
                                                    midHip.y() + 0.55 * torso, false, "waist girth"));
    add("waist_girth", "waist girth", g);
  }
  {
    const double y0 = std::max(crotch + 0.03, midHip.y() - 0.12);
    STATION_ASSIGN_OR_RETURN(const double g, extremeHorizontalGirth(mesh, midHip.x(), midHip.z(), y0,
                                                                    midHip.y() + 0.06, true, "hip girth"));
    add("hip_girth", "hip girth", g);
  }
  {
    double sum = 0;
    for (const auto& [hip, knee] : {std::pair{hipL, knL}, std::pair{hipR, knR}}) {
      const double y = crotch - 0.03;
      const double s = std::clamp((hip.y() - y) / std::max(1e-6, hip.y() - knee.y()), 0.0, 1.0);
      STATION_ASSIGN_OR_RETURN(const double g,
                               girthOrError(mesh, hip + s * (knee - hip), Vec3::UnitY(), "thigh girth"));
      sum += g;
    }
    add("thigh_girth", "thigh girth", 0.5 * sum);
  }
  {
    double sum = 0;
    for (const auto& [knee, ankle] : {std::pair{knL, anL}, std::pair{knR, anR}}) {
      double best = 0;
      for (double s = 0.15; s <= 0.6 + 1e-9; s += 0.05) {
        auto g = convexGirth(mesh, knee + s * (ankle - knee), ankle - knee);
        if (g) best = std::max(best, *g);
      }
      if (best <= 0)
        return Error(ErrorCode::kFailedPrecondition, "measure: calf girth: no section below the knee");
      sum += best;
    }
    add("calf_girth", "calf girth", 0.5 * sum);
  }
  {
    double sum = 0;
    for (const auto& [sh, el] : {std::pair{shL, elL}, std::pair{shR, elR}}) {
      STATION_ASSIGN_OR_RETURN(const double g,
                               girthOrError(mesh, 0.5 * (sh + el), el - sh, "upper arm girth"));
      sum += g;
    }
    add("upper_arm_girth", "upper arm girth", 0.5 * sum);
  }
  add("arm_length", "arm length",
      0.5 * ((shL - elL).norm() + (elL - wrL).norm() + (shR - elR).norm() + (elR - wrR).norm()));
  {
    const detail::Section s = detail::cut(mesh, Vec3(midSh.x(), midSh.y() - 0.05, midSh.z()), Vec3::UnitY());
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const double xl = std::max(shL.x(), shR.x()) + 0.12, xr = std::min(shL.x(), shR.x()) - 0.12;
    for (std::size_t i = 0; i < s.a.size(); ++i) {
      for (const Eigen::Vector2d& q : {s.a[i], s.b[i]}) {
        const Vec3 p = s.origin + q.x() * s.e1 + q.y() * s.e2;
        if (p.x() > xl || p.x() < xr || std::abs(p.z() - midSh.z()) > 0.25) continue;
        lo = std::min(lo, p.x());
        hi = std::max(hi, p.x());
      }
    }
    if (!(hi > lo))
      return Error(ErrorCode::kFailedPrecondition, "measure: shoulder breadth: no section at the shoulders");
    add("shoulder_breadth", "shoulder breadth (bideltoid)", hi - lo);
  }
  return out;
}

Result<std::vector<Measurement>> measureAvatar(const body::GenericBody& generic,
                                               const avatar::FittedBody& fitted) {
  STATION_ASSIGN_OR_RETURN(const Mesh mesh, avatar::captureMesh(generic, fitted));
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> centres, avatar::captureJointCentres(fitted));
  Landmarks landmarks;
  for (std::size_t i = 0; i < centres.size(); ++i)
    landmarks[std::string(hanim::joints()[i].name)] = centres[i];
  return measureMesh(mesh, landmarks);
}

std::string measurementsJson(const std::vector<Measurement>& measurements) {
  nlohmann::json j = nlohmann::json::object();
  for (const Measurement& m : measurements)
    j[m.key] = {{"iso", m.isoName}, {"value", m.value}, {"unit", m.unit}};
  return j.dump(2);
}

}  // namespace station::measure
