#include "sim/body.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/log.h"
#include "core/meshio/mesh_io.h"
#include "core/units.h"

namespace station::sim {
namespace {

// Hair on the top and back of the head, judged from the shape alone (height fractions of a standing adult).
void paintHairByShape(const Mesh& mesh, std::vector<Material>& materials) {
  const Eigen::AlignedBox3d box = boundingBox(mesh);
  const double floor = box.min().y();
  const double h = box.sizes().y();
  Vec3 centre = Vec3::Zero();
  std::size_t n = 0;
  for (const Vec3& p : mesh.positions) {
    if (p.y() - floor > 0.88 * h) {
      centre += p;
      ++n;
    }
  }
  if (n == 0) return;
  centre /= static_cast<double>(n);
  double depth = 0;
  for (const Vec3& p : mesh.positions) {
    if (p.y() - floor > 0.88 * h) depth = std::max(depth, std::abs(p.z() - centre.z()));
  }
  for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
    const Vec3& p = mesh.positions[v];
    const double y = (p.y() - floor) / h;
    if (y < 0.89) continue;
    const double zRel = depth > 0 ? (p.z() - centre.z()) / depth : 0.0;
    const bool face = zRel > 0.3 && y < 0.975;
    const bool top = y > 0.945;
    const bool back = zRel < -0.2 && y > 0.905;
    if ((top || back) && !face) materials[v] = Material::kHair;
  }
}

// Landmarks any standing body has, found from the shape: crown, heels and toe tips, nose tip.
std::vector<NamedPoint> shapeLandmarks(const Mesh& mesh) {
  std::vector<NamedPoint> out;
  if (mesh.empty()) return out;
  const Eigen::AlignedBox3d box = boundingBox(mesh);
  const double h = box.sizes().y();
  const double cx = box.center().x();
  std::size_t crown = 0, nose = 0;
  bool haveNose = false;
  std::size_t heel[2] = {0, 0}, toe[2] = {0, 0};
  bool haveFoot[2] = {false, false};
  for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
    const Vec3& p = mesh.positions[v];
    if (p.y() > mesh.positions[crown].y()) crown = v;
    if (p.y() - box.min().y() > 0.88 * h && (!haveNose || p.z() > mesh.positions[nose].z())) {
      nose = v;
      haveNose = true;
    }
    if (p.y() - box.min().y() < 0.06 * h) {
      const int side = p.x() >= cx ? 0 : 1;
      if (!haveFoot[side]) {
        heel[side] = toe[side] = v;
        haveFoot[side] = true;
      }
      if (p.z() < mesh.positions[heel[side]].z()) heel[side] = v;
      if (p.z() > mesh.positions[toe[side]].z()) toe[side] = v;
    }
  }
  out.push_back({"crown", mesh.positions[crown]});
  if (haveNose) out.push_back({"nose_tip", mesh.positions[nose]});
  const char* sideName[2] = {"l_", "r_"};
  for (int s = 0; s < 2; ++s) {
    if (!haveFoot[s]) continue;
    out.push_back({std::string(sideName[s]) + "heel", mesh.positions[heel[s]]});
    out.push_back({std::string(sideName[s]) + "toe_tip", mesh.positions[toe[s]]});
  }
  return out;
}

// Fingertips: the vertex farthest from the shoulder on the hand side, when the skeleton is known.
void addHandLandmarks(SimBody& body) {
  for (const char* pre : {"l_", "r_"}) {
    const NamedPoint* shoulder = nullptr;
    const NamedPoint* wrist = nullptr;
    for (const NamedPoint& j : body.joints) {
      if (j.name == std::string(pre) + "shoulder") shoulder = &j;
      if (j.name == std::string(pre) + "wrist") wrist = &j;
    }
    if (!shoulder || !wrist) continue;
    const Vec3 dir = (wrist->position - shoulder->position).normalized();
    double best = -1e9;
    std::size_t at = 0;
    for (std::size_t v = 0; v < body.mesh.vertexCount(); ++v) {
      const Vec3& p = body.mesh.positions[v];
      if ((p - wrist->position).norm() > 0.3) continue;
      const double along = (p - shoulder->position).dot(dir);
      if (along > best) {
        best = along;
        at = v;
      }
    }
    if (best > -1e9) body.landmarks.push_back({std::string(pre) + "hand_tip", body.mesh.positions[at]});
  }
}

