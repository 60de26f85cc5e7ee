#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

#include "fitting/export/export_internal.h"
#include "fitting/hanim/hanim.h"

namespace station::exporter {
namespace detail {
namespace {

// Rotations closer to the identity than this (radians) count as "not animated": below any viewer's precision.
constexpr double kStillAngle = 1e-7;
// Root displacements below this (m) count as "the root does not move".
constexpr double kStillTranslation = 1e-7;

bool allFinite(const std::vector<Vec3>& values) {
  return std::all_of(values.begin(), values.end(), [](const Vec3& v) { return v.allFinite(); });
}

bool validName(std::string_view name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

bool printable(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return static_cast<unsigned char>(c) >= 0x20; });
}

Result<std::optional<Clip>> makeClip(const animation::Motion& motion) {
  if (Status s = motion.check(); !s) return s.error().withContext("export: motion '" + motion.name + "'");
  if (motion.frameCount == 0) return std::optional<Clip>{};
  Clip clip;
  clip.name = motion.name;
  clip.fps = motion.fps;
  // A one-frame clip becomes a held pose of two identical frames, so interpolators have two keys.
  const bool single = motion.frameCount == 1;
  clip.frames = single ? 2 : motion.frameCount;
  auto sourceFrame = [&](std::size_t k) { return single ? 0 : k; };
  std::vector<bool> seen(hanim::kJointCount, false);
  for (std::size_t m = 0; m < motion.joints.size(); ++m) {
    const std::optional<int> joint = hanim::jointIndex(motion.joints[m]);
    if (!joint || seen[*joint]) continue;  // joints outside the LOA-2 skeleton have no node to drive
    seen[*joint] = true;
    RotationChannel channel;
    channel.joint = *joint;
    bool moves = false;
    for (std::size_t k = 0; k < clip.frames; ++k) {
      Eigen::Quaterniond q = motion.frame(sourceFrame(k))[m].normalized();
      // Neighbouring keys on the same hemisphere: glTF LINEAR and browser slerps then take the short way.
      if (!channel.rotations.empty() && channel.rotations.back().dot(q) < 0) q.coeffs() = -q.coeffs();
      moves = moves || Eigen::AngleAxisd(q).angle() > kStillAngle;
      channel.rotations.push_back(q);
    }
    if (moves) clip.channels.push_back(std::move(channel));
  }
  std::sort(clip.channels.begin(), clip.channels.end(),
            [](const RotationChannel& a, const RotationChannel& b) { return a.joint < b.joint; });
  bool rootMoves = false;
  for (std::size_t k = 0; k < clip.frames; ++k) {
    rootMoves = rootMoves || motion.rootTranslation[sourceFrame(k)].norm() > kStillTranslation;
  }
  if (rootMoves) {
    for (std::size_t k = 0; k < clip.frames; ++k)
      clip.rootTranslation.push_back(motion.rootTranslation[sourceFrame(k)]);
  }
  if (clip.empty()) return std::optional<Clip>{};
  return std::optional<Clip>{std::move(clip)};
}

}  // namespace

Result<Model> prepareModel(const AvatarExport& avatar) {
  if (!avatar.structure) {
    return Error(ErrorCode::kInvalidArgument,
                 "export: AvatarExport.structure is null; pass &buildGenericBody()");
  }
  const body::GenericBody& b = *avatar.structure;
  const std::size_t n = b.skin.vertexCount();
  if (b.jointCentres.size() != hanim::kJointCount || b.weights.size() != n ||
      b.triangleSegment.size() != b.skin.triangleCount() || b.segments.size() != hanim::kJointCount) {
    return Error(ErrorCode::kInvalidArgument,
                 "export: the generic body structure is incomplete (joints, weights, segments or triangle "
                 "segments missing); build it with buildGenericBody()");
  }
  Model model;
  model.body = &b;
  model.positions = avatar.positions.empty() ? b.skin.positions : avatar.positions;
  model.centres = avatar.jointCentres.empty() ? b.jointCentres : avatar.jointCentres;
  if (model.positions.size() != n) {
    return Error(ErrorCode::kInvalidArgument, "export: " + std::to_string(model.positions.size()) +
                                                  " positions for a generic body of " + std::to_string(n) +
                                                  " vertices (version " + std::to_string(b.version) + ")");
  }
  if (model.centres.size() != hanim::kJointCount) {
    return Error(ErrorCode::kInvalidArgument, "export: " + std::to_string(model.centres.size()) +
                                                  " joint centres, need " +
                                                  std::to_string(hanim::kJointCount));
  }
  if (!allFinite(model.positions) || !allFinite(model.centres)) {
    return Error(ErrorCode::kInvalidArgument, "export: positions or joint centres contain NaN or infinity");
  }
  if (!avatar.vertexColours.empty() && avatar.vertexColours.size() != n) {
    return Error(ErrorCode::kInvalidArgument, "export: " + std::to_string(avatar.vertexColours.size()) +
                                                  " vertex colours for " + std::to_string(n) + " vertices");
  }
  model.colours = avatar.vertexColours;
  if (avatar.texture) {
    const Image<std::uint8_t>& t = *avatar.texture;
    if (t.empty() || (t.channels() != 3 && t.channels() != 4)) {
      return Error(ErrorCode::kInvalidArgument,
                   "export: the texture must be a non-empty RGB or RGBA image (has " +
                       std::to_string(t.channels()) + " channels)");
    }
    if (b.cornerUvs.size() != 3 * b.skin.triangleCount() || !b.skin.hasUvs()) {
      return Error(ErrorCode::kInvalidArgument, "export: a texture needs the body's UVs, which are missing");
    }
    model.texture = &t;
  }
  if (!validName(avatar.name)) {
    return Error(ErrorCode::kInvalidArgument,
                 "export: humanoid name '" + avatar.name + "' must be non-empty letters, digits, '_' or '-'");
  }
  model.name = avatar.name;
  model.info.push_back("genericBodyVersion=" + std::to_string(b.version));
  model.info.push_back("humanoidVersion=station-generic-" + std::to_string(b.version));
  model.info.push_back("units=metres");
  for (const auto& [key, value] : avatar.info) {
    if (key.empty() || key.find('=') != std::string::npos || !printable(key) || !printable(value)) {
      return Error(ErrorCode::kInvalidArgument,
                   "export: info key '" + key + "' must be non-empty, without '=' or control characters");
    }
    model.info.push_back(key + "=" + value);
  }

  Mesh normalsMesh;
  normalsMesh.positions = model.positions;
  normalsMesh.triangles = b.skin.triangles;
  model.normals = computeVertexNormals(normalsMesh);
  for (Vec3f& v : model.normals) {
    const float len = v.norm();
    v = len > 0 ? Vec3f(v / len) : Vec3f(0, 1, 0);  // an isolated vertex still needs a unit normal
  }
  for (const body::BodySite& s : b.sites) {
    if (s.triangle >= b.skin.triangleCount()) {
      return Error(ErrorCode::kInvalidArgument, "export: site " + std::to_string(s.site) +
                                                    " names triangle " + std::to_string(s.triangle) +
                                                    ", out of range");
    }
    const Tri& t = b.skin.triangles[s.triangle];
    model.sitePositions.push_back(s.barycentric.x() * model.positions[t[0]] +
                                  s.barycentric.y() * model.positions[t[1]] +
                                  s.barycentric.z() * model.positions[t[2]]);
  }
  if (avatar.motion) {
    STATION_ASSIGN_OR_RETURN(model.clip, makeClip(*avatar.motion));
  }
  if (avatar.pose) {
    if (avatar.pose->frameCount != 1) {
      return Error(ErrorCode::kInvalidArgument, "export: the named pose '" + avatar.pose->name + "' has " +
                                                    std::to_string(avatar.pose->frameCount) +
                                                    " frames; a pose has exactly one");
    }
    STATION_ASSIGN_OR_RETURN(model.pose, makeClip(*avatar.pose));
  }
  return model;
}

void appendNumber(std::string& out, double value, int decimals) {
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, decimals);
  if (ec != std::errc()) {
    out += '0';
    return;
  }
  char* last = end;
  if (std::find(buffer, end, '.') != end) {
    while (last > buffer && last[-1] == '0')
      --last;
    if (last > buffer && last[-1] == '.') --last;
  }
  std::string_view text(buffer, static_cast<std::size_t>(last - buffer));
  if (text == "-0") text = "0";
  out += text;
}

