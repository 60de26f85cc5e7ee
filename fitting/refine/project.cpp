// Projection of the capture skin onto the scan along vertex normals (paper §2.2.1, Fig. 4), with gates,
// smooth blending of refused vertices and provenance.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "core/log.h"
#include "core/parallel.h"
#include "fitting/hanim/hanim.h"
#include "fitting/refine/stages.h"
#include "fitting/refine/undo_folds.h"

namespace station::refine {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kSelfClearance = 0.002f;  // self-occlusion rays start this far from their vertex (m)

Mesh skinMesh(const body::GenericBody& generic, const std::vector<Vec3>& positions) {
  Mesh m;
  m.positions = positions;
  m.triangles = generic.skin.triangles;
  m.normals = rayNormals(m);
  return m;
}

// Gauss-Seidel diffusion: every non-fixed vertex takes the mean displacement of its neighbours.
void diffuse(const std::vector<std::vector<std::uint32_t>>& nb, const std::vector<std::uint8_t>& fixed,
             int iterations, std::vector<Vec3>& d) {
  std::vector<std::uint32_t> free;
  for (std::size_t v = 0; v < d.size(); ++v)
    if (!fixed[v] && !nb[v].empty()) free.push_back(static_cast<std::uint32_t>(v));
  for (int it = 0; it < iterations; ++it) {
    double change = 0;
    for (std::uint32_t v : free) {
      Vec3 sum = Vec3::Zero();
      for (std::uint32_t n : nb[v])
        sum += d[n];
      const Vec3 next = sum / static_cast<double>(nb[v].size());
      change = std::max(change, (next - d[v]).squaredNorm());
      d[v] = next;
    }
    if (change < 1e-14) break;  // below 0.1 micrometre per pass
  }
}

// Laplacian smoothing of positions along the vertex normals only (no tangential sliding, so the grid keeps
// its place on the surface); vertices with mask 0 stay.
void smooth(const body::GenericBody& generic, const std::vector<std::vector<std::uint32_t>>& nb,
            const std::vector<std::uint8_t>& movable, int iterations, double weight, std::vector<Vec3>& p) {
  for (int it = 0; it < iterations; ++it) {
    const Mesh m = skinMesh(generic, p);
    std::vector<Vec3> next = p;
    for (std::size_t v = 0; v < p.size(); ++v) {
      if (!movable[v] || nb[v].empty()) continue;
      Vec3 sum = Vec3::Zero();
      for (std::uint32_t n : nb[v])
        sum += p[n];
      const Vec3 normal = m.normals[v].cast<double>();
      next[v] = p[v] + weight * (sum / static_cast<double>(nb[v].size()) - p[v]).dot(normal) * normal;
    }
    p.swap(next);
  }
}

enum Gate : std::uint8_t { kAccepted, kNoHit, kNormal, kConfidence, kSegment, kStep, kFeatureGate };

// See projectToScan: moves candidate vertices (not feature, untangled or refused as spikes) onto the scan
// along their current normal within options.relandDistance. A move that folds a triangle (with those of
// the triangle's other corners and their neighbours) is halved, twice at most, then undone. Returns how
// many vertices landed all the way; their gate becomes kAccepted (the half-way ones keep theirs).
template <typename FoldCheck>
Result<int> reland(const body::GenericBody& generic, const ScanIndex& scan, const RefineOptions& options,
                   const std::vector<std::vector<std::uint32_t>>& nb,
                   const std::vector<std::uint8_t>& feature, const std::vector<std::uint8_t>& touched,
                   FoldCheck& foldedTriangles, std::vector<std::uint8_t>& gate, std::vector<Vec3>& current) {
  const std::size_t n = current.size();
  const float cosGate = static_cast<float>(std::cos(options.maxNormalAngleDeg * kPi / 180.0));
  std::vector<std::uint8_t> landedOnce(n, 0);
  for (int pass = 0; pass < options.relandPasses; ++pass) {
    const Mesh m = skinMesh(generic, current);
    std::vector<std::uint32_t> cand;
    for (std::size_t v = 0; v < n; ++v)
      if (!feature[v] && (touched[v] || gate[v] == kStep) && m.normals[v].squaredNorm() > 0)
        cand.push_back(static_cast<std::uint32_t>(v));
    if (cand.empty()) break;
    std::vector<Vec3f> origins(cand.size()), dirs(cand.size());
    for (std::size_t i = 0; i < cand.size(); ++i) {
      origins[i] = current[cand[i]].cast<float>();
      dirs[i] = m.normals[cand[i]];
    }
    std::vector<Hit> hits(cand.size());
    scan.caster.nearestAlongLines(origins, dirs, static_cast<float>(options.relandDistance), hits);
    std::vector<Vec3> trial = current;
    std::vector<std::uint8_t> moved(n, 0);
    for (std::size_t i = 0; i < cand.size(); ++i) {
      const Hit& h = hits[i];
      if (!h.hit() || scan.triangleNormals[h.triangle].dot(dirs[i]) < cosGate) continue;
      if (scan.confidenceAt(h.triangle, h.u, h.v) < options.minConfidence) continue;
      trial[cand[i]] = (origins[i] + h.t * dirs[i]).cast<double>();
      moved[cand[i]] = 1;
    }
    const auto gated = std::count(moved.begin(), moved.end(), std::uint8_t{1});
    // Corners (and their moved neighbours) of triangles the move folds stay where they were. Folds the
    // skin already had before this pass are not the move's doing and do not count.
    STATION_ASSIGN_OR_RETURN(const std::vector<std::uint32_t> before, foldedTriangles(current));
    std::vector<std::uint8_t> foldedBefore(generic.skin.triangles.size(), 0);
    for (std::uint32_t tri : before)
      foldedBefore[tri] = 1;
    auto newFolds = [&](const std::vector<Vec3>& pos) -> Result<std::vector<std::uint32_t>> {
      STATION_ASSIGN_OR_RETURN(std::vector<std::uint32_t> all, foldedTriangles(pos));
      std::erase_if(all, [&](std::uint32_t tri) { return foldedBefore[tri] != 0; });
      return all;
    };
    // A move that folds is halved first (the skin gets half-way there), then undone.
    std::vector<std::uint8_t> halved(n, 0);
    for (int check = 0; check < 6; ++check) {
      STATION_ASSIGN_OR_RETURN(const std::vector<std::uint32_t> folded, newFolds(trial));
      if (folded.empty()) break;
      bool reverted = false;
      std::vector<std::uint8_t> seen(n, 0);
      for (std::uint32_t tri : folded)
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t v = generic.skin.triangles[tri][k];
          auto revert = [&](std::uint32_t u) {
            if (!moved[u] || seen[u]) return;
            seen[u] = 1;
            reverted = true;
            if (halved[u] < 2) {
              ++halved[u];
              trial[u] = current[u] + 0.5 * (trial[u] - current[u]);
              return;
            }
            moved[u] = 0;
            trial[u] = current[u];
          };
          revert(v);
          for (std::uint32_t u : nb[v])
            revert(u);
        }
      if (!reverted || check == 5) {
        // Folds halving did not remove: those folds' corners and their neighbours keep their untangled
        // place (undone all the way) and the rest of the pass lands (before, one stubborn fold dropped
        // every move of the pass: female_heavy's under-bust skin, 308 vertices half-way, stayed 10-17 mm
        // off the scan when the fused scan changed by a few tenths of a millimetre).
        STATION_TRY(
            detail::undoMovesAroundFolds(generic.skin.triangles, nb, newFolds, current, trial, moved));
        break;
      }
    }
    logger("refine")->debug(
        "re-landing pass {}: {} candidates, {} within the gates, {} moved, {} of them half-way", pass,
        cand.size(), gated, std::count(moved.begin(), moved.end(), std::uint8_t{1}),
        std::count_if(halved.begin(), halved.end(), [](std::uint8_t h) { return h > 0; }));
    int landed = 0;
    for (std::size_t v = 0; v < n; ++v)
      if (moved[v] && !halved[v]) {
        gate[v] = kAccepted;
        landedOnce[v] = 1;
        ++landed;
      }
    current.swap(trial);
    if (landed == 0) break;
  }
  return static_cast<int>(std::count(landedOnce.begin(), landedOnce.end(), 1));
}

}  // namespace

