// The built-in visitor: a smooth union of limb primitives (rest pose A-pose), posed by moving the query point
// into each primitive's rest frame, meshed closed by marching tetrahedra on a regular grid.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "core/parallel.h"
#include "sim/body.h"
#include "sim/skeleton_pose.h"

namespace station::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kBlend = 0.022;  // smooth-union radius, metres (at 1.70 m)

enum class Shape { kEllipsoid, kCone };
enum class MaterialRule { kFixed, kTorso, kSleeve, kHead };

struct Primitive {
  Shape shape = Shape::kEllipsoid;
  Vec3 a = Vec3::Zero();                               // ellipsoid centre / cone start
  Vec3 b = Vec3::Zero();                               // cone end
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // ellipsoid: columns are its axes (world rest frame)
  Vec3 radii = Vec3::Ones();                           // ellipsoid radii along axes
  double ra = 0, rb = 0;                               // cone radii at a and b
  std::string bone;                                    // joint whose transform moves it
  Material material = Material::kSkin;
  MaterialRule rule = MaterialRule::kFixed;
  Eigen::Affine3d restFromWorld = Eigen::Affine3d::Identity();  // inverse of the bone's posed transform
  Vec3 boundCentre = Vec3::Zero();                              // posed bounding sphere centre, world
  double boundRadius = 0;                                       // posed bounding sphere radius
  double boundScale = 1;  // distanceRest >= boundScale * (|q - centre| - radius)
};

double smoothMin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

