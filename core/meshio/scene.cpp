#include "core/meshio/scene.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "core/meshio/detail.h"

namespace station::meshio_detail {

namespace {

bool isOneOf(std::string_view type, std::initializer_list<std::string_view> names) {
  for (std::string_view n : names) {
    if (type == n) return true;
  }
  return false;
}

// Fields through which a grouping node reaches the geometry it renders. H-Anim's joints / segments /
// sites lists only repeat (USE) nodes already in the skeleton, so they are not followed.

class SceneWalker {
 public:
  SceneWalker(const std::string& name, const MeshReadLimits& limits) : name_(name), limits_(limits) {}

  Result<Mesh> run(const std::vector<SceneNodePtr>& roots) {
    for (const SceneNodePtr& root : roots) {
      if (root) STATION_TRY(visit(*root, Eigen::Affine3d::Identity(), "default", 0));
    }
    if (anyColour_) mesh_.colours.resize(mesh_.positions.size(), Rgb8(255, 255, 255));
    if (anyUv_) mesh_.uvs.resize(mesh_.positions.size(), Vec2f::Zero());
    if (mesh_.triangles.empty()) return fileError(name_, "contains no triangles");
    STATION_TRY(finishMesh(mesh_, name_));
    return std::move(mesh_);
  }

 private:
  Status numbersOf(const SceneNode& node, const SceneField* field) {
    if (field && !field->badToken.empty()) {
      return lineError(name_, field->line,
                       "bad number '" + field->badToken + "' in " + node.type + "." + field->name);
    }
    return ok();
  }

  Result<std::vector<double>> numbers(const SceneNode& node, std::string_view fieldName, std::size_t arity) {
    const SceneField* field = node.field(fieldName);
    if (!field) return std::vector<double>{};
    STATION_TRY(numbersOf(node, field));
    if (arity > 1 && field->numbers.size() % arity != 0) {
      return lineError(name_, field->line,
                       node.type + "." + std::string(fieldName) + " has " +
                           std::to_string(field->numbers.size()) + " numbers, not a multiple of " +
                           std::to_string(arity));
    }
    for (double v : field->numbers) {
      if (!std::isfinite(v)) {
        return lineError(name_, field->line,
                         node.type + "." + std::string(fieldName) + " has a value that is not finite");
      }
    }
    return field->numbers;
  }

  Result<Eigen::Vector3d> vec3(const SceneNode& node, std::string_view fieldName,
                               const Eigen::Vector3d& fallback) {
    STATION_ASSIGN_OR_RETURN(std::vector<double> v, numbers(node, fieldName, 1));
    if (v.empty()) return fallback;
    if (v.size() != 3) {
      return lineError(name_, node.field(fieldName)->line,
                       node.type + "." + std::string(fieldName) + " needs 3 numbers");
    }
    return Eigen::Vector3d(v[0], v[1], v[2]);
  }

  Result<Eigen::Quaterniond> rotation(const SceneNode& node, std::string_view fieldName) {
    STATION_ASSIGN_OR_RETURN(std::vector<double> v, numbers(node, fieldName, 1));
    if (v.empty()) return Eigen::Quaterniond::Identity();
    if (v.size() != 4) {
      return lineError(name_, node.field(fieldName)->line,
                       node.type + "." + std::string(fieldName) + " needs 4 numbers");
    }
    Eigen::Vector3d axis(v[0], v[1], v[2]);
    if (axis.norm() < 1e-12) return Eigen::Quaterniond::Identity();
    return Eigen::Quaterniond(Eigen::AngleAxisd(v[3], axis.normalized()));
  }

  // VRML97 / X3D Transform: T * C * R * SR * S * -SR * -C.
  Result<Eigen::Affine3d> localTransform(const SceneNode& node) {
    STATION_ASSIGN_OR_RETURN(Eigen::Vector3d t, vec3(node, "translation", Eigen::Vector3d::Zero()));
    STATION_ASSIGN_OR_RETURN(Eigen::Vector3d c, vec3(node, "center", Eigen::Vector3d::Zero()));
    STATION_ASSIGN_OR_RETURN(Eigen::Vector3d s, vec3(node, "scale", Eigen::Vector3d::Ones()));
    STATION_ASSIGN_OR_RETURN(Eigen::Quaterniond r, rotation(node, "rotation"));
    STATION_ASSIGN_OR_RETURN(Eigen::Quaterniond sr, rotation(node, "scaleOrientation"));
    Eigen::Affine3d m = Eigen::Affine3d::Identity();
    m.translate(t).translate(c).rotate(r).rotate(sr).scale(s).rotate(sr.inverse()).translate(-c);
    return m;
  }

