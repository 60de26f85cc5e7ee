#include <pugixml.hpp>

#include <algorithm>
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "core/fs.h"
#include "core/meshio/detail.h"
#include "core/meshio/mesh_io.h"
#include "core/meshio/scene.h"

namespace station {

using namespace meshio_detail;

namespace {

bool isOneOf(std::string_view type, std::initializer_list<std::string_view> names) {
  return std::find(names.begin(), names.end(), type) != names.end();
}

// The field a child element fills when it has no containerField attribute (X3D's defaults).
std::string defaultContainerField(std::string_view type) {
  if (isOneOf(type, {"IndexedFaceSet", "IndexedTriangleSet", "TriangleSet", "IndexedTriangleFanSet",
                     "IndexedTriangleStripSet", "TriangleFanSet", "TriangleStripSet", "IndexedQuadSet",
                     "QuadSet", "IndexedLineSet", "LineSet", "PointSet", "Box", "Sphere", "Cone", "Cylinder",
                     "Text", "ElevationGrid", "Extrusion"})) {
    return "geometry";
  }
  if (type == "Appearance") return "appearance";
  if (type == "Coordinate" || type == "CoordinateDouble") return "coord";
  if (type == "Color" || type == "ColorRGBA") return "color";
  if (type == "TextureCoordinate" || type == "MultiTextureCoordinate" ||
      type == "TextureCoordinateGenerator") {
    return "texCoord";
  }
  if (type == "Normal") return "normal";
  if (type.substr(0, 8) == "Metadata") return "metadata";
  return "children";
}

// Elements that never lead to geometry; their subtrees are not converted (only their DEF names noted).
bool isSkipped(std::string_view type) {
  return isOneOf(type, {"ROUTE",         "IS",
                        "ProtoDeclare",  "ExternProtoDeclare",
                        "ProtoInstance", "Script",
                        "field",         "fieldValue",
                        "Appearance",    "TimeSensor",
                        "TouchSensor",   "ProximitySensor",
                        "Viewpoint",     "NavigationInfo",
                        "WorldInfo",     "Background",
                        "Inline",        "Text",
                        "FontStyle",     "Sound",
                        "AudioClip",     "DirectionalLight",
                        "PointLight",    "SpotLight",
                        "head",          "component",
                        "meta",          "IMPORT",
                        "EXPORT"}) ||
         type.find("Interpolator") != std::string_view::npos || type.substr(0, 8) == "Metadata";
}

// X3D attribute values: numbers separated by whitespace or commas; true/false as 1/0.
void parseAttributeNumbers(std::string_view text, SceneField& field) {
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (isSpace(text[i]) || text[i] == ','))
      ++i;
    std::size_t start = i;
    while (i < text.size() && !isSpace(text[i]) && text[i] != ',')
      ++i;
    if (i == start) break;
    std::string_view token = text.substr(start, i - start);
    double value = 0;
    if (token == "true" || token == "TRUE") {
      value = 1;
    } else if (token == "false" || token == "FALSE") {
      value = 0;
    } else if (!parseDouble(token, value)) {
      std::int64_t integer = 0;
      if (!parseInt64(token, integer, true)) {
        field.numbers.clear();
        field.badToken = std::string(token.substr(0, 40));
        return;
      }
      value = static_cast<double>(integer);
    }
    field.numbers.push_back(value);
  }
}

class X3dConverter {
 public:
  X3dConverter(std::string_view data, const std::string& name) : data_(data), name_(name) {
    for (std::size_t i = 0; i < data.size(); ++i) {
      if (data[i] == '\n') lineStarts_.push_back(i + 1);
    }
  }

  Result<std::vector<SceneNodePtr>> convert() {
    pugi::xml_parse_result parsed =
        document_.load_buffer(data_.data(), data_.size(), pugi::parse_default, pugi::encoding_auto);
    if (!parsed) {
      return lineError(name_, lineOf(static_cast<std::ptrdiff_t>(parsed.offset)),
                       std::string("XML error: ") + parsed.description());
    }
    pugi::xml_node root = document_.document_element();
    if (std::string_view(root.name()) != "X3D") {
      return lineError(name_, lineOf(root.offset_debug()),
                       "not an X3D file (root element is '" + std::string(root.name()).substr(0, 40) + "')");
    }
    pugi::xml_node scene = root.child("Scene");
    if (!scene) return lineError(name_, lineOf(root.offset_debug()), "X3D file has no Scene element");
    std::vector<SceneNodePtr> roots;
    for (pugi::xml_node child = scene.first_child(); child; child = child.next_sibling()) {
      if (child.type() != pugi::node_element) continue;
      STATION_ASSIGN_OR_RETURN(SceneNodePtr node, convertElement(child, 0));
      if (node) roots.push_back(std::move(node));
    }
    return roots;
  }

