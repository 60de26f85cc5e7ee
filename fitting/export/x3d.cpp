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

// HAnim 2.0 names in DEFs (the Web3D convention hanim_<name>); sites carry their _pt/_tip suffix, so
// no DEF can clash with a segment of the same feature name.
std::string jointDef(int joint) {
  return "hanim_" + std::string(hanim::joints()[joint].alias);
}
std::string segmentDef(int joint) {
  return "hanim_" + std::string(hanim::joints()[joint].segmentAlias);
}
std::string siteDef(int site) {
  return "hanim_" + detail::siteName2(site);
}

class X3dWriter {
 public:
  X3dWriter(const detail::Model& model, const SceneExportOptions& options, std::string textureUrl)
      : m_(model), options_(options), textureUrl_(std::move(textureUrl)) {
    for (std::size_t s = 0; s < m_.body->sites.size(); ++s) {
      sitesOfJoint_[hanim::sites()[m_.body->sites[s].site].joint].push_back(s);
    }
    // Each joint lists the vertices it influences with their weights (vertex order).
    influenced_.resize(hanim::kJointCount);
    for (std::uint32_t v = 0; v < m_.vertexCount(); ++v) {
      const body::SkinWeights& w = m_.body->weights[v];
      for (int k = 0; k < body::kMaxInfluences; ++k) {
        if (w.joints[k] >= 0 && w.weights[k] > 0) influenced_[w.joints[k]].emplace_back(v, w.weights[k]);
      }
    }
  }

  std::string run() {
    out_.reserve(m_.vertexCount() * 110);
    out_ += "<?xml version='1.0' encoding='UTF-8'?>\n";
    out_ +=
        "<!DOCTYPE X3D PUBLIC 'ISO//Web3D//DTD X3D 4.0//EN' "
        "'https://www.web3d.org/specifications/x3d-4.0.dtd'>\n";
    out_ +=
        "<X3D profile='Immersive' version='4.0' xmlns:xsd='http://www.w3.org/2001/XMLSchema-instance' "
        "xsd:noNamespaceSchemaLocation='https://www.web3d.org/specifications/x3d-4.0.xsd'>\n";
    out_ += "<head>\n<component name='HAnim' level='1'/>\n";
    meta("title", m_.name + ".x3d");
    meta("generator", "booth station exporter");
    meta("genericBodyVersion", std::to_string(m_.body->version));
    meta("description", "HAnim 2.0 humanoid, LOA 2, one skin in the default pose; units metres");
    out_ += "</head>\n<Scene>\n";
    if (options_.viewpoint) writeViewpoint();
    out_ += "<NavigationInfo headlight='true' type='\"EXAMINE\" \"ANY\"'/>\n";
    out_ += "<Background skyColor='1 1 1'/>\n";
    out_ += "<HAnimHumanoid DEF='hanim_" + m_.name + "' name='" + m_.name +
            "' version='2.0' loa='2' skeletalConfiguration='BASIC' info='";
    for (std::size_t i = 0; i < m_.info.size(); ++i) {
      if (i) out_ += ' ';
      out_ += '"' + detail::escapeXml(detail::escapeVrmlString(m_.info[i])) + '"';
    }
    out_ += "'>\n";
    writeJoint(0, 1);
    writeSkin();
    for (int j = 0; j < hanim::kJointCount; ++j) {
      out_ += "  <HAnimJoint USE='" + jointDef(j) + "' containerField='joints'/>\n";
    }
    for (int j = 0; j < hanim::kJointCount; ++j) {
      out_ += "  <HAnimSegment USE='" + segmentDef(j) + "' containerField='segments'/>\n";
    }
    for (const body::BodySite& s : m_.body->sites) {
      out_ += "  <HAnimSite USE='" + siteDef(s.site) + "' containerField='sites'/>\n";
    }
    out_ += "</HAnimHumanoid>\n";
    if (m_.clip) writeMotion(*m_.clip);
    out_ += "</Scene>\n</X3D>\n";
    return std::move(out_);
  }

 private:
  void indent(int depth) { out_.append(static_cast<std::size_t>(2 * depth), ' '); }

  void meta(const std::string& name, const std::string& content) {
    out_ += "<meta name='" + detail::escapeXml(name) + "' content='" + detail::escapeXml(content) + "'/>\n";
  }