Result<std::vector<float>> scanDistances(const body::GenericBody& generic, const ScanIndex& scan,
                                         const avatar::FittedBody& fitted, double maxDistance) {
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> pos, avatar::capturePositions(generic, fitted));
  const Mesh m = skinMesh(generic, pos);
  std::vector<Vec3f> origins(pos.size());
  for (std::size_t v = 0; v < pos.size(); ++v)
    origins[v] = pos[v].cast<float>();
  std::vector<Hit> hits(pos.size());
  scan.caster.nearestAlongLines(origins, m.normals, static_cast<float>(maxDistance), hits);
  std::vector<float> out(pos.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t v = 0; v < pos.size(); ++v)
    if (hits[v].hit() && m.normals[v].squaredNorm() > 0) out[v] = hits[v].t;
  return out;
}

std::vector<Vec3f> rayNormals(const Mesh& mesh) {
  constexpr int kIterations = 3;             // rounds of averaging over the triangles around a vertex
  constexpr float kCrumpleCos = 0.9659258f;  // cos 15 degrees
  const std::vector<Vec3f> raw = computeVertexNormals(mesh);
  std::vector<Vec3f> smooth = raw;
  for (int it = 0; it < kIterations; ++it) {
    std::vector<Vec3f> sum(smooth.size(), Vec3f::Zero());
    for (const Tri& t : mesh.triangles) {
      const Vec3f corners = smooth[t[0]] + smooth[t[1]] + smooth[t[2]];
      for (int k = 0; k < 3; ++k)
        sum[t[k]] += corners;
    }
    for (std::size_t v = 0; v < sum.size(); ++v) {
      const float len = sum[v].norm();
      if (len > 0 && raw[v].squaredNorm() > 0) smooth[v] = sum[v] / len;
    }
  }
  std::vector<Vec3f> out = raw;
  for (std::size_t v = 0; v < out.size(); ++v)
    if (raw[v].dot(smooth[v]) < kCrumpleCos) out[v] = smooth[v];
  return out;
}