  Status visitChildren(const SceneNode& node, std::initializer_list<std::string_view> fieldNames,
                       const Eigen::Affine3d& transform, const std::string& group, int depth) {
    for (std::string_view fieldName : fieldNames) {
      const SceneField* field = node.field(fieldName);
      if (!field) continue;
      for (const SceneNodePtr& child : field->nodes) {
        if (child) STATION_TRY(visit(*child, transform, group, depth + 1));
      }
    }
    return ok();
  }

  static bool hasAnyField(const SceneNode& node, std::initializer_list<std::string_view> fieldNames) {
    for (std::string_view f : fieldNames) {
      if (node.field(f)) return true;
    }
    return false;
  }

  Status visit(const SceneNode& node, const Eigen::Affine3d& parent, const std::string& parentGroup,
               int depth) {
    if (depth > kMaxSceneDepth) {
      return lineError(name_, node.line, "nodes nested deeper than " + std::to_string(kMaxSceneDepth));
    }
    if (++visits_ > kMaxSceneVisits) {
      return lineError(name_, node.line,
                       "scene expands to more than " + std::to_string(kMaxSceneVisits) +
                           " node instances (USE loops or too much instancing)");
    }
    const std::string& type = node.type;
    const std::string& group = node.def.empty() ? parentGroup : node.def;

    if (type == "Shape") {
      const SceneField* geometry = node.field("geometry");
      if (!geometry) return ok();
      for (const SceneNodePtr& g : geometry->nodes) {
        if (g) STATION_TRY(addGeometry(*g, parent, group));
      }
      return ok();
    }
    if (isOneOf(type, {"Group", "StaticGroup", "Anchor", "Collision", "Billboard", "CADLayer", "CADAssembly",
                       "CADFace", "CADPart", "Layer", "LayerSet", "HAnimSegment", "Segment"})) {
      // Billboard's view-dependent rotation and CADPart's transform are ignored except below.
      if (isOneOf(type, {"CADPart"})) {
        STATION_ASSIGN_OR_RETURN(Eigen::Affine3d local, localTransform(node));
        return visitChildren(node, {"children", "shape", "layers"}, parent * local, group, depth);
      }
      return visitChildren(node, {"children", "shape", "layers"}, parent, group, depth);
    }
    if (type == "Switch") {
      STATION_ASSIGN_OR_RETURN(std::vector<double> which, numbers(node, "whichChoice", 1));
      const SceneField* choices = node.field("choice");
      if (!choices) choices = node.field("children");
      if (!choices || which.empty() || which[0] < 0 ||
          which[0] >= static_cast<double>(choices->nodes.size())) {
        return ok();
      }
      const SceneNodePtr& chosen = choices->nodes[static_cast<std::size_t>(which[0])];
      return chosen ? visit(*chosen, parent, group, depth + 1) : ok();
    }
    if (type == "LOD") {
      // The first level is the most detailed one.
      const SceneField* levels = node.field("level");
      if (!levels) levels = node.field("children");
      if (!levels || levels->nodes.empty() || !levels->nodes.front()) return ok();
      return visit(*levels->nodes.front(), parent, group, depth + 1);
    }
    const bool transformLike =
        isOneOf(type,
                {"Transform", "HAnimHumanoid", "HAnimJoint", "HAnimSite", "Humanoid", "Joint", "Site"}) ||
        (!isKnownLeaf(type) && hasAnyField(node, {"children", "translation", "rotation", "center", "scale",
                                                  "humanoidBody", "skeleton", "skin"}));
    if (transformLike) {
      STATION_ASSIGN_OR_RETURN(Eigen::Affine3d local, localTransform(node));
      return visitChildren(node, {"children", "humanoidBody", "skeleton", "skin"}, parent * local, group,
                           depth);
    }
    // Anything else (appearance, sensors, interpolators, viewpoints, Inline, scripts) holds no mesh we can
    // use.
    return ok();
  }