  void writeViewpoint() {
    const detail::ViewpointPlacement v = detail::frameBody(m_);
    out_ += "<Viewpoint description='front' position='";
    appendVec3(out_, v.position, 4);
    out_ += "' fieldOfView='";
    appendNumber(out_, v.fieldOfView);
    out_ += "'/>\n";
  }

  void writeJoint(int joint, int depth) {
    const hanim::JointDef& d = hanim::joints()[joint];
    indent(depth);
    out_ += "<HAnimJoint DEF='" + jointDef(joint) + "' name='" + std::string(d.alias) + "' center='";
    appendVec3(out_, m_.centres[joint]);
    out_ += "'";
    const auto& influenced = influenced_[joint];
    if (!influenced.empty()) {
      out_ += " skinCoordIndex='";
      for (std::size_t i = 0; i < influenced.size(); ++i) {
        if (i) out_ += ' ';
        out_ += std::to_string(influenced[i].first);
      }
      out_ += "' skinCoordWeight='";
      for (std::size_t i = 0; i < influenced.size(); ++i) {
        if (i) out_ += ' ';
        appendNumber(out_, influenced[i].second);
      }
      out_ += "'";
    }
    if (joint == 0) out_ += " containerField='skeleton'";
    out_ += ">\n";
    indent(depth + 1);
    out_ += "<HAnimSegment DEF='" + segmentDef(joint) + "' name='" + std::string(d.segmentAlias) + "'";
    const auto it = sitesOfJoint_.find(joint);
    if (it == sitesOfJoint_.end()) {
      out_ += "/>\n";
    } else {
      out_ += ">\n";
      for (std::size_t s : it->second) {
        const int site = m_.body->sites[s].site;
        indent(depth + 2);
        out_ += "<HAnimSite DEF='" + siteDef(site) + "' name='" + detail::siteName2(site) + "' translation='";
        appendVec3(out_, m_.sitePositions[s]);
        out_ += "'/>\n";
      }
      indent(depth + 1);
      out_ += "</HAnimSegment>\n";
    }
    for (int child : hanim::children(joint))
      writeJoint(child, depth + 1);
    indent(depth);
    out_ += "</HAnimJoint>\n";
  }

  // skinCoord and skinNormal are DEF'd here, before the skin Shape that USEs them (X_ITE renders nothing
  // when a USE comes first; view3dscene only deforms a coord that is the USE of skinCoord).
  void writeSkin() {
    const body::GenericBody& b = *m_.body;
    out_ += "  <Coordinate DEF='hanim_skinCoord' containerField='skinCoord' point='";
    for (std::size_t v = 0; v < m_.vertexCount(); ++v) {
      if (v) out_ += ", ";
      appendVec3(out_, m_.positions[v]);
    }
    out_ += "'/>\n";
    if (options_.skinNormals) {
      out_ += "  <Normal DEF='hanim_skinNormal' containerField='skinNormal' vector='";
      for (std::size_t v = 0; v < m_.vertexCount(); ++v) {
        if (v) out_ += ", ";
        appendVec3(out_, m_.normals[v].cast<double>(), 5);
      }
      out_ += "'/>\n";
    }
    out_ += "  <Shape containerField='skin'>\n    <Appearance>\n";
    out_ += "      <Material diffuseColor='0.8 0.62 0.5' specularColor='0.1 0.1 0.1'/>\n";
    if (m_.texture) out_ += "      <ImageTexture url='\"" + detail::escapeXml(textureUrl_) + "\"'/>\n";
    out_ +=
        "    </Appearance>\n    <IndexedFaceSet solid='true' ccw='true' convex='true' creaseAngle='1.2' "
        "coordIndex='";
    for (std::size_t t = 0; t < b.skin.triangleCount(); ++t) {
      if (t) out_ += ' ';
      const Tri& tri = b.skin.triangles[t];
      out_ += std::to_string(tri[0]) + ' ' + std::to_string(tri[1]) + ' ' + std::to_string(tri[2]) + " -1";
    }
    out_ += "'";
    if (m_.texture) {
      out_ += " texCoordIndex='";
      for (std::size_t t = 0; t < b.skin.triangleCount(); ++t) {
        if (t) out_ += ' ';
        out_ +=
            std::to_string(3 * t) + ' ' + std::to_string(3 * t + 1) + ' ' + std::to_string(3 * t + 2) + " -1";
      }
      out_ += "'";
    }
    out_ += ">\n      <Coordinate USE='hanim_skinCoord'/>\n";
    if (options_.skinNormals) out_ += "      <Normal USE='hanim_skinNormal'/>\n";
    if (!m_.colours.empty()) {
      out_ += "      <Color color='";
      for (std::size_t v = 0; v < m_.colours.size(); ++v) {
        if (v) out_ += ", ";
        appendVec3(out_, m_.colours[v].cast<double>() / 255.0, 4);
      }
      out_ += "'/>\n";
    }
    if (m_.texture) {
      out_ += "      <TextureCoordinate point='";
      for (std::size_t c = 0; c < b.cornerUvs.size(); ++c) {
        if (c) out_ += ", ";
        appendNumber(out_, b.cornerUvs[c].x());
        out_ += ' ';
        appendNumber(out_, b.cornerUvs[c].y());
      }
      out_ += "'/>\n";
    }
    out_ += "    </IndexedFaceSet>\n  </Shape>\n";
  }

