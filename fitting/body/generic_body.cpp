#include "fitting/body/generic_body.h"

#include <nlohmann/json.hpp>

#include "fitting/body/body_internal.h"
#include "fitting/hanim/hanim.h"

namespace station::body {

const char* regionName(Region region) {
  switch (region) {
    case Region::kSkin:
      return "skin";
    case Region::kEye:
      return "eye";
    case Region::kNose:
      return "nose";
    case Region::kMouth:
      return "mouth";
    case Region::kEar:
      return "ear";
    case Region::kHand:
      return "hand";
    case Region::kFoot:
      return "foot";
  }
  return "unknown";
}

bool isFeatureSuperior(Region region) {
  return region != Region::kSkin;
}

namespace {

// The two trunk pivots (v3). The H-Anim default centres put vl5 3 cm inside the back skin and the
// sacroiliac at the front of the sacrum's depth. Linear blend skinning bending a section of area A by 90
// degrees over a weight band of half-width h changes the volume by about -A (h / 3 + d), d being how far
// the pivot sits behind the middle of the section in the bend direction: the band collapses by a third
// (chords of the arc) and a pivot at the back squeezes the belly. The defaults lost 27.5% (vl5 forward
// bend) and 14.5% (pelvis tilt) of the local volume. Both pivots are moved in depth only, so the one
// structure keeps its heights and every bone its direction:
//  - vl5 to z = +0.02, 2 cm in front of the torso's middle at its height (the skin spans z -0.109..0.109
//    at y 1.057): LBS loses 8.0%, DQS gains 7.0%.
//  - sacroiliac to z = -0.03, toward the sacrum (the pelvis spans z -0.107..0.087 at y 0.90): LBS loses
//    8.2%, DQS gains 5.5%. (Measured by tests/fitting/animation/body_skinning_test.cpp.)
void placeTrunkPivots(GenericBody& body) {
  body.jointCentres[*hanim::jointIndex("vl5")].z() = 0.02;
  body.jointCentres[*hanim::jointIndex("sacroiliac")].z() = -0.03;
}

}  // namespace

GenericBody makeGenericBody() {
  GenericBody body;
  for (const hanim::JointDef& j : hanim::joints()) {
    body.jointCentres.push_back(j.centre);
    body.jointParents.push_back(j.parent);
  }
  detail::buildGrid(body);
  placeTrunkPivots(body);
  detail::buildSeams(body);
  body.skin.normals = computeVertexNormals(body.skin);
  body.skin.groupNames.clear();
  for (const hanim::JointDef& j : hanim::joints())
    body.skin.groupNames.emplace_back(j.segment);
  body.skin.triangleGroup = body.triangleSegment;
  detail::computeWeights(body);
  detail::computeUvs(body);
  detail::attachSites(body);
  return body;
}

const GenericBody& buildGenericBody() {
  static const GenericBody body = makeGenericBody();
  return body;
}

std::string bodyStructureJson(const GenericBody& body) {
  using nlohmann::json;
  json j;
  j["generic_body_version"] = body.version;
  j["units"] = "metres";
  j["frame"] = "H-Anim: +Y up, faces +Z, left is +X, floor y=0";
  j["loa"] = hanim::kSkeletonLoa;
  j["vertex_count"] = body.skin.vertexCount();
  j["triangle_count"] = body.skin.triangleCount();
  j["skin"] = "one closed 2-manifold; each seam vertex stored once (welded); seams list per-segment copies";
  json joints = json::array();
  for (int i = 0; i < hanim::kJointCount; ++i) {
    const hanim::JointDef& d = hanim::joints()[i];
    joints.push_back(
        {{"index", i},
         {"name", d.name},
         {"alias", d.alias},
         {"parent", d.parent},
         {"loa", d.loa},
         {"segment", d.segment},
         {"segment_alias", d.segmentAlias},
         {"centre", {body.jointCentres[i].x(), body.jointCentres[i].y(), body.jointCentres[i].z()}}});
  }
  j["joints"] = joints;
  json segments = json::array();
  for (const SkinSegment& s : body.segments) {
    if (s.empty()) continue;
    const Eigen::AlignedBox2f& r = body.atlasRects[s.joint];
    segments.push_back({{"joint", s.joint},
                        {"name", hanim::joints()[s.joint].segment},
                        {"points_per_contour", s.contours.front().size()},
                        {"contours", s.contours},
                        {"caps", s.caps},
                        {"local_vertices", s.vertices},
                        {"triangle_count", s.triangles.size()},
                        {"atlas_rect", {r.min().x(), r.min().y(), r.max().x(), r.max().y()}}});
  }
  j["segments"] = segments;
  json seams = json::array();
  for (const SeamPair& p : body.seams)
    seams.push_back({p.segmentA, p.localA, p.segmentB, p.localB, p.vertex});
  j["seams_format"] = "[segmentA, localA, segmentB, localB, flatVertex]";
  j["seams"] = seams;
  json sites = json::array();
  for (const BodySite& s : body.sites) {
    const hanim::SiteDef& d = hanim::sites()[s.site];
    sites.push_back({{"name", d.name},
                     {"alias", d.alias},
                     {"segment", hanim::joints()[d.joint].segment},
                     {"position", {s.position.x(), s.position.y(), s.position.z()}},
                     {"triangle", s.triangle},
                     {"barycentric", {s.barycentric.x(), s.barycentric.y(), s.barycentric.z()}},
                     {"vertex", s.vertex}});
  }
  j["sites"] = sites;
  json vertexSegment = json::array(), vertexContour = json::array(), vertexIndex = json::array(),
       vertexRegion = json::array(), weightJoints = json::array(), weightValues = json::array();
  for (std::size_t v = 0; v < body.grid.size(); ++v) {
    vertexSegment.push_back(body.grid[v].segment);
    vertexContour.push_back(body.grid[v].contour);
    vertexIndex.push_back(body.grid[v].index);
    vertexRegion.push_back(static_cast<int>(body.regions[v]));
    weightJoints.push_back(body.weights[v].joints);
    weightValues.push_back(body.weights[v].weights);
  }
  json regions = json::array();
  for (int r = 0; r <= static_cast<int>(Region::kFoot); ++r)
    regions.push_back({{"id", r},
                       {"name", regionName(static_cast<Region>(r))},
                       {"feature_superior", isFeatureSuperior(static_cast<Region>(r))}});
  j["regions"] = regions;
  j["vertices"] = {{"segment", vertexSegment}, {"contour", vertexContour},      {"index", vertexIndex},
                   {"region", vertexRegion},   {"weight_joints", weightJoints}, {"weights", weightValues}};
  return j.dump(1);
}

}  // namespace station::body