  static bool isKnownLeaf(std::string_view type) {
    return isOneOf(type, {"Inline",
                          "Viewpoint",
                          "Script",
                          "TextureTransform",
                          "Appearance",
                          "Material",
                          "TimeSensor",
                          "PositionInterpolator",
                          "OrientationInterpolator",
                          "NavigationInfo",
                          "Background",
                          "WorldInfo",
                          "DirectionalLight",
                          "PointLight",
                          "SpotLight",
                          "Sound",
                          "AudioClip",
                          "ProximitySensor",
                          "TouchSensor",
                          "PlaneSensor",
                          "CylinderSensor",
                          "SphereSensor",
                          "VisibilitySensor",
                          "Fog",
                          "Text",
                          "FontStyle",
                          "IndexedLineSet",
                          "PointSet",
                          "Box",
                          "Sphere",
                          "Cone",
                          "Cylinder",
                          "ElevationGrid",
                          "Extrusion",
                          "IndexedFaceSet",
                          "IndexedTriangleSet",
                          "TriangleSet",
                          "Coordinate",
                          "Color",
                          "TextureCoordinate",
                          "Normal"});
  }

  Status checkGrowth(const SceneNode& geometry, std::size_t points, std::size_t triangles) {
    if (mesh_.positions.size() + points > limits_.maxVertices) {
      return lineError(name_, geometry.line,
                       "more than " + std::to_string(limits_.maxVertices) + " vertices");
    }
    if (mesh_.triangles.size() + triangles > limits_.maxTriangles) {
      return lineError(name_, geometry.line,
                       "more than " + std::to_string(limits_.maxTriangles) + " triangles");
    }
    return ok();
  }

  // The first node of an SFNode field, or nullptr.
  static const SceneNode* childNode(const SceneNode& node, std::string_view fieldName) {
    const SceneField* field = node.field(fieldName);
    if (!field || field->nodes.empty()) return nullptr;
    return field->nodes.front().get();
  }

  bool flag(const SceneNode& node, std::string_view fieldName, bool fallback) {
    const SceneField* field = node.field(fieldName);
    if (!field || field->numbers.empty()) return fallback;
    return field->numbers.front() != 0.0;
  }

  struct Attributes {
    std::vector<double> colours;  // r g b (or r g b a when rgba) per entry, in [0,1]
    std::size_t colourArity = 3;
    std::vector<double> texCoords;  // s t per entry
  };

  Status readAttributes(const SceneNode& geometry, Attributes& attributes) {
    if (const SceneNode* colour = childNode(geometry, "color")) {
      attributes.colourArity = colour->type == "ColorRGBA" ? 4 : 3;
      STATION_ASSIGN_OR_RETURN(attributes.colours, numbers(*colour, "color", attributes.colourArity));
    }
    if (const SceneNode* texCoord = childNode(geometry, "texCoord")) {
      STATION_ASSIGN_OR_RETURN(attributes.texCoords, numbers(*texCoord, "point", 2));
    }
    return ok();
  }

  // Appends the transformed points of one geometry instance; returns the index of its first vertex.
  std::size_t appendPoints(const std::vector<double>& points, const Eigen::Affine3d& transform) {
    std::size_t base = mesh_.positions.size();
    for (std::size_t i = 0; i + 2 < points.size(); i += 3) {
      mesh_.positions.push_back(transform * Vec3(points[i], points[i + 1], points[i + 2]));
    }
    return base;
  }

  void setColour(std::size_t vertex, const Attributes& a, std::size_t entry) {
    if (!anyColour_) {
      anyColour_ = true;
      mesh_.colours.assign(mesh_.positions.size(), Rgb8(255, 255, 255));
      colourSet_.assign(mesh_.positions.size(), 0);
    }
    if (mesh_.colours.size() < mesh_.positions.size()) {
      mesh_.colours.resize(mesh_.positions.size(), Rgb8(255, 255, 255));
      colourSet_.resize(mesh_.positions.size(), 0);
    }
    if (colourSet_[vertex]) return;
    colourSet_[vertex] = 1;
    Rgb8 c;
    for (int k = 0; k < 3; ++k) {
      double v = std::clamp(a.colours[entry * a.colourArity + k], 0.0, 1.0);
      c[k] = static_cast<std::uint8_t>(std::lround(v * 255.0));
    }
    mesh_.colours[vertex] = c;
  }