Result<ProjectionResult> projectToScan(const body::GenericBody& generic, const ScanIndex& scan,
                                       const RefineOptions& options, avatar::FittedBody& fitted,
                                       std::span<const Vec3> crownAnchor) {
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> photo, avatar::capturePositions(generic, fitted));
  const std::size_t n = photo.size();
  // The skull's skin (weight >= 0.7), whose unseen part keeps the photo clone's place (crownAnchor).
  std::vector<std::uint8_t> skull(n, 0);
  if (crownAnchor.size() == n)
    for (std::uint32_t v : verticesDominatedBy(generic, *hanim::jointIndex("skullbase"), 0.7f))
      skull[v] = 1;
  const auto nb = vertexNeighbours(n, generic.skin.triangles);
  const std::vector<std::uint8_t> adjacency = segmentAdjacency(generic);
  const std::vector<std::uint8_t> nearBoundary = nearSegmentBoundary(generic, 2);
  std::vector<std::uint8_t> feature(n), notFeature(n), extremity(n);
  for (std::size_t v = 0; v < n; ++v) {
    feature[v] = body::isFeatureSuperior(generic.regions[v]) ? 1 : 0;
    notFeature[v] = 1 - feature[v];
    extremity[v] = generic.regions[v] == body::Region::kHand || generic.regions[v] == body::Region::kFoot;
  }
  const float cosGate = static_cast<float>(std::cos(options.maxNormalAngleDeg * kPi / 180.0));
  const float cosExtremity = static_cast<float>(std::cos(options.extremityMaxNormalAngleDeg * kPi / 180.0));
  const int segments = hanim::kJointCount;

  ProjectionResult result;
  std::vector<Vec3> displacement(n, Vec3::Zero());  // relative to the photo-cloned capture positions
  std::vector<Vec3> current = photo;
  std::vector<std::uint8_t> gate(n, kNoHit);
  std::vector<float> t(n, 0.0f);
  for (int round = 0; round < options.projectionRounds; ++round) {
    if (round > 0)
      smooth(generic, nb, notFeature, options.smoothingIterations, options.smoothingWeight, current);
    const Mesh m = skinMesh(generic, current);
    STATION_ASSIGN_OR_RETURN(const RayCaster avatarCaster, RayCaster::build(m));
    std::vector<Vec3f> origins(n);
    for (std::size_t v = 0; v < n; ++v)
      origins[v] = current[v].cast<float>();
    std::vector<Hit> hits(n);
    scan.caster.nearestAlongLines(origins, m.normals, static_cast<float>(options.maxDistance), hits);
    std::vector<Vec3f> hitPoints(n);
    for (std::size_t v = 0; v < n; ++v)
      hitPoints[v] = hits[v].hit() ? Vec3f(origins[v] + hits[v].t * m.normals[v]) : origins[v];
    std::vector<ClosestPoint> owner(n);
    avatarCaster.closestPoints(hitPoints, std::numeric_limits<float>::infinity(), owner);
    // Self-occlusion: a ray that crosses the avatar's own skin before reaching its hit (under the chin onto
    // the chest, between arm and torso) lands on another part of the body.
    std::vector<Ray> selfRays(n);
    for (std::size_t v = 0; v < n; ++v) {
      const float sign = hits[v].t < 0 ? -1.0f : 1.0f;
      selfRays[v].origin = origins[v];
      selfRays[v].direction = sign * m.normals[v];
      selfRays[v].tNear = kSelfClearance;
      selfRays[v].tFar = hits[v].hit() ? std::max(kSelfClearance, std::abs(hits[v].t)) : kSelfClearance;
    }
    std::vector<std::uint8_t> selfHit(n, 0);
    avatarCaster.occludedBatch(selfRays, selfHit);
    for (std::size_t v = 0; v < n; ++v) {
      const Hit& h = hits[v];
      t[v] = h.t;
      if (!h.hit() || m.normals[v].squaredNorm() == 0) {
        gate[v] = kNoHit;
        continue;
      }
      if (scan.triangleNormals[h.triangle].dot(m.normals[v]) < cosGate) {
        gate[v] = kNormal;
        continue;
      }
      const float conf = scan.confidenceAt(h.triangle, h.u, h.v);
      if (conf < options.minConfidence) {
        gate[v] = kConfidence;
        continue;
      }
      if (selfHit[v] && std::abs(h.t) > kSelfClearance) {
        gate[v] = kSegment;
        continue;
      }
      const int own = generic.grid[v].segment;
      const int hitSeg = owner[v].found() ? generic.triangleSegment[owner[v].triangle] : -1;
      if (own >= 0 && hitSeg != own &&
          (hitSeg < 0 || !adjacency[own * segments + hitSeg] || !nearBoundary[v])) {
        gate[v] = kSegment;
        continue;
      }
      if (extremity[v]) {
        if (conf < options.extremityMinConfidence || std::abs(h.t) > options.extremityMaxDistance ||
            scan.triangleNormals[h.triangle].dot(m.normals[v]) < cosExtremity) {
          gate[v] = kFeatureGate;
          continue;
        }
      } else if (feature[v] &&
                 (conf < options.featureMinConfidence || std::abs(h.t) > options.featureMaxDistance)) {
        gate[v] = kFeatureGate;
        continue;
      }
      gate[v] = kAccepted;
    }
    // Spikes: an accepted distance far from the median of its accepted neighbours is a misprojection.
    std::vector<std::uint8_t> spike(n, 0);
    for (std::size_t v = 0; v < n; ++v) {
      if (gate[v] != kAccepted) continue;
      std::vector<float> around;
      for (std::uint32_t u : nb[v])
        if (gate[u] == kAccepted)
          around.push_back(t[u] +
                           static_cast<float>((current[u] - current[v]).dot(m.normals[v].cast<double>())));
      if (around.size() < 3) continue;
      std::nth_element(around.begin(), around.begin() + around.size() / 2, around.end());
      if (std::abs(t[v] - around[around.size() / 2]) > options.maxStep) spike[v] = 1;
    }
    std::vector<std::uint8_t> fixed(n, 0);
    for (std::size_t v = 0; v < n; ++v) {
      if (spike[v]) gate[v] = kStep;
      if (gate[v] == kAccepted) {
        fixed[v] = 1;
        displacement[v] = hitPoints[v].cast<double>() - photo[v];
      } else if (skull[v] && gate[v] == kNoHit) {
        // Nothing scanned there (hair): the photo clone's skull stays where the photos saw it, not where
        // alignment and the neck's posture moved it (the crown sank 3-8 mm, and the stature with it).
        fixed[v] = 1;
        displacement[v] = crownAnchor[v] - photo[v];
      }
    }
    diffuse(nb, fixed, options.blendIterations, displacement);
    for (std::size_t v = 0; v < n; ++v)
      current[v] = photo[v] + displacement[v];
    ++result.rounds;
  }
  // Denoise: accepted, surface-superior displacements averaged with their accepted neighbours.
  for (int pass = 0; pass < options.displacementSmoothing; ++pass) {
    std::vector<Vec3> next = displacement;
    for (std::size_t v = 0; v < n; ++v) {
      if (gate[v] != kAccepted || feature[v]) continue;
      Vec3 sum = displacement[v];
      int count = 1;
      for (std::uint32_t u : nb[v]) {
        if (gate[u] != kAccepted) continue;
        sum += displacement[u];
        ++count;
      }
      next[v] = sum / count;
    }
    displacement.swap(next);
  }
  for (std::size_t v = 0; v < n; ++v)
    current[v] = photo[v] + displacement[v];
  // Folds: a triangle whose normal turned against the photo-cloned one (capture pose), or whose rest
  // shape (after inverse skinning) turned against the photo clone's rest shape, refuses its corners' hits and
  // those of their neighbours; their displacement is diffused from the remaining accepted vertices. Each
  // pass grows the refused set; folds left after the last pass go back to the photo shape around them.
  // A rest shape turned against the generic body's (but not against the photo clone's) is not counted:
  // post-processing untangles those on the finished skin (fitting/post, rest folds), locally, while counted
  // here a triangle just past 90 degrees that twelve untangling steps could not straighten sent its whole
  // neighbourhood back to the photo shape (MakeHuman base: the front of the neck base 15-18 mm off a scan 2
  // mm from the truth, neck girth +10 mm; test StationSession.MakeHumanNeckBaseLandsOnTheScan).
  // Slivers do not count either: a photo-clone triangle less than kSliverAltitude high turns over for any
  // displacement that differs by that much across it, which is not a fold of the skin. Counted, the four
  // slivers fanned around MakeHuman male_average's jugular notch stayed "folded" through the twelve
  // untangling steps and the fall-back put the notch 21 mm off a perfect scan (imported file: neck girth
  // +16 mm; female_slim_tall -25 mm). Post-processing straightens any that end up turned against the
  // generic body's rest shape, with the other rest folds.
  constexpr double kSliverAltitude = 0.001;  // m
  const std::vector<Tri>& tris = generic.skin.triangles;
  STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> photoRest,
                           avatar::restFromCapture(generic, fitted, photo));
  std::vector<std::uint8_t> sliver(tris.size(), 0);
  for (std::size_t tri = 0; tri < tris.size(); ++tri)
    sliver[tri] = triangleAltitude(photo, tris[tri]) < kSliverAltitude ? 1 : 0;
  auto foldedTriangles = [&](const std::vector<Vec3>& pos) -> Result<std::vector<std::uint32_t>> {
    STATION_ASSIGN_OR_RETURN(const std::vector<Vec3> rest, avatar::restFromCapture(generic, fitted, pos));
    const std::vector<std::uint8_t> inCapture = turnedTriangles(tris, photo, pos);
    const std::vector<std::uint8_t> fromPhotoRest = turnedTriangles(tris, photoRest, rest);
    std::vector<std::uint32_t> out;
    for (std::size_t tri = 0; tri < tris.size(); ++tri)
      if ((inCapture[tri] || fromPhotoRest[tri]) && !sliver[tri])
        out.push_back(static_cast<std::uint32_t>(tri));
    return out;
  };
  // Folds are resolved in steps, each re-checking them first. Untangle: a few Jacobi steps smooth the
  // displacement (not the positions, so the skin neither shrinks nor leaves the scan) within a ring
  // around the folded triangles growing to kMaxUntangleRing; the displacement gradient across the fold
  // flattens while the skin around keeps following the scan. Folds left after kUntangleSteps fall back to
  // the photo shape within a few rings, faded back over kRampRings (the last resort that keeps the skin
  // fold-free).
  constexpr int kUntangleSteps = 12;
  constexpr int kMaxUntangleRing = 6;
  constexpr int kUntangleIterations = 5;    // Jacobi steps (weight 0.5) per untangle step
  constexpr int kFallbackSteps = 3;         // photo-shape fall-backs, core radius 2, 3, 4 rings
  constexpr int kRampRings = 6;             // rings over which a fall-back fades back to the refined shape
  std::vector<std::uint8_t> touched(n, 0);  // displacement changed by untangling or a fall-back
  for (int step = 0; step < kUntangleSteps + kFallbackSteps; ++step) {
    STATION_ASSIGN_OR_RETURN(const std::vector<std::uint32_t> folded, foldedTriangles(current));
    if (logger("refine")->should_log(spdlog::level::debug)) {  // where the folds are, per step
      std::map<std::string, int> bySegment;
      for (std::uint32_t tri : folded)
        ++bySegment[std::string(hanim::joints()[generic.triangleSegment[tri]].segment)];
      std::string text;
      for (const auto& [name, count] : bySegment)
        text += " " + name + ":" + std::to_string(count);
      logger("refine")->debug("fold step {}: {} folded triangles{}", step, folded.size(), text);
    }
    if (folded.empty()) break;
    const bool fallback = step >= kUntangleSteps;
    const int core = fallback ? 2 + (step - kUntangleSteps) : std::min(step + 1, kMaxUntangleRing);
    const int limit = fallback ? core + kRampRings : core;
    // Edge-ring distance of every vertex from the folded triangles (up to `limit`).
    const std::vector<int> ring = ringsFrom(generic.skin.triangles, folded, nb, limit);
    if (!fallback) {
      std::vector<std::uint32_t> inside;
      for (std::size_t v = 0; v < n; ++v)
        if (ring[v] >= 0 && ring[v] <= core && !nb[v].empty())
          inside.push_back(static_cast<std::uint32_t>(v));
      for (std::uint32_t v : inside)
        touched[v] = 1;
      for (int it = 0; it < kUntangleIterations; ++it) {
        std::vector<Vec3> next = displacement;
        for (std::uint32_t v : inside) {
          Vec3 sum = Vec3::Zero();
          for (std::uint32_t u : nb[v])
            sum += displacement[u];
          next[v] = 0.5 * displacement[v] + 0.5 * sum / static_cast<double>(nb[v].size());
        }
        displacement.swap(next);
      }
      // The fold's own corners no longer sit on their scan hit.
      for (std::uint32_t v : inside)
        if (ring[v] <= 1 && gate[v] == kAccepted) gate[v] = kStep;
    } else {
      for (std::size_t v = 0; v < n; ++v) {
        if (ring[v] < 0) continue;
        if (ring[v] <= core && gate[v] == kAccepted) gate[v] = kStep;
        touched[v] = 1;
        displacement[v] *= std::clamp(static_cast<double>(ring[v] - core) / kRampRings, 0.0, 1.0);
      }
    }
    for (std::size_t v = 0; v < n; ++v)
      current[v] = photo[v] + displacement[v];
  }

  // Re-landing: skin the untangling moved off the scan, and spikes, go back onto the scan along their
  // current normal where it lies within kRelandDistance, unless that folds a triangle again (then those
  // corners keep their untangled place).
  if (options.relandPasses > 0) {
    STATION_ASSIGN_OR_RETURN(result.relanded, reland(generic, scan, options, nb, feature, touched,
                                                     foldedTriangles, gate, current));
    for (std::size_t v = 0; v < n; ++v)
      displacement[v] = current[v] - photo[v];
  }
  fitted.provenance.assign(n, avatar::Provenance::kPhoto);
  for (std::size_t v = 0; v < n; ++v) {
    switch (gate[v]) {
      case kAccepted:
        ++result.accepted;
        break;
      case kNoHit:
        ++result.refusedNoHit;
        break;
      case kNormal:
        ++result.refusedNormal;
        break;
      case kConfidence:
        ++result.refusedConfidence;
        break;
      case kSegment:
        ++result.refusedSegment;
        break;
      case kStep:
        ++result.refusedStep;
        break;
      default:
        ++result.refusedFeature;
        break;
    }
    avatar::Provenance p;
    if (gate[v] == kAccepted)
      p = avatar::Provenance::kScan;
    else if (feature[v])
      p = avatar::Provenance::kFeature;
    else if (displacement[v].norm() > options.blendedThreshold)
      p = avatar::Provenance::kBlended;
    else
      p = avatar::Provenance::kPhoto;
    fitted.provenance[v] = p;
    switch (p) {
      case avatar::Provenance::kScan:
        ++result.scan;
        break;
      case avatar::Provenance::kFeature:
        ++result.feature;
        break;
      case avatar::Provenance::kBlended:
        ++result.blended;
        break;
      default:
        ++result.photo;
        break;
    }
  }
  STATION_ASSIGN_OR_RETURN(std::vector<Vec3> rest, avatar::restFromCapture(generic, fitted, current));
  fitted.restPositions = std::move(rest);
  STATION_ASSIGN_OR_RETURN(fitted.scanDistance, scanDistances(generic, scan, fitted, options.maxDistance));
  return result;
}

}  // namespace station::refine
