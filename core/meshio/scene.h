#pragma once
// Private: a small scene-graph model shared by the VRML97 and X3D readers, and its conversion to a Mesh.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/meshio/mesh_io.h"

namespace station::meshio_detail {

struct SceneNode;
using SceneNodePtr = std::shared_ptr<const SceneNode>;

// One field of a node: numbers (MF/SF numeric and booleans as 0/1) and/or child nodes.
struct SceneField {
  std::string name;
  std::size_t line = 0;             // where the value starts (1-based)
  std::vector<double> numbers;      // numeric values in file order
  std::vector<SceneNodePtr> nodes;  // SFNode / MFNode values (USE shares the pointer)
  std::string badToken;             // X3D: the first token that is not a number (empty when all parsed)
};

// A node instance: its type name (built-in or PROTO instance), DEF name and fields.
struct SceneNode {
  std::string type;
  std::string def;
  std::size_t line = 0;
  std::vector<SceneField> fields;

  // The field with this name, or nullptr.
  const SceneField* field(std::string_view fieldName) const {
    for (const SceneField& f : fields) {
      if (f.name == fieldName) return &f;
    }
    return nullptr;
  }
};

// Deepest node nesting the parsers and the traversal accept.
inline constexpr int kMaxSceneDepth = 256;
// Most node visits one traversal makes (USE can multiply a small file into a huge scene).
inline constexpr std::size_t kMaxSceneVisits = 1u << 20;

// Walks the scene from its root nodes, collecting every IndexedFaceSet / IndexedTriangleSet / TriangleSet
// with its accumulated transform; groups are named after the nearest DEF'd Shape or ancestor.
Result<Mesh> sceneToMesh(const std::vector<SceneNodePtr>& roots, const std::string& name,
                         const MeshReadLimits& limits);

}  // namespace station::meshio_detail