  void setUv(std::size_t vertex, const Attributes& a, std::size_t entry) {
    if (!anyUv_) {
      anyUv_ = true;
      mesh_.uvs.assign(mesh_.positions.size(), Vec2f::Zero());
      uvSet_.assign(mesh_.positions.size(), 0);
    }
    if (mesh_.uvs.size() < mesh_.positions.size()) {
      mesh_.uvs.resize(mesh_.positions.size(), Vec2f::Zero());
      uvSet_.resize(mesh_.positions.size(), 0);
    }
    if (uvSet_[vertex]) return;
    uvSet_[vertex] = 1;
    mesh_.uvs[vertex] =
        Vec2f(static_cast<float>(a.texCoords[entry * 2]), static_cast<float>(a.texCoords[entry * 2 + 1]));
  }

  Result<std::size_t> checkedIndex(double value, std::size_t count, const SceneNode& node, const char* field,
                                   const char* what) {
    if (!(value >= 0) || value >= static_cast<double>(count) || value != std::floor(value)) {
      const SceneField* f = node.field(field);
      char buffer[32];
      auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
      return lineError(name_, f ? f->line : node.line,
                       std::string(field) + " refers to " + what + " " +
                           std::string(buffer, ec == std::errc() ? ptr : buffer) + " but the " + node.type +
                           " has only " + std::to_string(count));
    }
    return static_cast<std::size_t>(value);
  }