Result<SimBody> loadFileBody(const BodyOptions& options) {
  const std::string file = options.path.string();
  if (file.empty()) return Error(ErrorCode::kInvalidArgument, "sim.body.path is empty: name a mesh file");
  if (!options.pose.empty()) {
    return Error(
        ErrorCode::kUnsupported,
        "sim.body.pose needs a skeleton: use sim.body.source builtin or makehuman, not a plain file (" +
            file + ")");
  }
  STATION_ASSIGN_OR_RETURN(Mesh mesh, readMesh(options.path));
  if (mesh.empty()) {
    return Error(ErrorCode::kInvalidArgument, "sim.body.path " + file + ": the file holds no triangles");
  }
  const double height = boundingBox(mesh).sizes().y();
  auto unit = resolveUnit(options.units, height);
  if (!unit)
    return unit.error().withContext("sim.body.path " + file + " (sim.body.units " + options.units + ")");
  Eigen::Affine3d scale = Eigen::Affine3d::Identity();
  scale.scale(metresPerUnit(*unit));
  transformMesh(mesh, scale);
  SimBody body;
  body.mesh = std::move(mesh);
  body.description = "file " + file + " (" + unitName(*unit) + ")";
  if (!options.texture.empty()) {
    if (!body.mesh.hasUvs()) {
      return Error(ErrorCode::kInvalidArgument,
                   "sim.body.texture " + options.texture.string() + ": the mesh " + file + " has no UVs");
    }
    STATION_ASSIGN_OR_RETURN(body.texture, readImage8(options.texture));
  }
  return body;
}

}  // namespace

const char* materialName(Material material) {
  switch (material) {
    case Material::kSkin:
      return "skin";
    case Material::kShirt:
      return "shirt";
    case Material::kTrousers:
      return "trousers";
    case Material::kShoes:
      return "shoes";
    case Material::kHair:
      return "hair";
  }
  return "unknown";
}

Vec3 placeOnFloor(Mesh& mesh, std::vector<NamedPoint>* points) {
  if (mesh.empty()) return Vec3::Zero();
  const Eigen::AlignedBox3d box = boundingBox(mesh);
  const double h = box.sizes().y();
  Eigen::AlignedBox3d feet;
  for (const Vec3& p : mesh.positions) {
    if (p.y() - box.min().y() < 0.05 * h) feet.extend(p);
  }
  const Vec3 shift(-feet.center().x(), -box.min().y(), -feet.center().z());
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  t.translate(shift);
  transformMesh(mesh, t);
  if (points) {
    for (NamedPoint& p : *points)
      p.position += shift;
  }
  return shift;
}

Status checkPersonLike(const Mesh& mesh, const std::string& what) {
  if (mesh.empty()) return Error(ErrorCode::kInvalidArgument, what + ": the mesh has no triangles");
  const Vec3 size = boundingBox(mesh).sizes();
  const double h = size.y();
  if (!(h >= 0.5 && h <= 2.5)) {
    return Error(ErrorCode::kInvalidArgument, what + ": " + std::to_string(h) +
                                                  " m tall after units; a standing person is 0.5 to 2.5 m "
                                                  "(check sim.body.units)");
  }
  if (size.z() > 0.8 * h || size.x() > 1.6 * h) {
    return Error(ErrorCode::kInvalidArgument,
                 what + ": " + std::to_string(size.x()) + " x " + std::to_string(h) + " x " +
                     std::to_string(size.z()) +
                     " m: not a person standing upright facing +Z (Y up expected)");
  }
  if (analyseEdges(mesh).closed()) {
    const double fill = std::abs(signedVolume(mesh)) / (size.x() * size.y() * size.z());
    if (fill > 0.5) {
      return Error(ErrorCode::kInvalidArgument,
                   what + ": fills " + std::to_string(static_cast<int>(100 * fill)) +
                       "% of its bounding box (a person fills 10-35%): not a person (a box or a blob?)");
    }
  }
  return ok();
}

