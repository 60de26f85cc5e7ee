#include <map>

#include "core/fs.h"
#include "core/log.h"
#include "fitting/export/export_internal.h"
#include "fitting/export/texture_file.h"
#include "fitting/hanim/hanim.h"

namespace station::exporter {
namespace {

using detail::appendNumber;
using detail::appendRotation;
using detail::appendVec3;

// The H-Anim 1.1 node interfaces (hanim-facts.md §4, from the Web3D X3dToVrml97 PROTOs), implemented with
// the VRML97 grouping nodes so any VRML97 browser can show and animate the humanoid.
constexpr const char* kProtos = R"(PROTO Joint [
  exposedField SFVec3f    center           0 0 0
  exposedField MFNode     children         [ ]
  exposedField MFFloat    llimit           [ ]
  exposedField SFRotation limitOrientation 0 0 1 0
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFFloat    stiffness        [ 0 0 0 ]
  exposedField SFVec3f    translation      0 0 0
  exposedField MFFloat    ulimit           [ ]
] { Transform { center IS center children IS children rotation IS rotation scale IS scale
                scaleOrientation IS scaleOrientation translation IS translation } }
PROTO Segment [
  field        SFVec3f  bboxCenter       0 0 0
  field        SFVec3f  bboxSize         -1 -1 -1
  exposedField SFVec3f  centerOfMass     0 0 0
  exposedField MFNode   children         [ ]
  exposedField SFNode   coord            NULL
  exposedField MFNode   displacers       [ ]
  exposedField SFFloat  mass             0
  exposedField MFFloat  momentsOfInertia [ 0 0 0 0 0 0 0 0 0 ]
  exposedField SFString name             ""
  eventIn      MFNode   addChildren
  eventIn      MFNode   removeChildren
] { Group { addChildren IS addChildren bboxCenter IS bboxCenter bboxSize IS bboxSize
            children IS children removeChildren IS removeChildren } }
PROTO Site [
  exposedField SFVec3f    center           0 0 0
  exposedField MFNode     children         [ ]
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField SFVec3f    translation      0 0 0
  eventIn      MFNode     addChildren
  eventIn      MFNode     removeChildren
] { Transform { addChildren IS addChildren center IS center children IS children removeChildren IS removeChildren
                rotation IS rotation scale IS scale scaleOrientation IS scaleOrientation translation IS translation } }
PROTO Humanoid [
  field        SFVec3f    bboxCenter       0 0 0
  field        SFVec3f    bboxSize         -1 -1 -1
  exposedField SFVec3f    center           0 0 0
  exposedField MFNode     humanoidBody     [ ]
  exposedField MFString   info             [ ]
  exposedField MFNode     joints           [ ]
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFNode     segments         [ ]
  exposedField MFNode     sites            [ ]
  exposedField SFVec3f    translation      0 0 0
  exposedField SFString   version          "1.1"
  exposedField MFNode     viewpoints       [ ]
] { Transform { bboxCenter IS bboxCenter bboxSize IS bboxSize center IS center rotation IS rotation
                scale IS scale scaleOrientation IS scaleOrientation translation IS translation
                children [ Group { children IS viewpoints } Group { children IS humanoidBody } ] } }
)";

std::string jointDef(int joint) {
  return "hanim_" + std::string(hanim::joints()[joint].name);
}
std::string segmentDef(int joint) {
  return "hanim_" + std::string(hanim::joints()[joint].segment);
}
std::string siteDef(int site) {
  return "hanim_" + std::string(hanim::sites()[site].name) + "_site";
}

class WrlWriter {
 public:
  WrlWriter(const detail::Model& model, const SceneExportOptions& options, std::string textureUrl)
      : m_(model), options_(options), textureUrl_(std::move(textureUrl)) {
    for (std::size_t s = 0; s < m_.body->sites.size(); ++s) {
      const int site = m_.body->sites[s].site;
      sitesOfJoint_[hanim::sites()[site].joint].push_back(s);
    }
  }

  std::string run() {
    out_.reserve(m_.vertexCount() * 120);
    out_ += "#VRML V2.0 utf8\n";
    out_ += "# H-Anim 1.1 humanoid written by the booth station; generic body version ";
    out_ += std::to_string(m_.body->version);
    out_ +=
        "\n# Units metres; +Y up, faces +Z, left is +X. Skin in the default pose (every joint at "
        "identity).\n";
    out_ += kProtos;
    out_ += '\n';
    if (options_.viewpoint) writeViewpoint();
    out_ += "NavigationInfo { headlight TRUE type [ \"EXAMINE\" \"ANY\" ] }\n";
    out_ += "Background { skyColor 1 1 1 }\n";
    out_ += "DEF hanim_" + m_.name + " Humanoid {\n  name \"" + m_.name + "\"\n  version \"1.1\"\n  info [";
    for (const std::string& s : m_.info)
      out_ += "\n    \"" + detail::escapeVrmlString(s) + "\"";
    out_ += " ]\n  humanoidBody [\n";
    writeJoint(0, 2);
    out_ += "  ]\n  joints [";
    for (int j = 0; j < hanim::kJointCount; ++j)
      out_ += " USE " + jointDef(j);
    out_ += " ]\n  segments [";
    for (int j = 0; j < hanim::kJointCount; ++j)
      out_ += " USE " + segmentDef(j);
    out_ += " ]\n  sites [";
    for (const body::BodySite& s : m_.body->sites)
      out_ += " USE " + siteDef(s.site);
    out_ += " ]\n}\n";
    if (m_.clip) writeMotion(*m_.clip);
    return std::move(out_);
  }

