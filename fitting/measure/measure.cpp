// measureMesh / measureAvatar: the measurement list of README.md from plane sections and joint centres.
#include "fitting/measure/measure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <tuple>
#include <vector>

#include "fitting/hanim/hanim.h"
#include "fitting/measure/arm.h"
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

// Level of the shoulder-breadth section as a fraction of stature above the floor: about 5 % of stature
// below the acromion (0.82 of stature in adult proportions), where the deltoids stand out farthest.
constexpr double kShoulderBreadthLevel = 0.77;

// Neck girth: the smallest tape loop around the neck: planes through the skull base - shoulder axis at 1 %
// steps from 10 % to 85 % of the way down, each tilted about the x axis from 10 degrees back to 40 degrees
// front-down (5 degree steps) so the loop can pass under the chin. The minimum over levels and tilts is a
// property of the neck's surface; the joints only place the search (moving them by centimetres changes the
// result by about a millimetre).
Result<double> smallestNeckGirth(const Mesh& mesh, const Vec3& skull, const Vec3& midShoulder) {
  const Vec3 centre = 0.5 * (skull + midShoulder);
  const Vec3 axis = (skull - midShoulder).normalized();
  if (!axis.allFinite())
    return Error(ErrorCode::kInvalidArgument, "measure: neck girth: the skull base is on the shoulders");
  const Mesh neck = detail::trianglesWhere(mesh, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    return (a - centre).norm() < 0.25 && (b - centre).norm() < 0.25 && (c - centre).norm() < 0.25;
  });
  if (neck.triangles.empty())
    return Error(ErrorCode::kFailedPrecondition, "measure: neck girth: no surface around the neck");
  // The girth at one tilt (degrees) and level (percent of the way down); infinity where no loop is found.
  auto girthAt = [&](int degrees, int percent) {
    const double a = degrees * 3.14159265358979323846 / 180.0;
    const Vec3 normal(axis.x(), std::cos(a) * axis.y() - std::sin(a) * axis.z(),
                      std::sin(a) * axis.y() + std::cos(a) * axis.z());
    // Only loops around the neck's axis: a fragment beside it (an ear, the chin's edge, a fold) is no
    // tape measure (female_slim_tall's refined neck measured 12 cm short through one).
    auto g = convexGirth(neck, skull + 0.01 * percent * (midShoulder - skull), normal, 0.12, true);
    return g ? *g : std::numeric_limits<double>::infinity();
  };
  // Coarse to fine: every 10 degrees and 3 % first, then every 5 degrees and 1 % around the two smallest
  // coarse loops (the tightest loop lies in a smooth valley of girth over tilt and level; the second seed
  // keeps a second valley, under the chin, from being missed). A quarter of the full grid's sections, and
  // its result to 0.1 mm on the six MakeHuman truth meshes.
  std::vector<std::tuple<double, int, int>> coarse;
  for (int degrees = -10; degrees <= 40; degrees += 10)
    for (int percent = 10; percent <= 85; percent += 3)
      coarse.emplace_back(girthAt(degrees, percent), degrees, percent);
  std::sort(coarse.begin(), coarse.end());
  double best = coarse.empty() ? std::numeric_limits<double>::infinity() : std::get<0>(coarse.front());
  for (std::size_t seed = 0; seed < std::min<std::size_t>(2, coarse.size()); ++seed) {
    const auto [g, d0, p0] = coarse[seed];
    if (!std::isfinite(g)) break;
    for (int degrees = std::max(-10, d0 - 5); degrees <= std::min(40, d0 + 5); degrees += 5)
      for (int percent = std::max(10, p0 - 3); percent <= std::min(85, p0 + 3); ++percent)
        best = std::min(best, girthAt(degrees, percent));
  }
  if (!std::isfinite(best))
    return Error(ErrorCode::kFailedPrecondition, "measure: neck girth: no section of the neck");
  return best;
}

