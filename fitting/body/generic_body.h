#pragma once
// The generic structured H-Anim body: LOA-2 skeleton + a skin built as the paper's contour grid, with
// per-vertex structure (segment, contour, index in contour, region), skin weights, a fixed UV atlas,
// a seam table and sites. Every avatar shares this structure; only positions differ.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/result.h"

namespace station::body {

// Version of the generic body's structure (vertex order, triangles, weights, UVs). Bump on any change.
// 2: new skin weights only (smoothstep bands of 2-3 limb radii across every joint from subtree fields,
//    clavicle/scapula/metacarpal weights, spine bands that keep 4 influences); positions, triangles,
//    vertex order and UVs are those of version 1.
// 3: vl5 and sacroiliac centres moved in depth (vl5 z -0.078 -> +0.02, sacroiliac 0.002 -> -0.03) and the vl5
//    weight band narrowed (2.6 -> 2.0 radii), so 90-degree trunk bends keep their volume within 10%;
//    positions, triangles, vertex order and UVs unchanged.
inline constexpr int kGenericBodyVersion = 3;
// Most joints influencing one vertex.
inline constexpr int kMaxInfluences = 4;

// What a vertex is part of; decides whether fitting trusts the scan or the photo-cloned shape there.
enum class Region : std::uint8_t {
  kSkin,   // ordinary body surface (surface-superior)
  kEye,    // eye region (feature-superior)
  kNose,   // nose (feature-superior)
  kMouth,  // lips and mouth corners (feature-superior)
  kEar,    // ear (feature-superior)
  kHand,   // palm, back of the hand and fingers (feature-superior)
  kFoot,   // foot below the ankle (feature-superior)
};
// Short stable name of a region ("skin", "eye", ...), for JSON.
const char* regionName(Region region);
// True for regions where photo features beat the range surface (face features, hands, feet).
bool isFeatureSuperior(Region region);

// Up to four joint influences of one vertex; unused slots have joint -1 and weight 0.
struct SkinWeights {
  std::array<std::int16_t, kMaxInfluences> joints{-1, -1, -1, -1};  // LOA-2 joint indices, -1 = unused
  std::array<float, kMaxInfluences> weights{0, 0, 0, 0};            // in [0,1], sum 1, descending
};

// Where a vertex sits in the grid. contour == -1 marks a cap apex (head top, fingertip, toe tip).
struct VertexGrid {
  std::int16_t segment = -1;  // owning segment = LOA-2 joint index (hanim::joints() order)
  std::int16_t contour = -1;  // contour index within the owning segment, -1 for a cap apex
  std::int16_t index = -1;    // position within that contour, 0 for a cap apex
};

// One segment's skin part: a stack of closed contours of one point count, ordered along the stack
// direction, each counter-clockwise about that direction (right-hand rule). Shared boundary contours
// appear in both neighbours (as the same flat vertices, each in its own segment's order).
struct SkinSegment {
  int joint = -1;                                    // LOA-2 joint (= segment) index
  std::vector<std::vector<std::uint32_t>> contours;  // flat vertex indices, proximal contour first
  std::vector<std::uint32_t> caps;                   // cap apex vertices closing the stack (may be empty)
  std::vector<std::uint32_t> vertices;               // local vertex index -> flat index (unique)
  std::vector<std::uint32_t> triangles;              // indices into the skin's triangles
  bool empty() const { return contours.empty(); }
};

// One pair of coincident vertices on a shared boundary: local vertex `localA` of segment A is the
// same skin vertex as `localB` of segment B (flat index `vertex`). Per-segment exports duplicate it.
struct SeamPair {
  int segmentA = -1;
  std::uint32_t localA = 0;
  int segmentB = -1;
  std::uint32_t localB = 0;
  std::uint32_t vertex = 0;  // the flat (welded) vertex index
};

// A site attached to the skin: it follows the fitted shape through its barycentric location.
struct BodySite {
  int site = -1;                    // index into hanim::sites()
  Vec3 position = Vec3::Zero();     // on the skin in the default pose (m)
  std::uint32_t triangle = 0;       // skin triangle holding the site
  Vec3 barycentric = Vec3::Zero();  // weights of the triangle's three corners (sum 1)
  std::uint32_t vertex = 0;         // nearest skin vertex (for tools that want a vertex)
};

// The generic body. The skin is one closed 2-manifold: each seam vertex is stored once (welded);
// the seam table lists where per-segment copies coincide. Flat vertex order is fixed per version.
struct GenericBody {
  int version = kGenericBodyVersion;
  std::vector<Vec3> jointCentres;             // 71 default centres (m), hanim::joints() order
  std::vector<int> jointParents;              // 71 parent indices at LOA 2 (-1 for HumanoidRoot)
  Mesh skin;                                  // positions, triangles (outward CCW), normals, uvs, groups
  std::vector<VertexGrid> grid;               // per vertex
  std::vector<Region> regions;                // per vertex
  std::vector<SkinWeights> weights;           // per vertex
  std::vector<SkinSegment> segments;          // 71 entries, index == joint index; some have no skin
  std::vector<SeamPair> seams;                // every shared vertex, once per pair of segments
  std::vector<BodySite> sites;                // one per hanim::sites() entry, same order
  std::vector<std::int32_t> triangleSegment;  // per triangle: segment (joint index) it belongs to
  // Per-corner UVs (3 per triangle) in the triangle's own segment rectangle of the atlas: the texture
  // seams (segment borders, contour wrap) are here. skin.uvs holds one UV per vertex in its owner
  // segment's rectangle; exporters that need per-vertex UVs (glTF) duplicate vertices where they differ.
  std::vector<Vec2f> cornerUvs;
  std::vector<Eigen::AlignedBox2f> atlasRects;  // per segment (71), empty box when the segment has no skin
};

// The generic body, built once on first call (thread-safe) and cached. Deterministic.
const GenericBody& buildGenericBody();
// Builds a fresh copy (same bytes every time); buildGenericBody() is the cached form of this.
GenericBody makeGenericBody();

// A JSON description of the structure: version, joints, segments (contours, point counts), seams,
// sites, regions and counts. Positions are not repeated per vertex (they are in the PLY/OBJ).
std::string bodyStructureJson(const GenericBody& body);

// What checkGenericBody found.
struct BodyCheckReport {
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::size_t boundaryEdges = 0;        // must be 0
  std::size_t nonManifoldEdges = 0;     // must be 0
  std::size_t misorientedEdges = 0;     // must be 0
  std::size_t degenerateTriangles = 0;  // must be 0
  std::size_t components = 0;           // must be 1
  double volume = 0;                    // m^3, must be > 0 (outward orientation)
  std::size_t intersectingPairs = 0;    // non-adjacent triangle pairs that intersect, must be 0
  std::size_t badContours = 0;          // wrong point count or orientation, must be 0
  std::size_t badSeams = 0;             // seam pairs that do not coincide or name wrong vertices, must be 0
  std::size_t badWeights = 0;           // vertices with invalid weights, must be 0
  std::vector<std::string> problems;    // one line per problem kind found (empty when all good)
  bool ok() const { return problems.empty(); }
};
// Checks the body: closed 2-manifold, one component, consistent outward orientation, no
// self-intersection (triangle-triangle tests on a uniform grid), contours, seams and weights.
BodyCheckReport checkGenericBody(const GenericBody& body);

// Counts intersecting pairs of triangles that share no vertex (uniform-grid broad phase).
std::size_t countSelfIntersections(const Mesh& mesh);

}  // namespace station::body