double distanceRest(const Primitive& p, const Vec3& q) {
  if (p.shape == Shape::kEllipsoid) {
    const Vec3 local = p.axes.transpose() * (q - p.a);
    const Vec3 scaled = local.cwiseQuotient(p.radii);
    return (scaled.norm() - 1.0) * p.radii.minCoeff();
  }
  const Vec3 ab = p.b - p.a;
  const double t = std::clamp((q - p.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (q - (p.a + t * ab)).norm() - (p.ra + t * (p.rb - p.ra));
}

// The smooth union of every primitive at q. A primitive whose lower distance bound is at least `blend` above
// the running value cannot change it (smoothMin(a, b, k) = a when b >= a + k), so it is skipped exactly.
double unionField(const std::vector<Primitive>& primitives, const Vec3& q, double blend) {
  double d = 1e9;
  for (const Primitive& p : primitives) {
    const double bound = p.boundScale * ((q - p.boundCentre).norm() - p.boundRadius);
    if (bound >= d + blend) continue;
    d = smoothMin(d, distanceRest(p, p.restFromWorld * q), blend);
  }
  return d;
}

double coneParameter(const Primitive& p, const Vec3& q) {
  const Vec3 ab = p.b - p.a;
  return std::clamp((q - p.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
}

Primitive ellipsoid(const std::string& bone, const Vec3& centre, const Vec3& radii, Material m,
                    const Eigen::Matrix3d& axes = Eigen::Matrix3d::Identity()) {
  Primitive p;
  p.shape = Shape::kEllipsoid;
  p.a = centre;
  p.radii = radii;
  p.axes = axes;
  p.bone = bone;
  p.material = m;
  return p;
}

Primitive cone(const std::string& bone, const Vec3& a, const Vec3& b, double ra, double rb, Material m) {
  Primitive p;
  p.shape = Shape::kCone;
  p.a = a;
  p.b = b;
  p.ra = ra;
  p.rb = rb;
  p.bone = bone;
  p.material = m;
  return p;
}

// Orthonormal frame whose first axis is `along` and third is as close to `towards` as possible.
Eigen::Matrix3d frameAlong(const Vec3& along, const Vec3& towards) {
  const Vec3 x = along.normalized();
  const Vec3 z = (towards - towards.dot(x) * x).normalized();
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = z.cross(x);
  m.col(2) = z;
  return m;
}

struct Model {
  Skeleton skeleton;
  std::vector<Primitive> primitives;
  Vec3 headCentre = Vec3::Zero();
  Vec3 headRadii = Vec3::Ones();
  double waistY = 0;
};

// The rest skeleton and limb primitives of a visitor of height `h` with arms `armDeg` from the body.
Model buildModel(double h, double armDeg) {
  const double s = h / 1.70;
  auto P = [s](double x, double y, double z) { return Vec3(s * x, s * y, s * z); };
  Model m;
  Skeleton& sk = m.skeleton;
  const double a = armDeg * kPi / 180.0;
  sk.add("humanoid_root", "", P(0, 0.93, 0));
  sk.add("vl5", "humanoid_root", P(0, 1.02, -0.01));
  sk.add("vc7", "vl5", P(0, 1.43, -0.02));
  sk.add("skullbase", "vc7", P(0, 1.56, 0.0));
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const std::string pre = side == 0 ? "l_" : "r_";
    const Vec3 shoulder = P(sx * 0.183, 1.41, -0.01);
    const Vec3 dir(sx * std::sin(a), -std::cos(a), 0.0);
    const Vec3 elbow = shoulder + s * 0.295 * dir;
    const Vec3 wrist = elbow + s * 0.255 * dir;
    sk.add(pre + "shoulder", "vl5", shoulder);
    sk.add(pre + "elbow", pre + "shoulder", elbow);
    sk.add(pre + "wrist", pre + "elbow", wrist);
    const Vec3 hip = P(sx * 0.088, 0.88, 0.0);
    const Vec3 knee = P(sx * 0.098, 0.49, 0.01);
    const Vec3 ankle = P(sx * 0.108, 0.082, -0.012);
    sk.add(pre + "hip", "humanoid_root", hip);
    sk.add(pre + "knee", pre + "hip", knee);
    sk.add(pre + "ankle", pre + "knee", ankle);
  }
  auto& pr = m.primitives;
  // Torso: pelvis, buttocks, abdomen, chest, shoulder yoke.
  pr.push_back(ellipsoid("humanoid_root", P(0, 0.935, 0.0), P(0.162, 0.115, 0.105), Material::kTrousers));
  pr.push_back(
      ellipsoid("humanoid_root", P(0.068, 0.895, -0.05), P(0.078, 0.088, 0.07), Material::kTrousers));
  pr.push_back(
      ellipsoid("humanoid_root", P(-0.068, 0.895, -0.05), P(0.078, 0.088, 0.07), Material::kTrousers));
  pr.push_back(ellipsoid("vl5", P(0, 1.08, 0.0), P(0.142, 0.13, 0.098), Material::kShirt));
  pr.back().rule = MaterialRule::kTorso;
  pr.push_back(ellipsoid("vl5", P(0, 1.265, 0.008), P(0.16, 0.15, 0.108), Material::kShirt));
  pr.push_back(ellipsoid("vl5", P(0.055, 1.275, 0.055), P(0.07, 0.065, 0.065), Material::kShirt));
  pr.push_back(ellipsoid("vl5", P(-0.055, 1.275, 0.055), P(0.07, 0.065, 0.065), Material::kShirt));
  pr.push_back(
      cone("vl5", P(-0.15, 1.385, -0.015), P(0.15, 1.385, -0.015), 0.062 * s, 0.062 * s, Material::kShirt));
  // Neck and head.
  pr.push_back(cone("vc7", P(0, 1.39, -0.015), P(0, 1.57, 0.0), 0.054 * s, 0.05 * s, Material::kSkin));
  m.headCentre = P(0, 1.612, 0.012);
  m.headRadii = P(0.079, 0.104, 0.098);
  pr.push_back(ellipsoid("skullbase", m.headCentre, m.headRadii, Material::kSkin));
  pr.back().rule = MaterialRule::kHead;
  pr.push_back(ellipsoid("skullbase", P(0, 1.548, 0.022), P(0.056, 0.048, 0.06), Material::kSkin));
  pr.push_back(ellipsoid("skullbase", P(0, 1.598, 0.112), P(0.016, 0.026, 0.022), Material::kSkin));
  pr.push_back(ellipsoid("skullbase", P(0.079, 1.608, 0.0), P(0.013, 0.03, 0.02), Material::kSkin));
  pr.push_back(ellipsoid("skullbase", P(-0.079, 1.608, 0.0), P(0.013, 0.03, 0.02), Material::kSkin));
  for (int side = 0; side < 2; ++side) {
    const std::string pre = side == 0 ? "l_" : "r_";
    const Vec3 shoulder = sk.restPosition(pre + "shoulder");
    const Vec3 elbow = sk.restPosition(pre + "elbow");
    const Vec3 wrist = sk.restPosition(pre + "wrist");
    const Vec3 dir = (wrist - elbow).normalized();
    const Vec3 front = Vec3::UnitZ();
    pr.push_back(ellipsoid(pre + "shoulder", shoulder + s * Vec3(0, -0.01, 0), P(0.062, 0.06, 0.058),
                           Material::kShirt));
    pr.push_back(cone(pre + "shoulder", shoulder, elbow, 0.05 * s, 0.039 * s, Material::kShirt));
    pr.back().rule = MaterialRule::kSleeve;
    pr.push_back(cone(pre + "elbow", elbow, wrist, 0.039 * s, 0.026 * s, Material::kSkin));
    pr.push_back(ellipsoid(pre + "elbow", elbow + 0.3 * (wrist - elbow), P(0.044, 0.08, 0.042),
                           Material::kSkin, frameAlong(Vec3(dir.y(), -dir.x(), 0), front)));
    pr.push_back(ellipsoid(pre + "wrist", wrist + s * 0.085 * dir, P(0.088, 0.017, 0.043), Material::kSkin,
                           frameAlong(dir, front)));
    pr.push_back(cone(pre + "wrist", wrist + s * (0.025 * dir + 0.03 * front),
                      wrist + s * (0.09 * dir + 0.05 * front), 0.013 * s, 0.01 * s, Material::kSkin));
    const Vec3 hip = sk.restPosition(pre + "hip");
    const Vec3 knee = sk.restPosition(pre + "knee");
    const Vec3 ankle = sk.restPosition(pre + "ankle");
    pr.push_back(
        cone(pre + "hip", hip + s * Vec3(0, 0.03, 0), knee, 0.086 * s, 0.054 * s, Material::kTrousers));
    pr.push_back(cone(pre + "knee", knee, ankle, 0.052 * s, 0.033 * s, Material::kTrousers));
    pr.push_back(ellipsoid(pre + "knee", knee + 0.3 * (ankle - knee) + s * Vec3(0, 0, -0.016),
                           P(0.048, 0.11, 0.05), Material::kTrousers));
    pr.push_back(ellipsoid(pre + "ankle", ankle + s * Vec3(0, -0.046, 0.058), P(0.046, 0.036, 0.125),
                           Material::kShoes));
  }
  m.waistY = s * 0.995;
  return m;
}

Material materialAt(const Model& model, const Primitive& p, const Vec3& rest, bool hair) {
  switch (p.rule) {
    case MaterialRule::kFixed:
      return p.material;
    case MaterialRule::kTorso:
      return rest.y() < model.waistY ? Material::kTrousers : Material::kShirt;
    case MaterialRule::kSleeve:
      return coneParameter(p, rest) < 0.55 ? Material::kShirt : Material::kSkin;
    case MaterialRule::kHead: {
      if (!hair) return Material::kSkin;
      const Vec3 q = (rest - model.headCentre).cwiseQuotient(model.headRadii);
      // Short hair: the crown, the back and the sides above the ears; the face and forehead stay skin.
      const bool face = q.z() > 0.3 && q.y() < 0.5;
      const bool top = q.y() > 0.3;
      const bool back = q.z() < 0.15 && q.y() > -0.3;
      return (top || back) && !face ? Material::kHair : Material::kSkin;
    }
  }
  return p.material;
}

// Marching tetrahedra over a grid of signed distances: a closed, consistently oriented surface.
Mesh meshField(const std::vector<float>& field, int nx, int ny, int nz, const Vec3& origin, double step) {
  auto idx = [&](int x, int y, int z) {
    return (static_cast<std::size_t>(z) * ny + static_cast<std::size_t>(y)) * nx +
           static_cast<std::size_t>(x);
  };
  auto pos = [&](std::size_t i) {
    const int x = static_cast<int>(i % nx);
    const int y = static_cast<int>((i / nx) % ny);
    const int z = static_cast<int>(i / (static_cast<std::size_t>(nx) * ny));
    return Vec3(origin.x() + step * x, origin.y() + step * y, origin.z() + step * z);
  };
  Mesh mesh;
  std::unordered_map<std::uint64_t, std::uint32_t> edgeVertex;
  auto vertexOn = [&](std::size_t i, std::size_t j) {
    if (i > j) std::swap(i, j);
    // Tetrahedron edges join grid points that differ by 0 or +1 per axis: (lower index, axis bits) is exact.
    const std::size_t d = j - i;
    const std::size_t sx = 1, sy = static_cast<std::size_t>(nx), sz = static_cast<std::size_t>(nx) * ny;
    std::uint64_t code = 0;
    std::size_t rest = d;
    if (rest >= sz) {
      rest -= sz;
      code |= 4;
    }
    if (rest >= sy) {
      rest -= sy;
      code |= 2;
    }
    if (rest >= sx) code |= 1;
    const std::uint64_t key = static_cast<std::uint64_t>(i) * 8u + code;
    auto [it, inserted] = edgeVertex.try_emplace(key, 0);
    if (!inserted) return it->second;
    const double fi = field[i];
    const double fj = field[j];
    const double t = std::clamp(fi / (fi - fj), 0.02, 0.98);
    mesh.positions.push_back(pos(i) + t * (pos(j) - pos(i)));
    it->second = static_cast<std::uint32_t>(mesh.positions.size() - 1);
    return it->second;
  };
  // Freudenthal split of the cube into 6 tetrahedra around the 0-7 diagonal; corner bit 1 = x, 2 = y, 4 = z.
  static const int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                  {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  for (int z = 0; z + 1 < nz; ++z) {
    for (int y = 0; y + 1 < ny; ++y) {
      for (int x = 0; x + 1 < nx; ++x) {
        std::size_t corner[8];
        bool anyIn = false, anyOut = false;
        for (int c = 0; c < 8; ++c) {
          corner[c] = idx(x + (c & 1), y + ((c >> 1) & 1), z + ((c >> 2) & 1));
          (field[corner[c]] < 0 ? anyIn : anyOut) = true;
        }
        if (!anyIn || !anyOut) continue;
        for (const auto& tet : kTets) {
          std::size_t in[4], out[4];
          int nIn = 0, nOut = 0;
          for (int k = 0; k < 4; ++k) {
            const std::size_t v = corner[tet[k]];
            if (field[v] < 0)
              in[nIn++] = v;
            else
              out[nOut++] = v;
          }
          if (nIn == 0 || nOut == 0) continue;
          Vec3 inside = Vec3::Zero(), outside = Vec3::Zero();
          for (int k = 0; k < nIn; ++k)
            inside += pos(in[k]) / nIn;
          for (int k = 0; k < nOut; ++k)
            outside += pos(out[k]) / nOut;
          auto emit = [&](std::uint32_t p, std::uint32_t q, std::uint32_t r) {
            const Vec3 n =
                (mesh.positions[q] - mesh.positions[p]).cross(mesh.positions[r] - mesh.positions[p]);
            if (n.dot(outside - inside) < 0) std::swap(q, r);
            mesh.triangles.push_back(Tri(p, q, r));
          };
          if (nIn == 1 || nOut == 1) {
            const bool single = nIn == 1;
            const std::size_t apex = single ? in[0] : out[0];
            const std::size_t* others = single ? out : in;
            emit(vertexOn(apex, others[0]), vertexOn(apex, others[1]), vertexOn(apex, others[2]));
          } else {
            const std::uint32_t e00 = vertexOn(in[0], out[0]);
            const std::uint32_t e01 = vertexOn(in[0], out[1]);
            const std::uint32_t e11 = vertexOn(in[1], out[1]);
            const std::uint32_t e10 = vertexOn(in[1], out[0]);
            emit(e00, e01, e11);
            emit(e00, e11, e10);
          }
        }
      }
    }
  }
  return mesh;
}

}  // namespace

Result<SimBody> makeBuiltinBody(const BodyOptions& options) {
  if (!(options.builtinHeightMetres >= 1.2 && options.builtinHeightMetres <= 2.2)) {
    return Error(ErrorCode::kInvalidArgument, "sim.body.builtin.height must be in [1.2, 2.2] m");
  }
  if (!(options.builtinGridMetres >= 0.004 && options.builtinGridMetres <= 0.03)) {
    return Error(ErrorCode::kInvalidArgument, "sim.body.builtin.grid must be in [0.004, 0.03] m");
  }
  Model model = buildModel(options.builtinHeightMetres, options.builtinArmAbductionDeg);
  std::vector<PoseJointMap> map;
  for (const std::string& name : poseJointNames()) {
    const std::string child = name == "l_elbow" ? "l_wrist" : (name == "r_elbow" ? "r_wrist" : "");
    map.push_back({name, name, child});
  }
  STATION_ASSIGN_OR_RETURN(SkeletonPose pose,
                           poseSkeleton(model.skeleton, options.pose, map, "sim.body.pose"));
  // Bounds: every primitive's rest bounding sphere moved by its bone.
  Eigen::AlignedBox3d box;
  for (Primitive& p : model.primitives) {
    const Eigen::Affine3d& g = pose.worldFromRest(p.bone);
    p.restFromWorld = g.inverse();
    double r;
    Vec3 c;
    if (p.shape == Shape::kEllipsoid) {
      c = p.a;
      r = p.radii.maxCoeff();
    } else {
      c = 0.5 * (p.a + p.b);
      r = 0.5 * (p.b - p.a).norm() + std::max(p.ra, p.rb);
    }
    const Vec3 cw = g * c;
    p.boundCentre = cw;
    p.boundRadius = r;
    p.boundScale = p.shape == Shape::kEllipsoid ? p.radii.minCoeff() / p.radii.maxCoeff() : 1.0;
    box.extend(cw - Vec3::Constant(r));
    box.extend(cw + Vec3::Constant(r));
  }
  const double step = options.builtinGridMetres * options.builtinHeightMetres / 1.70;
  const double blend = kBlend * options.builtinHeightMetres / 1.70;
  const Vec3 origin = box.min() - Vec3::Constant(2 * step + blend);
  const Vec3 extent = box.sizes() + Vec3::Constant(4 * step + 2 * blend);
  const int nx = static_cast<int>(std::ceil(extent.x() / step)) + 1;
  const int ny = static_cast<int>(std::ceil(extent.y() / step)) + 1;
  const int nz = static_cast<int>(std::ceil(extent.z() / step)) + 1;
  // Coarse pass every kCoarse grid steps; a fine point whose nearest coarse value is far from zero keeps that
  // value: the field is 1-Lipschitz, so such points cannot be the end of a surface-crossing edge and the
  // mesh is the same as with every point evaluated (at a tenth of the cost).
  constexpr int kCoarse = 4;
  const int cnx = nx / kCoarse + 2, cny = ny / kCoarse + 2, cnz = nz / kCoarse + 2;
  std::vector<float> coarse(static_cast<std::size_t>(cnx) * cny * cnz);
  parallelFor(static_cast<std::size_t>(cnz), 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t z = begin; z < end; ++z) {
      for (int y = 0; y < cny; ++y) {
        for (int x = 0; x < cnx; ++x) {
          const Vec3 q = origin + step * kCoarse * Vec3(x, y, static_cast<double>(z));
          coarse[(z * cny + static_cast<std::size_t>(y)) * cnx + static_cast<std::size_t>(x)] =
              static_cast<float>(unionField(model.primitives, q, blend));
        }
      }
    }
  });
  const double farEnough = 2.0 * kCoarse * step;
  std::vector<float> field(static_cast<std::size_t>(nx) * ny * nz);
  parallelFor(static_cast<std::size_t>(nz), 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t z = begin; z < end; ++z) {
      for (int y = 0; y < ny; ++y) {
        for (int x = 0; x < nx; ++x) {
          const std::size_t cz = (z + kCoarse / 2) / kCoarse;
          const int cy = (y + kCoarse / 2) / kCoarse, cx = (x + kCoarse / 2) / kCoarse;
          double d = coarse[(cz * cny + static_cast<std::size_t>(cy)) * cnx + static_cast<std::size_t>(cx)];
          if (std::abs(d) <= farEnough)
            d = unionField(model.primitives, origin + step * Vec3(x, y, static_cast<double>(z)), blend);
          // No grid value may be exactly zero, or the surface could pinch through a grid point.
          if (d == 0.0) d = 1e-9;
          field[(z * ny + static_cast<std::size_t>(y)) * nx + static_cast<std::size_t>(x)] =
              static_cast<float>(d);
        }
      }
    }
  });
  SimBody body;
  body.mesh = meshField(field, nx, ny, nz, origin, step);
  // Normals from the gradient of the smooth field: the marching-tetrahedra facets would shade faceted.
  auto fieldAt = [&](const Vec3& q) { return unionField(model.primitives, q, blend); };
  body.mesh.normals.resize(body.mesh.vertexCount());
  parallelFor(body.mesh.vertexCount(), 256, [&](std::size_t begin, std::size_t end) {
    const double e = 0.25 * step;
    for (std::size_t v = begin; v < end; ++v) {
      const Vec3& q = body.mesh.positions[v];
      Vec3 g(fieldAt(q + Vec3(e, 0, 0)) - fieldAt(q - Vec3(e, 0, 0)),
             fieldAt(q + Vec3(0, e, 0)) - fieldAt(q - Vec3(0, e, 0)),
             fieldAt(q + Vec3(0, 0, e)) - fieldAt(q - Vec3(0, 0, e)));
      body.mesh.normals[v] = g.norm() > 0 ? Vec3f(g.normalized().cast<float>()) : Vec3f::UnitY();
    }
  });
  body.materials.resize(body.mesh.vertexCount());
  for (std::size_t v = 0; v < body.mesh.vertexCount(); ++v) {
    const Vec3& q = body.mesh.positions[v];
    double best = 1e9;
    const Primitive* owner = &model.primitives.front();
    for (const Primitive& p : model.primitives) {
      if (p.boundScale * ((q - p.boundCentre).norm() - p.boundRadius) >= best) continue;  // cannot be nearer
      const double d = distanceRest(p, p.restFromWorld * q);
      if (d < best) {
        best = d;
        owner = &p;
      }
    }
    body.materials[v] = materialAt(model, *owner, owner->restFromWorld * q, options.hair);
  }
  colourByMaterial(body.mesh, body.materials, false);
  for (const auto& joint : model.skeleton.joints())
    body.joints.push_back({joint.name, pose.position(joint.name)});
  body.description = "built-in visitor, " + std::to_string(options.builtinHeightMetres) + " m";
  return body;
}

}  // namespace station::sim