// Chest / bust girth: the horizontal girth of the torso at the level of its greatest forward prominence (the
// bust points' level) between 10 % and 45 % of the way from the shoulder joints down to the hip joints,
// sampled every 5 mm (the level: a prominence-weighted centroid, below). Levels where the torso's piece still
// reaches past both shoulder joints (arms joined to it above the armpits) do not count.
Result<double> bustGirth(const Mesh& mesh, const Vec3& shL, const Vec3& shR, const Vec3& midHip,
                         double zTorso) {
  const Vec3 midSh = 0.5 * (shL + shR);
  const double torso = midSh.y() - midHip.y();
  const double y0 = midSh.y() - 0.45 * torso, y1 = midSh.y() - 0.10 * torso;
  const Mesh chest = detail::trianglesWhere(mesh, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    return std::max({a.y(), b.y(), c.y()}) >= y0 && std::min({a.y(), b.y(), c.y()}) <= y1;
  });
  const double xOut = std::max(shL.x(), shR.x()), xIn = std::min(shL.x(), shR.x());
  std::vector<std::pair<double, TorsoLevel>> levels;  // (y, level), rising
  for (double y = y0; y <= y1 + 1e-9; y += 0.005) {
    const TorsoLevel l = torsoLevel(chest, midSh.x(), y, zTorso);
    if (!std::isfinite(l.girth) || (l.left > xOut && l.right < xIn)) continue;
    levels.push_back({y, l});
  }
  if (levels.empty())
    return Error(ErrorCode::kFailedPrecondition, "measure: chest girth: no section of the torso");
  // The bust level: the centroid of the levels weighted by how far their front stands within 8 mm of the
  // most prominent one (a smooth estimate: the front is flat over a centimetre or two near its top, where
  // the girth changes by 10-15 mm per cm, so the first sample reaching the top would make the level jump).
  double front = -std::numeric_limits<double>::infinity();
  for (const auto& l : levels)
    front = std::max(front, l.second.front);
  double weights = 0, weighted = 0;
  for (const auto& [y, l] : levels) {
    const double w = std::max(0.0, l.front - (front - 0.008));
    weights += w;
    weighted += w * y;
  }
  const double y = weights > 0 ? weighted / weights : levels.front().first;
  // The girth at that level, linear between the samples around it.
  std::size_t i = 0;
  while (i + 2 < levels.size() && levels[i + 1].first < y)
    ++i;
  if (levels.size() == 1) return levels[0].second.girth;
  const auto& [ya, la] = levels[i];
  const auto& [yb, lb] = levels[i + 1];
  const double t = std::clamp((y - ya) / std::max(1e-9, yb - ya), 0.0, 1.0);
  return la.girth + t * (lb.girth - la.girth);
}

}  // namespace

Result<double> convexGirth(const Mesh& mesh, const Vec3& point, const Vec3& normal, double maxRadius,
                           bool enclosingOnly) {
  if (mesh.empty()) return Error(ErrorCode::kInvalidArgument, "measure: the mesh is empty");
  if (!(normal.norm() > 0) || !point.allFinite())
    return Error(ErrorCode::kInvalidArgument, "measure: the section plane needs a finite point and a normal");
  const detail::Section s = detail::cut(mesh, point, normal);
  const int piece = detail::pieceAround(s, maxRadius, enclosingOnly);
  if (piece < 0)
    return Error(ErrorCode::kNotFound, "the plane through (" + std::to_string(point.x()) + ", " +
                                           std::to_string(point.y()) + ", " + std::to_string(point.z()) +
                                           ") cuts no part of the mesh near that point");
  return detail::hullPerimeter(s, piece);
}

Result<double> crotchHeight(const Mesh& mesh, double x, double z, double minHeight, double depth,
                            double width) {
  STATION_ASSIGN_OR_RETURN(const CrotchSaddle saddle, crotchSaddle(mesh, x, z, minHeight, depth, width));
  return saddle.height;
}