 private:
  void indent(int depth) { out_.append(static_cast<std::size_t>(2 * depth), ' '); }

  void writeViewpoint() {
    const detail::ViewpointPlacement v = detail::frameBody(m_);
    out_ += "Viewpoint { description \"front\" position ";
    appendVec3(out_, v.position, 4);
    out_ += " fieldOfView ";
    appendNumber(out_, v.fieldOfView);
    out_ += " }\n";
  }

  void writeJoint(int joint, int depth) {
    const hanim::JointDef& d = hanim::joints()[joint];
    indent(depth);
    out_ += "DEF " + jointDef(joint) + " Joint {\n";
    indent(depth + 1);
    out_ += "name \"" + std::string(d.name) + "\"\n";
    indent(depth + 1);
    out_ += "center ";
    appendVec3(out_, m_.centres[joint]);
    out_ += "\n";
    indent(depth + 1);
    out_ += "children [\n";
    writeSegment(joint, depth + 2);
    for (int child : hanim::children(joint))
      writeJoint(child, depth + 2);
    indent(depth + 1);
    out_ += "]\n";
    indent(depth);
    out_ += "}\n";
  }

  void writeSegment(int joint, int depth) {
    const hanim::JointDef& d = hanim::joints()[joint];
    indent(depth);
    out_ += "DEF " + segmentDef(joint) + " Segment {\n";
    indent(depth + 1);
    out_ += "name \"" + std::string(d.segment) + "\"\n";
    indent(depth + 1);
    out_ += "children [\n";
    writeSegmentShape(joint, depth + 2);
    for (std::size_t s : sitesOfJoint_[joint])
      writeSite(s, depth + 2);
    indent(depth + 1);
    out_ += "]\n";
    indent(depth);
    out_ += "}\n";
  }

  void writeSite(std::size_t bodySite, int depth) {
    const int site = m_.body->sites[bodySite].site;
    indent(depth);
    out_ += "DEF " + siteDef(site) + " Site { name \"" + std::string(hanim::sites()[site].name) +
            "\" translation ";
    appendVec3(out_, m_.sitePositions[bodySite]);
    out_ += " }\n";
  }

  // The segment's triangles as one IndexedFaceSet with the coordinates of the vertices they use, in body
  // coordinates: a 1.1 humanoid moves each part rigidly with its joint.
  void writeSegmentShape(int joint, int depth) {
    const body::GenericBody& b = *m_.body;
    std::vector<std::uint32_t> triangles;
    for (std::uint32_t t = 0; t < b.triangleSegment.size(); ++t) {
      if (b.triangleSegment[t] == joint) triangles.push_back(t);
    }
    if (triangles.empty()) return;
    // Local order: the segment's own vertex list first, then any other vertex its triangles use.
    std::map<std::uint32_t, std::uint32_t> local;
    std::vector<std::uint32_t> flat;
    auto add = [&](std::uint32_t v) {
      if (local.emplace(v, static_cast<std::uint32_t>(flat.size())).second) flat.push_back(v);
    };
    for (std::uint32_t v : b.segments[joint].vertices)
      add(v);
    for (std::uint32_t t : triangles) {
      for (int c = 0; c < 3; ++c)
        add(b.skin.triangles[t][c]);
    }
    indent(depth);
    out_ += "Shape {\n";
    indent(depth + 1);
    out_ +=
        "appearance Appearance { material Material { diffuseColor 0.8 0.62 0.5 specularColor 0.1 0.1 0.1 }";
    if (m_.texture) out_ += " texture ImageTexture { url \"" + detail::escapeVrmlString(textureUrl_) + "\" }";
    out_ += " }\n";
    indent(depth + 1);
    out_ += "geometry IndexedFaceSet {\n";
    indent(depth + 2);
    out_ += "solid TRUE ccw TRUE convex TRUE creaseAngle 1.2\n";
    indent(depth + 2);
    out_ += "coord Coordinate { point [";
    for (std::size_t i = 0; i < flat.size(); ++i) {
      out_ += i ? ", " : " ";
      appendVec3(out_, m_.positions[flat[i]]);
    }
    out_ += " ] }\n";
    indent(depth + 2);
    out_ += "normal Normal { vector [";
    for (std::size_t i = 0; i < flat.size(); ++i) {
      out_ += i ? ", " : " ";
      appendVec3(out_, m_.normals[flat[i]].cast<double>(), 5);
    }
    out_ += " ] }\n";
    if (!m_.colours.empty()) {
      indent(depth + 2);
      out_ += "color Color { color [";
      for (std::size_t i = 0; i < flat.size(); ++i) {
        out_ += i ? ", " : " ";
        appendVec3(out_, m_.colours[flat[i]].cast<double>() / 255.0, 4);
      }
      out_ += " ] }\n";
    }
    indent(depth + 2);
    out_ += "coordIndex [";
    for (std::uint32_t t : triangles) {
      for (int c = 0; c < 3; ++c)
        out_ += " " + std::to_string(local[b.skin.triangles[t][c]]);
      out_ += " -1";
    }
    out_ += " ]\n";
    if (m_.texture) {
      // Per-corner UVs: the atlas seams inside a segment (contour wrap) need a second UV on one vertex.
      indent(depth + 2);
      out_ += "texCoord TextureCoordinate { point [";
      for (std::size_t k = 0; k < triangles.size(); ++k) {
        for (int c = 0; c < 3; ++c) {
          const Vec2f& uv = b.cornerUvs[3 * triangles[k] + c];
          out_ += k || c ? ", " : " ";
          appendNumber(out_, uv.x());
          out_ += ' ';
          appendNumber(out_, uv.y());
        }
      }
      out_ += " ] }\n";
      indent(depth + 2);
      out_ += "texCoordIndex [";
      for (std::size_t k = 0; k < triangles.size(); ++k) {
        for (int c = 0; c < 3; ++c)
          out_ += " " + std::to_string(3 * k + c);
        out_ += " -1";
      }
      out_ += " ]\n";
    }
    indent(depth + 1);
    out_ += "}\n";
    indent(depth);
    out_ += "}\n";
  }

