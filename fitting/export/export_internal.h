#pragma once
// Private to fitting/export: the checked, resolved form of an AvatarExport shared by every writer,
// and text helpers (number formatting, escaping).

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fitting/export/export.h"

namespace station::exporter::detail {

// One animated joint: its local rotation at every clip frame (sign-continuous unit quaternions).
struct RotationChannel {
  int joint = -1;                             // LOA-2 joint index
  std::vector<Eigen::Quaterniond> rotations;  // one per clip frame
};

// The motion reduced to what the files need: animated joints only, frames at k / fps.
struct Clip {
  std::string name;                       // clip name
  double fps = 30;                        // frames per second
  std::size_t frames = 0;                 // >= 2
  std::vector<RotationChannel> channels;  // joints whose rotation is not identity at some frame
  std::vector<Vec3> rootTranslation;      // per frame (m), empty when the root never moves
  double duration() const { return static_cast<double>(frames - 1) / fps; }
  // Time of frame k in seconds.
  double time(std::size_t k) const { return static_cast<double>(k) / fps; }
  bool empty() const { return channels.empty() && rootTranslation.empty(); }
};

// Everything a writer needs, checked once.
struct Model {
  const body::GenericBody* body = nullptr;
  std::vector<Vec3> positions;                   // default-pose skin (m)
  std::vector<Vec3f> normals;                    // unit, per vertex, from the positions
  std::vector<Vec3> centres;                     // 71 joint centres (m)
  std::vector<Vec3> sitePositions;               // per body site, on the avatar's skin (m)
  std::vector<Rgb8> colours;                     // per vertex or empty
  const Image<std::uint8_t>* texture = nullptr;  // RGB or RGBA atlas, or null
  std::optional<Clip> clip;                      // the motion, when there is one that moves something
  std::optional<Clip> pose;                      // the named pose as a held two-frame clip, or none
  std::string name;                              // humanoid name
  std::vector<std::string> info;                 // "key=value" strings, generic body version first
  std::size_t vertexCount() const { return positions.size(); }
};

// Checks the avatar and resolves defaults (generic positions/centres, normals, site positions, clip).
Result<Model> prepareModel(const AvatarExport& avatar);

// Fixed-point text of `value` with at most `decimals` decimals, trailing zeros removed ("-0" -> "0").
void appendNumber(std::string& out, double value, int decimals = 6);
// "x y z" with appendNumber.
void appendVec3(std::string& out, const Vec3& v, int decimals = 6);
// An axis-angle "x y z angle" of a unit quaternion (axis 0 0 1 for the identity).
void appendRotation(std::string& out, const Eigen::Quaterniond& q, int decimals = 6);

// The text inside a VRML/X3D MFString/SFString quote: backslash and double quote escaped.
std::string escapeVrmlString(std::string_view text);
// Text safe inside a single-quoted XML attribute.
std::string escapeXml(std::string_view text);

// A Viewpoint that frames the skin and the root's travel: position (m) and the point it looks at.
struct ViewpointPlacement {
  Vec3 position = Vec3::Zero();
  Vec3 target = Vec3::Zero();
  double fieldOfView = 0.785398;  // radians, the VRML/X3D default
};
ViewpointPlacement frameBody(const Model& model);

// HAnim 2.0 site name: the feature-point alias (or the 1.1 name) with "_tip" for end effectors, else "_pt".
std::string siteName2(int site);

}  // namespace station::exporter::detail