  Status addGeometry(const SceneNode& geometry, const Eigen::Affine3d& transform, const std::string& group) {
    const bool indexedFaces = geometry.type == "IndexedFaceSet";
    const bool indexedTriangles = geometry.type == "IndexedTriangleSet";
    const bool triangleSet = geometry.type == "TriangleSet";
    if (!indexedFaces && !indexedTriangles && !triangleSet) return ok();
    const SceneNode* coord = childNode(geometry, "coord");
    if (!coord) return ok();
    STATION_ASSIGN_OR_RETURN(std::vector<double> points, numbers(*coord, "point", 3));
    const std::size_t pointCount = points.size() / 3;
    Attributes attributes;
    STATION_TRY(readAttributes(geometry, attributes));
    const std::size_t colourCount = attributes.colours.size() / attributes.colourArity;
    const std::size_t texCount = attributes.texCoords.size() / 2;
    const bool ccw = flag(geometry, "ccw", true);
    const bool colourPerVertex = flag(geometry, "colorPerVertex", true);

    // Corner lists: polygons as (start, size) into `corners`.
    std::vector<double> corners;
    struct Polygon {
      std::size_t start, size, face;  // corners[start, start + size), face number in the file
    };
    std::vector<Polygon> polygons;
    std::vector<double> colourIndex, texIndex;
    const char* indexField = indexedFaces ? "coordIndex" : "index";
    if (indexedFaces) {
      STATION_ASSIGN_OR_RETURN(corners, numbers(geometry, "coordIndex", 1));
      std::size_t start = 0;
      std::size_t face = 0;
      for (std::size_t i = 0; i <= corners.size(); ++i) {
        if (i == corners.size() || corners[i] == -1.0) {
          std::size_t size = i - start;
          if (size > limits_.maxPolygonVertices) {
            return lineError(name_, geometry.field("coordIndex")->line,
                             "polygon with " + std::to_string(size) + " corners (limit " +
                                 std::to_string(limits_.maxPolygonVertices) + ")");
          }
          // VRML ignores faces with fewer than three corners.
          if (size >= 3) polygons.push_back({start, size, face});
          if (size > 0 || i < corners.size()) ++face;
          start = i + 1;
        }
      }
      STATION_ASSIGN_OR_RETURN(colourIndex, numbers(geometry, "colorIndex", 1));
      STATION_ASSIGN_OR_RETURN(texIndex, numbers(geometry, "texCoordIndex", 1));
    } else if (indexedTriangles) {
      STATION_ASSIGN_OR_RETURN(corners, numbers(geometry, "index", 1));
      for (std::size_t i = 0; i + 2 < corners.size(); i += 3)
        polygons.push_back({i, 3, i / 3});
    } else {
      indexField = "point";
      corners.resize(pointCount - pointCount % 3);
      for (std::size_t i = 0; i < corners.size(); ++i)
        corners[i] = static_cast<double>(i);
      for (std::size_t i = 0; i + 2 < corners.size(); i += 3)
        polygons.push_back({i, 3, i / 3});
    }
    std::size_t triangleCount = 0;
    for (const Polygon& p : polygons)
      triangleCount += p.size - 2;
    STATION_TRY(checkGrowth(geometry, pointCount, triangleCount));

    const std::size_t base = appendPoints(points, transform);
    if (anyColour_) {
      mesh_.colours.resize(mesh_.positions.size(), Rgb8(255, 255, 255));
      colourSet_.resize(mesh_.positions.size(), 0);
    }
    if (anyUv_) {
      mesh_.uvs.resize(mesh_.positions.size(), Vec2f::Zero());
      uvSet_.resize(mesh_.positions.size(), 0);
    }
    const std::int32_t groupIndex = groups_.indexOf(group, mesh_);
    // A mirroring transform turns the winding over.
    const bool flip = (transform.linear().determinant() < 0) != !ccw;

    std::vector<std::uint32_t> polygon;
    for (const Polygon& p : polygons) {
      const std::size_t start = p.start, size = p.size, f = p.face;
      polygon.clear();
      for (std::size_t k = 0; k < size; ++k) {
        STATION_ASSIGN_OR_RETURN(std::size_t index,
                                 checkedIndex(corners[start + k], pointCount, geometry, indexField, "point"));
        const std::size_t vertex = base + index;
        polygon.push_back(static_cast<std::uint32_t>(vertex));
        if (colourCount > 0) {
          std::size_t entry = 0;
          if (colourPerVertex) {
            const bool own = !colourIndex.empty();
            STATION_ASSIGN_OR_RETURN(
                entry, checkedIndex(own ? (start + k < colourIndex.size() ? colourIndex[start + k] : -1.0)
                                        : corners[start + k],
                                    colourCount, geometry, own ? "colorIndex" : indexField, "colour"));
          } else {
            const bool own = !colourIndex.empty();
            STATION_ASSIGN_OR_RETURN(
                entry,
                checkedIndex(own ? (f < colourIndex.size() ? colourIndex[f] : -1.0) : static_cast<double>(f),
                             colourCount, geometry, own ? "colorIndex" : "color", "colour"));
          }
          setColour(vertex, attributes, entry);
        }
        if (texCount > 0) {
          const bool own = !texIndex.empty();
          STATION_ASSIGN_OR_RETURN(
              std::size_t entry,
              checkedIndex(
                  own ? (start + k < texIndex.size() ? texIndex[start + k] : -1.0) : corners[start + k],
                  texCount, geometry, own ? "texCoordIndex" : indexField, "texture coordinate"));
          setUv(vertex, attributes, entry);
        }
      }
      fanTriangulate(polygon.size(), [&](std::size_t a, std::size_t b, std::size_t c) {
        if (flip) std::swap(b, c);
        mesh_.triangles.emplace_back(polygon[a], polygon[b], polygon[c]);
        mesh_.triangleGroup.push_back(groupIndex);
      });
    }
    return ok();
  }

  const std::string& name_;
  const MeshReadLimits& limits_;
  std::size_t visits_ = 0;
  bool anyColour_ = false;
  bool anyUv_ = false;
  std::vector<char> colourSet_;
  std::vector<char> uvSet_;
  GroupTable groups_;
  Mesh mesh_;
};

}  // namespace

Result<Mesh> sceneToMesh(const std::vector<SceneNodePtr>& roots, const std::string& name,
                         const MeshReadLimits& limits) {
  return SceneWalker(name, limits).run(roots);
}

}  // namespace station::meshio_detail