  void writeKeys(const detail::Clip& clip) {
    out_ += "key [";
    for (std::size_t k = 0; k < clip.frames; ++k) {
      out_ += ' ';
      appendNumber(out_, static_cast<double>(k) / static_cast<double>(clip.frames - 1), 7);
    }
    out_ += " ]";
  }

  void writeMotion(const detail::Clip& clip) {
    out_ += "# Motion \"" + detail::escapeVrmlString(clip.name) + "\": " + std::to_string(clip.frames) +
            " frames at " + std::to_string(clip.fps) + " fps\n";
    out_ += "DEF hanim_motion_clock TimeSensor { cycleInterval ";
    appendNumber(out_, clip.duration());
    out_ += " loop TRUE }\n";
    for (const detail::RotationChannel& ch : clip.channels) {
      const std::string def = jointDef(ch.joint) + "_rotator";
      out_ += "DEF " + def + " OrientationInterpolator { ";
      writeKeys(clip);
      out_ += " keyValue [";
      for (std::size_t k = 0; k < ch.rotations.size(); ++k) {
        out_ += k ? ", " : " ";
        appendRotation(out_, ch.rotations[k]);
      }
      out_ += " ] }\n";
      out_ += "ROUTE hanim_motion_clock.fraction_changed TO " + def + ".set_fraction\n";
      out_ += "ROUTE " + def + ".value_changed TO " + jointDef(ch.joint) + ".set_rotation\n";
    }
    if (!clip.rootTranslation.empty()) {
      const std::string def = jointDef(0) + "_translator";
      out_ += "DEF " + def + " PositionInterpolator { ";
      writeKeys(clip);
      out_ += " keyValue [";
      for (std::size_t k = 0; k < clip.rootTranslation.size(); ++k) {
        out_ += k ? ", " : " ";
        appendVec3(out_, clip.rootTranslation[k]);
      }
      out_ += " ] }\n";
      out_ += "ROUTE hanim_motion_clock.fraction_changed TO " + def + ".set_fraction\n";
      out_ += "ROUTE " + def + ".value_changed TO " + jointDef(0) + ".set_translation\n";
    }
  }

  const detail::Model& m_;
  const SceneExportOptions& options_;
  std::string textureUrl_;
  std::map<int, std::vector<std::size_t>> sitesOfJoint_;
  std::string out_;
};

}  // namespace

Result<std::string> encodeWrl(const AvatarExport& avatar, const SceneExportOptions& options) {
  STATION_ASSIGN_OR_RETURN(const detail::Model model, detail::prepareModel(avatar));
  const std::string url = options.textureUrl.empty() ? std::string("avatar.png") : options.textureUrl;
  return WrlWriter(model, options, url).run();
}

Status writeWrl(const std::filesystem::path& path, const AvatarExport& avatar,
                const SceneExportOptions& options) {
  SceneExportOptions resolved = options;
  if (avatar.texture && resolved.textureUrl.empty()) resolved.textureUrl = detail::textureFileName(path);
  STATION_ASSIGN_OR_RETURN(const std::string text, encodeWrl(avatar, resolved));
  if (avatar.texture) STATION_TRY(detail::writeTextureBeside(path, resolved.textureUrl, *avatar.texture));
  STATION_TRY(writeFileAtomic(path, text));
  logger("export")->info("wrote {} ({} bytes, H-Anim 1.1)", path.string(), text.size());
  return ok();
}

}  // namespace station::exporter