Result<CrotchSaddle> crotchSaddle(const Mesh& mesh, double x, double z, double minHeight, double depth,
                                  double width) {
  // Only triangles that can hold the crotch: within `width` of the sagittal line x, above minHeight.
  std::vector<const Tri*> near;
  for (const Tri& t : mesh.triangles) {
    const Vec3& a = mesh.positions[t[0]];
    const Vec3& b = mesh.positions[t[1]];
    const Vec3& c = mesh.positions[t[2]];
    if (std::max({a.y(), b.y(), c.y()}) <= minHeight) continue;
    if (std::min({a.x(), b.x(), c.x()}) > x + width || std::max({a.x(), b.x(), c.x()}) < x - width) continue;
    near.push_back(&t);
  }
  // Lowest surface point above minHeight on the vertical line through (xi, zi); infinity when none.
  auto lowest = [&](double xi, double zi) {
    double best = std::numeric_limits<double>::infinity();
    for (const Tri* t : near) {
      const Vec3& a = mesh.positions[(*t)[0]];
      const Vec3& b = mesh.positions[(*t)[1]];
      const Vec3& c = mesh.positions[(*t)[2]];
      // Barycentric of (xi, zi) in the triangle's xz projection.
      const double det = (b.x() - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (b.z() - a.z());
      if (std::abs(det) < 1e-16) continue;
      const double u = ((xi - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (zi - a.z())) / det;
      const double v = ((b.x() - a.x()) * (zi - a.z()) - (xi - a.x()) * (b.z() - a.z())) / det;
      if (u < 0 || v < 0 || u + v > 1) continue;
      const double y = a.y() + u * (b.y() - a.y()) + v * (c.y() - a.y());
      if (y > minHeight) best = std::min(best, y);
    }
    return best;
  };
  return crotchSaddle(lowest, x, z, depth, width);
}

Result<CrotchSaddle> crotchSaddle(const std::function<double(double, double)>& lowest, double x, double z,
                                  double depth, double width) {
  // Along the body the underside rises towards the pubis in front and the buttocks behind, so the lowest
  // of the lines is the crotch wherever the landmark's z put the search.
  const int steps = static_cast<int>(std::ceil(std::max(0.0, depth) / 0.005));
  auto lowPoint = [&](double xi, double* at = nullptr) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = -steps; i <= steps; ++i) {
      const double y = lowest(xi, z + 0.005 * i);
      if (y < best) {
        best = y;
        if (at) *at = z + 0.005 * i;
      }
    }
    return best;
  };
  CrotchSaddle saddle{0, x, z};
  const double start = lowPoint(x, &saddle.z);
  if (!std::isfinite(start))
    return Error(ErrorCode::kNotFound,
                 "measure: no surface above the floor between the legs (crotch not found)");
  // Across the body the crotch is the top of the gap between the thighs: climb to it (the hip joints'
  // midpoint sits a few millimetres off it, and the gap's sides fall by about a centimetre per centimetre).
  constexpr double kStep = 0.001, kMaxRise = 0.005;
  const int reach = static_cast<int>(std::floor(std::max(0.0, width) / kStep + 1e-9));
  saddle.height = start;
  for (const int direction : {-1, 1}) {
    double at = start, atZ = saddle.z, atX = x;
    for (int k = 1; k <= reach; ++k) {
      double nextZ = z;
      const double next = lowPoint(x + direction * k * kStep, &nextZ);
      if (!std::isfinite(next) || next <= at || next - at > kMaxRise) break;
      at = next;
      atZ = nextZ;
      atX = x + direction * k * kStep;
    }
    if (at > saddle.height) saddle = {at, atX, atZ};
  }
  return saddle;
}

