#include "acquisition/import/scan_import.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

#include "core/log.h"
#include "core/meshio/mesh_io.h"
#include "core/units.h"

namespace station::acquisition {
namespace {

// Parses "+x", "-y", ... into a unit vector of the file frame.
std::optional<Vec3> parseDirection(const std::string& s) {
  static const std::array<std::pair<const char*, Vec3>, 8> table = {{{"+x", Vec3::UnitX()},
                                                                     {"x", Vec3::UnitX()},
                                                                     {"-x", -Vec3::UnitX()},
                                                                     {"+y", Vec3::UnitY()},
                                                                     {"-y", -Vec3::UnitY()},
                                                                     {"+z", Vec3::UnitZ()},
                                                                     {"z", Vec3::UnitZ()},
                                                                     {"-z", -Vec3::UnitZ()}}};
  for (const auto& [name, dir] : table) {
    if (s == name) return dir;
  }
  return std::nullopt;
}

// Triangle centroids and areas, the samples of every statistic below (independent of the tessellation).
struct Samples {
  std::vector<Vec3> centroid;
  std::vector<double> area;
};
Samples samplesOf(const Mesh& m) {
  Samples s;
  for (const Tri& t : m.triangles) {
    const Vec3& a = m.positions[t[0]];
    const Vec3& b = m.positions[t[1]];
    const Vec3& c = m.positions[t[2]];
    s.centroid.push_back((a + b + c) / 3.0);
    s.area.push_back(0.5 * (b - a).cross(c - a).norm());
  }
  return s;
}

// Drops pieces below minShare of the largest piece's area; errors when more than maxPieces remain.
Status dropSmallPieces(Mesh& m, const ImportOptions& o, const std::string& what) {
  const Components comps = connectedComponents(m);
  std::vector<double> area(comps.count(), 0.0);
  for (const Tri& t : m.triangles) {
    const Vec3& a = m.positions[t[0]];
    area[comps.vertexComponent[t[0]]] += 0.5 * (m.positions[t[1]] - a).cross(m.positions[t[2]] - a).norm();
  }
  const double largest = area.empty() ? 0.0 : *std::max_element(area.begin(), area.end());
  std::vector<bool> keep(comps.count());
  std::size_t kept = 0;
  for (std::size_t c = 0; c < comps.count(); ++c) {
    keep[c] = area[c] >= o.minPieceShare * largest && area[c] > 0;
    if (keep[c]) ++kept;
  }
  if (kept > o.maxPieces) {
    return Error(ErrorCode::kInvalidArgument,
                 what + ": the mesh has " + std::to_string(kept) + " separate pieces of at least " +
                     std::to_string(o.minPieceShare * 100) + "% of the largest one's area (at most " +
                     std::to_string(o.maxPieces) +
                     " allowed): it is not one scanned person; clean it up or raise scan_import.max_pieces");
  }
  std::erase_if(m.triangles, [&](const Tri& t) { return !keep[comps.vertexComponent[t[0]]]; });
  // Unreferenced vertices go too (they would move the bounding box and the feet).
  // Kept vertices keep their relative order.
  std::vector<std::uint32_t> remap(m.positions.size(), UINT32_MAX);
  for (const Tri& t : m.triangles) {
    for (int i = 0; i < 3; ++i)
      remap[t[i]] = 0;
  }
  std::vector<Vec3> positions;
  std::vector<Rgb8> colours;
  std::vector<Vec2f> uvs;
  for (std::size_t v = 0; v < remap.size(); ++v) {
    if (remap[v] == UINT32_MAX) continue;
    remap[v] = static_cast<std::uint32_t>(positions.size());
    positions.push_back(m.positions[v]);
    if (m.hasColours()) colours.push_back(m.colours[v]);
    if (m.hasUvs()) uvs.push_back(m.uvs[v]);
  }
  for (Tri& t : m.triangles) {
    for (int i = 0; i < 3; ++i)
      t[i] = remap[t[i]];
  }
  m.positions = std::move(positions);
  m.colours = std::move(colours);
  m.uvs = std::move(uvs);
  m.normals.clear();
  return ok();
}

// Facing direction (horizontal, Y-up frame, metres) estimated from the body: the shoulders span the wide
// horizontal axis, the toes point forward of the shins.
Vec3 estimateFacing(const Mesh& m, double height, const std::string& what) {
  const Samples s = samplesOf(m);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double w = 0;
  for (std::size_t i = 0; i < s.centroid.size(); ++i) {
    const Vec3& p = s.centroid[i];
    if (p.y() < 0.45 * height || p.y() > 0.8 * height) continue;
    mean += s.area[i] * Eigen::Vector2d(p.x(), p.z());
    w += s.area[i];
  }
  if (w > 0) mean /= w;
  for (std::size_t i = 0; i < s.centroid.size(); ++i) {
    const Vec3& p = s.centroid[i];
    if (p.y() < 0.45 * height || p.y() > 0.8 * height) continue;
    const Eigen::Vector2d d = Eigen::Vector2d(p.x(), p.z()) - mean;
    cov += s.area[i] * d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d depthAxis = eig.eigenvectors().col(0);  // smallest variance: front-back
  Vec3 axis(depthAxis.x(), 0, depthAxis.y());
  const auto bandMean = [&](double lo, double hi) {
    double sum = 0, a = 0;
    for (std::size_t i = 0; i < s.centroid.size(); ++i) {
      const Vec3& p = s.centroid[i];
      if (p.y() < lo || p.y() > hi) continue;
      sum += s.area[i] * p.dot(axis);
      a += s.area[i];
    }
    return a > 0 ? sum / a : 0.0;
  };
  const double feet = bandMean(-1e9, 0.035 * height);
  const double shins = bandMean(0.1 * height, 0.22 * height);
  if (std::abs(feet - shins) < 0.005) {
    logger("import")->warn("{}: cannot tell front from back by the feet; assuming the mesh faces {}", what,
                           axis.z() >= 0 ? "its +Z side" : "its -Z side");
    if (axis.z() < 0) axis = -axis;
  } else if (feet < shins) {
    axis = -axis;
  }
  return axis.normalized();
}

}  // namespace

ConfigSchema importConfigSchema() {
  const ImportOptions d;
  ConfigSchema s;
  s.addString("scan_import.path", "",
              "scanner mesh file (.ply .obj .stl .wrl .wrz .x3d) used as the range input; with no camera, "
              "photo-cloning works from views rendered of it");
  s.addEnum("scan_import.units", d.units, {"auto", "m", "dm", "cm", "mm", "in"},
            "length unit of the file; auto picks the one that makes the mesh 0.5-2.5 m tall");
  s.addEnum("scan_import.up", d.up, {"auto", "y", "z"}, "the file's up axis; auto = the longer of Y and Z");
  s.addEnum("scan_import.facing", d.facing, {"auto", "+x", "-x", "+y", "-y", "+z", "-z"},
            "direction the person faces in the file's frame; auto = from shoulders and toes");
  s.addDouble("scan_import.min_height_m", d.minHeightMetres, 0.1, 3, "m", "refuse meshes shorter than this");
  s.addDouble("scan_import.max_height_m", d.maxHeightMetres, 0.5, 5, "m", "refuse meshes taller than this");
  s.addDouble("scan_import.min_piece_share", d.minPieceShare, 0, 1, "",
              "pieces with less area than this share of the largest are dropped as debris");
  s.addInt("scan_import.max_pieces", static_cast<std::int64_t>(d.maxPieces), 1, 1000, "",
           "refuse meshes with more pieces than this (after dropping debris)");
  return s;
}

Result<ImportOptions> importOptionsFromConfig(const Config& c) {
  ImportOptions o;
  o.units = c.getString("scan_import.units");
  o.up = c.getString("scan_import.up");
  o.facing = c.getString("scan_import.facing");
  o.minHeightMetres = c.getDouble("scan_import.min_height_m");
  o.maxHeightMetres = c.getDouble("scan_import.max_height_m");
  o.minPieceShare = c.getDouble("scan_import.min_piece_share");
  o.maxPieces = static_cast<std::size_t>(c.getInt("scan_import.max_pieces"));
  if (o.maxHeightMetres <= o.minHeightMetres) {
    return Error(ErrorCode::kInvalidArgument,
                 "scan_import.max_height_m: must be above scan_import.min_height_m");
  }
  return o;
}

Result<Scan> importScan(const std::filesystem::path& path, const ImportOptions& o) {
  const std::string what = "scan import " + path.string();
  if (o.up != "auto" && o.up != "y" && o.up != "z") {
    return Error(ErrorCode::kInvalidArgument, "scan_import.up: '" + o.up + "' is not auto, y or z");
  }
  std::optional<Vec3> facingFile;
  if (o.facing != "auto") {
    facingFile = parseDirection(o.facing);
    if (!facingFile) {
      return Error(ErrorCode::kInvalidArgument,
                   "scan_import.facing: '" + o.facing + "' is not auto, +x, -x, +y, -y, +z or -z");
    }
  }
  if (o.units != "auto" && o.units != "in" && !parseUnit(o.units)) {
    return Error(ErrorCode::kInvalidArgument,
                 "scan_import.units: '" + o.units + "' is not auto, m, dm, cm, mm or in");
  }
  auto read = readMesh(path);
  if (!read) return read.error().withContext(what);
  Mesh mesh = std::move(*read);
  removeDegenerateTriangles(mesh, 0.0);
  if (mesh.triangles.empty()) {
    return Error(ErrorCode::kInvalidArgument,
                 what + ": the file holds no triangles (an empty or point-only scan)");
  }
  STATION_TRY(dropSmallPieces(mesh, o, what));
  mesh.normals.clear();

  // Up axis and upright check (on the referenced vertices only).
  Eigen::AlignedBox3d box;
  for (const Tri& t : mesh.triangles) {
    for (int i = 0; i < 3; ++i)
      box.extend(mesh.positions[t[i]]);
  }
  const Vec3 ext = box.sizes();
  const int up = o.up == "y" ? 1 : (o.up == "z" ? 2 : (ext.y() >= ext.z() ? 1 : 2));
  const char* axisName[3] = {"X", "Y", "Z"};
  for (int a = 0; a < 3; ++a) {
    if (a != up && ext[a] > ext[up]) {
      return Error(ErrorCode::kInvalidArgument,
                   what + ": the mesh is " + std::to_string(ext[a]) + " long along file " + axisName[a] +
                       " but only " + std::to_string(ext[up]) + " along its up axis " + axisName[up] +
                       ": a lying or fallen person cannot be fitted; set scan_import.up (y or z) or re-scan "
                       "standing");
    }
  }
  // Units.
  double scale = 0.0254;
  if (o.units != "in") {
    auto unit = resolveUnit(o.units, ext[up]);
    if (!unit) return unit.error().withContext(what + " (scan_import.units)");
    scale = metresPerUnit(*unit);
  }
  const double height = ext[up] * scale;
  if (height < o.minHeightMetres || height > o.maxHeightMetres) {
    return Error(ErrorCode::kInvalidArgument, what + ": the mesh is " + std::to_string(height) +
                                                  " m tall in " + o.units + " units, outside " +
                                                  std::to_string(o.minHeightMetres) + "-" +
                                                  std::to_string(o.maxHeightMetres) + " m (too " +
                                                  (height < o.minHeightMetres ? "small" : "large") +
                                                  " for a standing person); check scan_import.units");
  }
  // File frame -> Y up (file +Z -> +Y and file -Y -> +Z when Z is up), metres.
  Eigen::Matrix3d toYUp = Eigen::Matrix3d::Identity();
  if (up == 2) toYUp << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  Eigen::Affine3d transform = Eigen::Affine3d::Identity();
  transform.linear() = scale * toYUp;
  transformMesh(mesh, transform);

  // Facing -> +Z by a rotation about Y.
  Vec3 facing;
  if (facingFile) {
    facing = toYUp * *facingFile;
    if (std::abs(facing.y()) > 0.5) {
      return Error(
          ErrorCode::kInvalidArgument,
          "scan_import.facing: '" + o.facing + "' is the up axis; the facing direction must be horizontal");
    }
  } else {
    box = boundingBox(mesh);
    Mesh shifted = mesh;
    transformMesh(shifted, Eigen::Affine3d(Eigen::Translation3d(0, -box.min().y(), 0)));
    facing = estimateFacing(shifted, height, what);
  }
  const double angle = std::atan2(facing.x(), facing.z());
  transformMesh(mesh, Eigen::Affine3d(Eigen::AngleAxisd(-angle, Vec3::UnitY())));

  // Floor at y = 0, origin between the feet (centre of the feet band's horizontal extent).
  box = boundingBox(mesh);
  Eigen::AlignedBox3d feet;
  for (const Vec3& p : mesh.positions) {
    if (p.y() <= box.min().y() + 0.05 * height) feet.extend(p);
  }
  const Vec3 centre = feet.isEmpty() ? box.center() : feet.center();
  transformMesh(mesh, Eigen::Affine3d(Eigen::Translation3d(-centre.x(), -box.min().y(), -centre.z())));

  Scan scan;
  scan.mesh = std::move(mesh);
  scan.mesh.normals = computeVertexNormals(scan.mesh);
  scan.confidence.assign(scan.mesh.vertexCount(), 1.0f);
  scan.viewCount.assign(scan.mesh.vertexCount(), 1);
  logger("import")->info("{}: {} vertices, {} triangles, {:.3f} m tall, up {}, facing {}", what,
                         scan.mesh.vertexCount(), scan.mesh.triangleCount(), height, axisName[up], o.facing);
  return scan;
}

}  // namespace station::acquisition