 private:
  std::size_t lineOf(std::ptrdiff_t offset) const {
    if (offset < 0) return 0;
    auto it = std::upper_bound(lineStarts_.begin(), lineStarts_.end(), static_cast<std::size_t>(offset));
    return static_cast<std::size_t>(it - lineStarts_.begin()) + 1;
  }

  // Notes the DEF names inside a skipped subtree (iteratively), so a later USE of them is ignored, not
  // refused.
  void noteSkippedDefs(pugi::xml_node element) {
    std::vector<pugi::xml_node> stack{element};
    while (!stack.empty()) {
      pugi::xml_node e = stack.back();
      stack.pop_back();
      if (pugi::xml_attribute def = e.attribute("DEF")) skippedDefs_.insert(def.value());
      for (pugi::xml_node c = e.first_child(); c; c = c.next_sibling()) {
        if (c.type() == pugi::node_element) stack.push_back(c);
      }
    }
  }

  Result<SceneNodePtr> convertElement(pugi::xml_node element, int depth) {
    const std::size_t line = lineOf(element.offset_debug());
    if (depth > kMaxSceneDepth) {
      return lineError(name_, line, "elements nested deeper than " + std::to_string(kMaxSceneDepth));
    }
    std::string_view type = element.name();
    if (isSkipped(type)) {
      noteSkippedDefs(element);
      return SceneNodePtr();
    }
    if (pugi::xml_attribute use = element.attribute("USE")) {
      auto it = defs_.find(use.value());
      if (it != defs_.end()) return it->second;
      if (skippedDefs_.count(use.value())) return SceneNodePtr();
      return lineError(name_, line, "USE of undefined name '" + std::string(use.value()).substr(0, 40) + "'");
    }
    if (++elements_ > kMaxSceneVisits) return lineError(name_, line, "too many elements");
    auto node = std::make_shared<SceneNode>();
    node->type = std::string(type);
    node->line = line;
    for (pugi::xml_attribute a = element.first_attribute(); a; a = a.next_attribute()) {
      std::string_view attribute = a.name();
      if (attribute == "DEF") {
        node->def = a.value();
        continue;
      }
      if (attribute == "containerField" || attribute == "class" || attribute == "id" || attribute == "style")
        continue;
      SceneField field;
      field.name = std::string(attribute);
      field.line = line;
      parseAttributeNumbers(a.value(), field);
      node->fields.push_back(std::move(field));
    }
    for (pugi::xml_node child = element.first_child(); child; child = child.next_sibling()) {
      if (child.type() != pugi::node_element) continue;
      STATION_ASSIGN_OR_RETURN(SceneNodePtr converted, convertElement(child, depth + 1));
      if (!converted) continue;
      pugi::xml_attribute container = child.attribute("containerField");
      std::string fieldName =
          container ? std::string(container.value()) : defaultContainerField(child.name());
      SceneField* field = nullptr;
      for (SceneField& f : node->fields) {
        if (f.name == fieldName) field = &f;
      }
      if (!field) {
        node->fields.push_back(SceneField{fieldName, lineOf(child.offset_debug()), {}, {}, {}});
        field = &node->fields.back();
      }
      field->nodes.push_back(std::move(converted));
    }
    // Registered after the children, so a node cannot USE itself and the graph has no cycles.
    if (!node->def.empty()) defs_[node->def] = node;
    return SceneNodePtr(node);
  }

  std::string_view data_;
  const std::string& name_;
  std::vector<std::size_t> lineStarts_;
  pugi::xml_document document_;
  std::unordered_map<std::string, SceneNodePtr> defs_;
  std::unordered_set<std::string> skippedDefs_;
  std::size_t elements_ = 0;
};

Result<Mesh> readX3dText(std::string_view data, const std::string& name, const MeshReadLimits& limits) {
  X3dConverter converter(data, name);
  STATION_ASSIGN_OR_RETURN(std::vector<SceneNodePtr> roots, converter.convert());
  return sceneToMesh(roots, name, limits);
}

}  // namespace

Result<Mesh> readX3d(std::string_view data, const std::string& name, const MeshReadLimits& limits) {
  return guardedRead(name, [&]() -> Result<Mesh> {
    if (looksGzipped(data)) {
      STATION_ASSIGN_OR_RETURN(std::string inflated, gunzip(data, name, kMaxInflatedBytes));
      return readX3dText(inflated, name, limits);
    }
    return readX3dText(data, name, limits);
  });
}

}  // namespace station