Result<std::vector<Measurement>> measureMesh(const Mesh& mesh, const Landmarks& landmarks, double floorY,
                                             std::vector<Missing>* missing) {
  if (mesh.empty()) return Error(ErrorCode::kInvalidArgument, "measure: the mesh is empty");
  if (!std::isfinite(floorY))
    return Error(ErrorCode::kInvalidArgument, "measure: the floor height must be finite");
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
  if (std::abs(box.min().y() - floorY) > kFloorTolerance)
    return Error(ErrorCode::kInvalidArgument,
                 "measure: the mesh's lowest point is at y = " + std::to_string(box.min().y()) +
                     " m, more than " + std::to_string(kFloorTolerance) + " m from the floor y = " +
                     std::to_string(floorY) + " m: put the body on the floor or pass its standing surface");
  const double floor = floorY;
  const Vec3 midSh = 0.5 * (shL + shR), midHip = 0.5 * (hipL + hipR);
  const double torso = midSh.y() - midHip.y();
  std::vector<Measurement> out;
  // Each measurement on its own: one the surface does not give (no section where it is taken) is left out
  // and said in `missing`; without `missing` its error ends the measuring.
  auto take = [&](const char* key, const char* iso, const Result<double>& value) -> Status {
    if (value) {
      out.push_back({key, iso, *value, "m"});
      return ok();
    }
    if (!missing) return value.error();
    missing->push_back({key, value.error().message()});
    return ok();
  };

  // Stature: standing surface to the vertex (the highest point of the head).
  const double stature = box.max().y() - floor;
  STATION_TRY(take("stature", "stature", stature));
  const Result<double> crotch =
      crotchHeight(mesh, midHip.x(), midHip.z(), floor + 0.3 * (midHip.y() - floor));
  STATION_TRY(take("inseam", "inside leg length", crotch ? Result<double>(*crotch - floor) : crotch));
  STATION_TRY(take("neck_girth", "neck girth", smallestNeckGirth(mesh, skull, midSh)));
  const double zTorso = 0.5 * (midSh.z() + midHip.z());
  STATION_TRY(take("chest_girth", "chest girth / bust girth", bustGirth(mesh, shL, shR, midHip, zTorso)));
  STATION_TRY(take("waist_girth", "waist girth",
                   extremeHorizontalGirth(mesh, midHip.x(), zTorso, midHip.y() + 0.25 * torso,
                                          midHip.y() + 0.55 * torso, false, "waist girth")));
  // The hip and thigh levels hang on the crotch.
  auto needsCrotch = [&](const char* what) {
    return Error(ErrorCode::kFailedPrecondition,
                 std::string("measure: ") + what + ": its level is set by the crotch, which was not found (" +
                     crotch.error().message() + ")");
  };
  STATION_TRY(take("hip_girth", "hip girth", [&]() -> Result<double> {
    if (!crotch) return needsCrotch("hip girth");
    const double y0 = std::max(*crotch + 0.03, midHip.y() - 0.12);
    return extremeHorizontalGirth(mesh, midHip.x(), midHip.z(), y0, midHip.y() + 0.06, true, "hip girth");
  }()));
  STATION_TRY(take("thigh_girth", "thigh girth", [&]() -> Result<double> {
    if (!crotch) return needsCrotch("thigh girth");
    double sum = 0;
    for (const auto& [hip, knee] : {std::pair{hipL, knL}, std::pair{hipR, knR}}) {
      const double y = *crotch - 0.03;
      const double s = std::clamp((hip.y() - y) / std::max(1e-6, hip.y() - knee.y()), 0.0, 1.0);
      STATION_ASSIGN_OR_RETURN(const double g,
                               girthOrError(mesh, hip + s * (knee - hip), Vec3::UnitY(), "thigh girth"));
      sum += g;
    }
    return 0.5 * sum;
  }()));
  STATION_TRY(take("calf_girth", "calf girth", [&]() -> Result<double> {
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
    return 0.5 * sum;
  }()));
  // The arms' landmarks from the surface (the joints only aim the search): arm length and the upper-arm
  // girth between them.
  const double lateral = shL.x() >= shR.x() ? 1.0 : -1.0;
  const Result<detail::ArmLandmarks> armL = detail::armLandmarks(mesh, shL, elL, wrL, lateral, "left");
  const Result<detail::ArmLandmarks> armR = detail::armLandmarks(mesh, shR, elR, wrR, -lateral, "right");
  auto bothArms = [&](const char* what, auto perArm) -> Result<double> {
    double sum = 0;
    for (const Result<detail::ArmLandmarks>* arm : {&armL, &armR}) {
      if (!*arm)
        return Error(arm->error().code(), std::string("measure: ") + what + ": " + arm->error().message());
      STATION_ASSIGN_OR_RETURN(const double value, perArm(**arm));
      sum += value;
    }
    return 0.5 * sum;
  };
  STATION_TRY(take("upper_arm_girth", "upper arm girth",
                   bothArms("upper arm girth", [&](const detail::ArmLandmarks& a) {
                     return girthOrError(mesh, 0.5 * (a.shoulder + a.elbow), a.upperAxis, "upper arm girth");
                   })));
  STATION_TRY(take("arm_length", "arm length", bothArms("arm length", [&](const detail::ArmLandmarks& a) {
                     return Result<double>((a.shoulder - a.elbow).norm() + (a.elbow - a.wrist).norm());
                   })));
  STATION_TRY(take("shoulder_breadth", "shoulder breadth (bideltoid)", [&]() -> Result<double> {
    // Across the deltoids at a level set by the stature (the surface), not by the shoulder joints: our
    // shoulder centres sit 1-3 cm lower than MakeHuman's and, the arms sloping out below the shoulders,
    // every millimetre of level moved the breadth by about two.
    const double y = floor + kShoulderBreadthLevel * stature;
    const detail::Section s = detail::cut(mesh, Vec3(midSh.x(), y, midSh.z()), Vec3::UnitY());
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const double xl = std::max(shL.x(), shR.x()) + 0.15, xr = std::min(shL.x(), shR.x()) - 0.15;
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
    return hi - lo;
  }()));
  return out;
}

Result<std::vector<Measurement>> measureAvatar(const body::GenericBody& generic,
                                               const avatar::FittedBody& fitted,
                                               std::vector<Missing>* missing) {
  STATION_ASSIGN_OR_RETURN(const Mesh mesh, avatar::captureMesh(generic, fitted));
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> centres, avatar::captureJointCentres(fitted));
  Landmarks landmarks;
  for (std::size_t i = 0; i < centres.size(); ++i)
    landmarks[std::string(hanim::joints()[i].name)] = centres[i];
  return measureMesh(mesh, landmarks, 0.0, missing);
}

std::string measurementsJson(const std::vector<Measurement>& measurements) {
  nlohmann::json j = nlohmann::json::object();
  for (const Measurement& m : measurements)
    j[m.key] = {{"iso", m.isoName}, {"value", m.value}, {"unit", m.unit}};
  return j.dump(2);
}

}  // namespace station::measure