void assignMaterialsByShape(const Mesh& mesh, bool hair, std::vector<Material>& materials) {
  materials.assign(mesh.vertexCount(), Material::kSkin);
  if (mesh.empty()) return;
  const Eigen::AlignedBox3d box = boundingBox(mesh);
  const double h = box.sizes().y();
  const double cx = box.center().x();
  for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
    const Vec3& p = mesh.positions[v];
    const double y = (p.y() - box.min().y()) / h;
    const double x = std::abs(p.x() - cx) / h;
    Material m = Material::kSkin;
    if (y < 0.045)
      m = Material::kShoes;
    else if (y < 0.52)
      m = x < 0.15 ? Material::kTrousers : Material::kSkin;
    else if (y < 0.815)
      m = (x < 0.14 || y > 0.70) ? Material::kShirt : Material::kSkin;
    materials[v] = m;
  }
  if (hair) paintHairByShape(mesh, materials);
}

Rgb8 materialColour(Material material, std::size_t vertex) {
  Eigen::Vector3i base;
  switch (material) {
    case Material::kSkin:
      base = {222, 170, 138};
      break;
    case Material::kShirt:
      base = {72, 118, 176};
      break;
    case Material::kTrousers:
      base = {70, 78, 104};
      break;
    case Material::kShoes:
      base = {46, 42, 40};
      break;
    case Material::kHair:
      base = {38, 27, 20};
      break;
  }
  // A small deterministic per-vertex variation (hash of the index), like fabric and skin texture.
  std::uint64_t x = vertex * 0x9E3779B97F4A7C15ull;
  x ^= x >> 29;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 32;
  const int delta = static_cast<int>(x % 13) - 6;
  Rgb8 out;
  for (int c = 0; c < 3; ++c)
    out[c] = static_cast<std::uint8_t>(std::clamp(base[c] + delta, 0, 255));
  return out;
}

void colourByMaterial(Mesh& mesh, const std::vector<Material>& materials, bool keepExisting) {
  if (keepExisting && mesh.hasColours()) return;
  mesh.colours.resize(mesh.vertexCount());
  for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
    mesh.colours[v] = materialColour(v < materials.size() ? materials[v] : Material::kSkin, v);
  }
}

Result<SimBody> loadBody(const BodyOptions& options) {
  SimBody body;
  std::string what;
  switch (options.source) {
    case BodySource::kBuiltin: {
      STATION_ASSIGN_OR_RETURN(body, makeBuiltinBody(options));
      what = "built-in body";
      break;
    }
    case BodySource::kMakeHuman: {
      STATION_ASSIGN_OR_RETURN(body, makeMakeHumanBody(options));
      what = "MakeHuman body in " + options.makehumanDir.string();
      if (options.hair) paintHairByShape(body.mesh, body.materials);
      break;
    }
    case BodySource::kFile: {
      STATION_ASSIGN_OR_RETURN(body, loadFileBody(options));
      what = "sim.body.path " + options.path.string();
      assignMaterialsByShape(body.mesh, options.hair, body.materials);
      break;
    }
  }
  STATION_TRY(checkPersonLike(body.mesh, what));
  placeOnFloor(body.mesh, &body.joints);
  colourByMaterial(body.mesh, body.materials, true);
  if (!body.mesh.hasNormals()) {
    body.mesh.normals = computeVertexNormals(body.mesh);
    for (Vec3f& n : body.mesh.normals) {
      if (n.norm() > 0) n.normalize();
    }
  }
  body.landmarks = shapeLandmarks(body.mesh);
  addHandLandmarks(body);
  logger("sim")->info("body: {}: {} vertices, {} triangles, {:.3f} m tall", body.description,
                      body.mesh.vertexCount(), body.mesh.triangleCount(), boundingBox(body.mesh).sizes().y());
  return body;
}

}  // namespace station::sim