void appendVec3(std::string& out, const Vec3& v, int decimals) {
  appendNumber(out, v.x(), decimals);
  out += ' ';
  appendNumber(out, v.y(), decimals);
  out += ' ';
  appendNumber(out, v.z(), decimals);
}

void appendRotation(std::string& out, const Eigen::Quaterniond& q, int decimals) {
  const Eigen::AngleAxisd aa(q.normalized());
  if (aa.angle() < 1e-12) {
    out += "0 0 1 0";
    return;
  }
  appendVec3(out, aa.axis(), decimals);
  out += ' ';
  appendNumber(out, aa.angle(), decimals);
}

std::string escapeVrmlString(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

std::string escapeXml(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '\'':
        out += "&apos;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

ViewpointPlacement frameBody(const Model& model) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : model.positions)
    box.extend(p);
  if (model.clip && !model.clip->rootTranslation.empty()) {
    // The body travels with the root; limbs reach a little further than the standing silhouette.
    Eigen::AlignedBox3d travel;
    for (const Vec3& t : model.clip->rootTranslation)
      travel.extend(t);
    box = Eigen::AlignedBox3d(box.min() + travel.min(), box.max() + travel.max());
  }
  if (model.clip) box = Eigen::AlignedBox3d(box.min() - Vec3(0.3, 0.1, 0.3), box.max() + Vec3(0.3, 0.1, 0.3));
  ViewpointPlacement v;
  const Vec3 size = box.sizes();
  v.target = box.center();
  const double halfExtent = 0.5 * std::max(size.x(), size.y()) * 1.15;
  const double distance = halfExtent / std::tan(0.5 * v.fieldOfView);
  v.position = Vec3(v.target.x(), v.target.y(), box.max().z() + distance);
  return v;
}

std::string siteName2(int site) {
  const hanim::SiteDef& d = hanim::sites()[static_cast<std::size_t>(site)];
  const std::string_view base = d.alias.empty() ? d.name : d.alias;
  const bool tip = d.name.size() > 4 && d.name.substr(d.name.size() - 4) == "_tip";
  return std::string(base) + (tip ? "_tip" : "_pt");
}

}  // namespace detail

AvatarExport genericAvatar(const animation::Motion* motion) {
  AvatarExport avatar;
  avatar.structure = &body::buildGenericBody();
  avatar.motion = motion;
  avatar.name = "generic";
  return avatar;
}

}  // namespace station::exporter