  void writeKeys(const detail::Clip& clip) {
    out_ += " key='";
    for (std::size_t k = 0; k < clip.frames; ++k) {
      if (k) out_ += ' ';
      appendNumber(out_, static_cast<double>(k) / static_cast<double>(clip.frames - 1), 7);
    }
    out_ += "'";
  }

  void route(const std::string& from, const std::string& fromField, const std::string& to,
             const std::string& toField) {
    out_ += "<ROUTE fromNode='" + from + "' fromField='" + fromField + "' toNode='" + to + "' toField='" +
            toField + "'/>\n";
  }

  void writeMotion(const detail::Clip& clip) {
    out_ += "<!-- motion '" + detail::escapeXml(clip.name) + "': " + std::to_string(clip.frames) +
            " frames at " + std::to_string(clip.fps) + " fps -->\n";
    out_ += "<TimeSensor DEF='hanim_motion_clock' cycleInterval='";
    appendNumber(out_, clip.duration());
    out_ += "' loop='true'/>\n";
    for (const detail::RotationChannel& ch : clip.channels) {
      const std::string def = jointDef(ch.joint) + "_rotator";
      out_ += "<OrientationInterpolator DEF='" + def + "'";
      writeKeys(clip);
      out_ += " keyValue='";
      for (std::size_t k = 0; k < ch.rotations.size(); ++k) {
        if (k) out_ += ", ";
        appendRotation(out_, ch.rotations[k]);
      }
      out_ += "'/>\n";
      route("hanim_motion_clock", "fraction_changed", def, "set_fraction");
      route(def, "value_changed", jointDef(ch.joint), "set_rotation");
    }
    if (!clip.rootTranslation.empty()) {
      const std::string def = jointDef(0) + "_translator";
      out_ += "<PositionInterpolator DEF='" + def + "'";
      writeKeys(clip);
      out_ += " keyValue='";
      for (std::size_t k = 0; k < clip.rootTranslation.size(); ++k) {
        if (k) out_ += ", ";
        appendVec3(out_, clip.rootTranslation[k]);
      }
      out_ += "'/>\n";
      route("hanim_motion_clock", "fraction_changed", def, "set_fraction");
      route(def, "value_changed", jointDef(0), "set_translation");
    }
  }

  const detail::Model& m_;
  const SceneExportOptions& options_;
  std::string textureUrl_;
  std::map<int, std::vector<std::size_t>> sitesOfJoint_;
  std::vector<std::vector<std::pair<std::uint32_t, float>>> influenced_;
  std::string out_;
};

}  // namespace

Result<std::string> encodeX3d(const AvatarExport& avatar, const SceneExportOptions& options) {
  STATION_ASSIGN_OR_RETURN(const detail::Model model, detail::prepareModel(avatar));
  const std::string url = options.textureUrl.empty() ? std::string("avatar.png") : options.textureUrl;
  return X3dWriter(model, options, url).run();
}

Status writeX3d(const std::filesystem::path& path, const AvatarExport& avatar,
                const SceneExportOptions& options) {
  SceneExportOptions resolved = options;
  if (avatar.texture && resolved.textureUrl.empty()) resolved.textureUrl = detail::textureFileName(path);
  STATION_ASSIGN_OR_RETURN(const std::string text, encodeX3d(avatar, resolved));
  if (avatar.texture) STATION_TRY(detail::writeTextureBeside(path, resolved.textureUrl, *avatar.texture));
  STATION_TRY(writeFileAtomic(path, text));
  logger("export")->info("wrote {} ({} bytes, X3D 4 / HAnim 2.0)", path.string(), text.size());
  return ok();
}

}  // namespace station::exporter
