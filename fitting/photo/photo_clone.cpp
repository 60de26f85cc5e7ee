// photoClone: silhouettes -> features (with operator overrides) -> posture -> rough fit -> fine contour
// fit -> face refinement -> texture.
#include "fitting/photo/photo_clone.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "core/log.h"
#include "core/parallel.h"
#include "fitting/hanim/hanim.h"
#include "fitting/photo/hand_fit.h"
#include "fitting/photo/head_fit.h"
#include "fitting/photo/plane_features.h"
#include "fitting/photo/posture.h"
#include "fitting/photo/shape_fit.h"
#include "fitting/photo/shoulder_fit.h"
#include "fitting/photo/silhouette.h"
#include "fitting/photo/texture.h"
#include "fitting/photo/view_checks.h"

namespace station::photo {
namespace {

// An arm the posture finds closer than this to the body (degrees of abduction) gets a warning.
constexpr double kArmsCloseDeg = 12.0;

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// Plane point (h, y) -> pixel of the view.
Eigen::Vector2d toPixel(const CameraModel& cam, const PlaneMask& plane, const Eigen::Vector2d& hy) {
  auto p = cam.project(plane.world(hy.x(), hy.y()));
  return p ? *p : Eigen::Vector2d(-1, -1);
}

// Pixel -> plane point: the camera ray through the pixel meets the plane.
std::optional<Eigen::Vector2d> toPlane(const CameraModel& cam, const PlaneMask& plane,
                                       const Eigen::Vector2d& px) {
  const Eigen::Vector3d o = cam.centreWorld(), d = cam.rayWorld(px);
  const int k = plane.axis == 0 ? 2 : 0;
  if (std::abs(d[k]) < 1e-9) return std::nullopt;
  const double t = (plane.offset - o[k]) / d[k];
  if (t <= 0) return std::nullopt;
  const Eigen::Vector3d p = o + t * d;
  return plane.axis == 0 ? Eigen::Vector2d(p.x(), p.y()) : Eigen::Vector2d(p.z(), p.y());
}

// Plane features -> pixel features of a view, then operator points replace them (and come back as plane
// features, so the fit uses what the operator placed).
std::vector<PlaneFeature> mergeView(const std::string& view, const CameraModel& cam, const PlaneMask& plane,
                                    const std::vector<PlaneFeature>& detected, const Features* op,
                                    Features& out) {
  ViewFeatures& vf = out.view(view);
  std::vector<PlaneFeature> merged = detected;
  for (const PlaneFeature& f : detected)
    vf.set({f.name, toPixel(cam, plane, f.hy), f.confidence, FeatureSource::kAuto});
  const ViewFeatures* ov = op ? op->find(view) : nullptr;
  if (!ov) return merged;
  for (const FeaturePoint& p : ov->points) {
    if (p.source != FeatureSource::kOperator) continue;
    auto hy = toPlane(cam, plane, p.pixel);
    if (!hy) continue;
    vf.set({p.name, p.pixel, 1.0, FeatureSource::kOperator});
    bool found = false;
    for (PlaneFeature& f : merged) {
      if (f.name == p.name) {
        f.hy = *hy;
        f.confidence = 1.0;
        found = true;
      }
    }
    if (!found) merged.push_back({p.name, *hy, 1.0});
  }
  return merged;
}

Mesh skinMesh(const body::GenericBody& generic, std::vector<Vec3> positions) {
  Mesh m;
  m.positions = std::move(positions);
  m.triangles = generic.skin.triangles;
  return m;
}

const int kTrunk[] = {1, 14, 15, 16, 17, 18, 19, 20, 21};
// Legs and feet: nothing else sticks out beside them, so a farther edge is still theirs.
const int kLegs[] = {2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13};
const int kLeftFoot[] = {4, 5, 6};
const int kRightFoot[] = {10, 11, 12};
// Arms are fitted in the front view only: in the side views they lie over the torso.
const int kArms[] = {25, 26, 49, 50};

// 1 for the skin vertices whose segment has one of `joints` (H-Anim names) among its ancestors or is theirs.
std::vector<std::uint8_t> verticesUnder(const body::GenericBody& generic,
                                        std::initializer_list<std::string_view> joints) {
  std::vector<std::uint8_t> under(generic.grid.size(), 0);
  for (std::size_t v = 0; v < under.size(); ++v) {
    int j = generic.grid[v].segment;
    while (j >= 0 && std::find(joints.begin(), joints.end(), hanim::joints()[j].name) == joints.end())
      j = generic.jointParents[j];
    under[v] = j >= 0;
  }
  return under;
}

// The arms and hands (shoulder segment down to the fingertips): the parts that lie over the torso in the side
// views and beside the thighs in the front view.
std::vector<std::uint8_t> armVertices(const body::GenericBody& generic) {
  return verticesUnder(generic, {"l_shoulder", "r_shoulder"});
}

}  // namespace

std::string canonicalViewName(const std::string& name) {
  static const std::map<std::string, std::string> names = {
      {"front", "front"},        {"body_front", "front"}, {"back", "back"},
      {"body_back", "back"},     {"left", "left"},        {"body_left", "left"},
      {"right", "right"},        {"body_right", "right"}, {"face_front", "face_front"},
      {"face_side", "face_side"}};
  auto it = names.find(name);
  return it == names.end() ? std::string() : it->second;
}

Result<ImageRgb8> retexture(const body::GenericBody& generic, std::span<const PhotoView> views,
                            std::span<const ViewSilhouette> silhouettes, const PhotoOptions& options,
                            Mesh capture) {
  capture.normals = computeVertexNormals(capture);
  std::vector<TextureView> tv;
  for (const ViewSilhouette& s : silhouettes)
    for (const PhotoView& v : views)
      if (canonicalViewName(v.name) == s.view) tv.push_back({&v.camera, &v.image, &s.mask});
  return bakeTexture(generic, capture, tv, options.textureSize, options.minViewCosine);
}

Result<PhotoCloneResult> photoClone(const body::GenericBody& generic, std::span<const PhotoView> views,
                                    const PhotoOptions& options, const Features* operatorFeatures) {
  const auto t0 = Clock::now();
  PhotoCloneResult result;
  if (generic.skin.positions.empty() || generic.jointCentres.size() != 71)
    return Error(ErrorCode::kInvalidArgument, "photo-cloning: the generic body is empty or not LOA 2");
  std::map<std::string, const PhotoView*> byName;
  for (const PhotoView& v : views) {
    const std::string c = canonicalViewName(v.name);
    if (c.empty()) {
      result.warnings.push_back("photo view '" + v.name +
                                "': unknown view name, ignored (use front, back, left, "
                                "right, face_front, face_side)");
      continue;
    }
    if (byName.count(c))
      return Error(ErrorCode::kInvalidArgument, "photo view '" + v.name + "': a second '" + c + "' view");
    byName[c] = &v;
  }
  if (!byName.count("front"))
    return Error(ErrorCode::kNotFound, "photo-cloning needs the 'front' view (body_front camera)");
  if (!byName.count("left") && !byName.count("right"))
    return Error(ErrorCode::kNotFound, "photo-cloning needs a side view ('left' or 'right')");
  // 1. Silhouettes, the views in parallel (each with its own warnings, merged in view-name order).
  std::vector<std::pair<std::string, const PhotoView*>> order(byName.begin(), byName.end());
  std::vector<std::optional<Result<ViewSilhouette>>> found(order.size());
  std::vector<std::vector<std::string>> viewWarnings(order.size());
  parallelFor(order.size(), 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const std::string& name = order[i].first;
      const ViewKind kind = name.rfind("face_", 0) == 0 ? ViewKind::kFace : ViewKind::kBody;
      found[i] = extractSilhouette(*order[i].second, name, kind, options, viewWarnings[i]);
    }
  });
  std::map<std::string, ViewSilhouette> sil;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::string& name = order[i].first;
    result.warnings.insert(result.warnings.end(), viewWarnings[i].begin(), viewWarnings[i].end());
    Result<ViewSilhouette>& s = *found[i];
    if (!s) {
      if (name.rfind("face_", 0) == 0 || name == "back") {
        result.warnings.push_back(s.error().message() + " (view not used)");
        continue;
      }
      return s.error();
    }
    sil[name] = std::move(*s);
  }
  result.timings.silhouettes = msSince(t0);
  const auto t1 = Clock::now();
  // 2. Features on the world planes.
  const std::string sideName = sil.count("left") ? "left" : (sil.count("right") ? "right" : "");
  if (sideName.empty()) return Error(ErrorCode::kNotFound, "photo-cloning: no usable side view");
  const CameraModel& frontCam = byName["front"]->camera;
  const CameraModel& sideCam = byName[sideName]->camera;
  const double step = options.planeCellMetres;
  const PlaneMask frontPlane = viewPlane(sil["front"].mask, frontCam, false, step);
  const PlaneMask sidePlane = viewPlane(sil[sideName].mask, sideCam, true, step);
  std::vector<PlaneFeature> pF = detectFrontFeatures(frontPlane);
  if (pF.empty())
    return Error(ErrorCode::kNotFound,
                 "photo view 'front': the silhouette is not where the visitor should "
                 "stand (check the front camera calibration)");
  pF = mergeView("front", frontCam, frontPlane, pF, operatorFeatures, result.features);
  std::vector<PlaneFeature> pS = detectSideFeatures(sidePlane, pF);
  pS = mergeView(sideName, sideCam, sidePlane, pS, operatorFeatures, result.features);
  // Views swapped: the front silhouette must be wider than the side one at the armpits.
  {
    const PlaneFeature *la = findFeature(pF, "l_armpit"), *ra = findFeature(pF, "r_armpit");
    const PlaneFeature *ch = findFeature(pS, "chest"), *bk = findFeature(pS, "back");
    if (la && ra && ch && bk) {
      const double width = std::abs(la->hy.x() - ra->hy.x()), depth = std::abs(ch->hy.x() - bk->hy.x());
      // The whole silhouettes too (hands held forward can make the side deeper at the chest).
      auto extent = [](const PlaneMask& m) {
        int lo = m.cols, hi = -1;
        for (int r = 0; r < m.rows; ++r)
          for (int c = 0; c < m.cols; ++c)
            if (m.at(c, r)) {
              lo = std::min(lo, c);
              hi = std::max(hi, c);
            }
        return hi >= lo ? (hi - lo + 1) * m.step : 0.0;
      };
      if (width < depth && extent(frontPlane) < extent(sidePlane)) {
        return Error(ErrorCode::kInvalidArgument,
                     "photo views '" + byName["front"]->name + "' and '" + byName[sideName]->name +
                         "' look swapped: the front silhouette is narrower at the chest (" +
                         std::to_string(width) + " m) than the side one (" + std::to_string(depth) +
                         " m); check which camera is which");
      }
    }
  }
  // Mirrored side views (toes backwards) and a front photo taken from behind are errors.
  STATION_TRY(checkSideOrientation(sidePlane, byName[sideName]->name));
  const std::string otherSide = sideName == "left" ? "right" : "left";
  if (sil.count(otherSide)) {
    const PlaneMask otherPlane = viewPlane(sil[otherSide].mask, byName[otherSide]->camera, true, step);
    STATION_TRY(checkSideOrientation(otherPlane, byName[otherSide]->name));
  }
  std::optional<PlaneMask> backPlane;
  if (sil.count("back")) backPlane = viewPlane(sil["back"].mask, byName["back"]->camera, false, step);
  if (sil.count("back") && sil.count("face_front")) {
    STATION_TRY(checkFrontBack(*byName["front"], sil["front"].mask, *byName["back"], sil["back"].mask,
                               *byName["face_front"], sil["face_front"].mask));
  }
  if (backPlane) {
    mergeView("back", byName["back"]->camera, *backPlane, detectFrontFeatures(*backPlane), operatorFeatures,
              result.features);
  }
  result.timings.features = msSince(t1);
  const auto t2 = Clock::now();
  // 3. Posture: limb angles of the photo against those of the generic body posed with the estimate.
  STATION_ASSIGN_OR_RETURN(PostureEstimate estimate,
                           estimatePosture(generic, frontCam, sideCam, pF, pS, step));
  const Posture& posture = estimate.posture;
  // Arms held against the body: the front photo shows them over the torso's outline, so their posture and
  // their shape come from the generic body more than from the photos (the booth asks for 20-45 degrees).
  for (const auto& [side, deg] :
       {std::pair{"left", posture.lShoulderAbductionDeg}, std::pair{"right", posture.rShoulderAbductionDeg}})
    if (deg < kArmsCloseDeg)
      result.warnings.push_back(
          std::string(options.viewsOfScan ? "front view of the scan" : "front photo") + ": the " + side +
          " arm hangs " + std::to_string(std::lround(deg)) +
          " degrees from the body: its posture and shape are guessed; " +
          (options.viewsOfScan
               ? "a scan of a person holding the arms 20-45 degrees away from the body fits "
                 "better"
               : "ask the visitor to hold the arms 20-45 degrees away from the body and capture "
                 "again"));
  const std::vector<PlaneFeature>& gF = estimate.genericFront;
  const std::vector<PlaneFeature>& gS = estimate.genericSide;
  // 4. Rough fit (per-part scaling from the matched features), then the fine contour fit.
  if (logger("photo")->should_log(spdlog::level::debug)) {
    for (const PlaneFeature& f : pF) {
      const PlaneFeature* g = findFeature(gF, f.name);
      logger("photo")->debug("front {:<12} photo {:.3f} {:.3f} generic {:.3f} {:.3f}", f.name, f.hy.x(),
                             f.hy.y(), g ? g->hy.x() : 0.0, g ? g->hy.y() : 0.0);
    }
    for (const PlaneFeature& f : pS) {
      const PlaneFeature* g = findFeature(gS, f.name);
      logger("photo")->debug("side  {:<12} photo {:.3f} {:.3f} generic {:.3f} {:.3f}", f.name, f.hy.x(),
                             f.hy.y(), g ? g->hy.x() : 0.0, g ? g->hy.y() : 0.0);
    }
  }
  avatar::FittedBody fitted = roughFit(generic, posture, gF, gS, pF, pS);
  STATION_ASSIGN_OR_RETURN(std::vector<Vec3> capture, avatar::capturePositions(generic, fitted));
  const FitView front{&frontCam, &sil["front"].mask};
  FitView left, right;
  if (sil.count("left")) left = {&byName["left"]->camera, &sil["left"].mask};
  if (sil.count("right")) right = {&byName["right"]->camera, &sil["right"].mask};
  // The hands turned at the wrists to their silhouettes (the generic hand hangs straight on the forearm).
  if (options.fitHands) {
    const auto th = Clock::now();
    STATION_ASSIGN_OR_RETURN(const HandFitReport hands,
                             fitHands(generic, {front.camera, front.mask}, {left.camera, left.mask},
                                      {right.camera, right.mask}, options.maxHandTurnDeg, fitted, capture));
    logger("photo")->debug(
        "hand fit ({:.1f} ms): left {:.1f} deg, thumb {:.1f} deg ({} -> {} px), right {:.1f} deg, thumb "
        "{:.1f} deg ({} -> {} px)",
        msSince(th), hands.turnDeg[0], hands.thumbTurnDeg[0], hands.mismatchBefore[0], hands.mismatchAfter[0],
        hands.turnDeg[1], hands.thumbTurnDeg[1], hands.mismatchBefore[1], hands.mismatchAfter[1]);
  }
  auto yRange = [](const std::vector<Vec3>& P) {
    double lo = 1e9, hi = -1e9;
    for (const Vec3& p : P) {
      lo = std::min(lo, p.y());
      hi = std::max(hi, p.y());
    }
    return std::pair<double, double>(lo, hi);
  };
  logger("photo")->debug("rough fit: y range {:.3f} .. {:.3f}, root {:.3f} {:.3f} {:.3f}",
                         yRange(capture).first, yRange(capture).second, fitted.pose.rootTranslation.x(),
                         fitted.pose.rootTranslation.y(), fitted.pose.rootTranslation.z());
  // The torso in the side views: hands held forward and the arms lie next to it, so a nearer bound.
  FitView leftTrunk = left, rightTrunk = right;
  leftTrunk.occlusionFactor = rightTrunk.occlusionFactor = std::min(options.occlusionFactor, 1.5);
  // Above the armpits the front silhouette's outer edge is the upper arm's: the torso is never widened there
  // (it keeps at least its rough-fit width, set from the acromia, instead of being stretched out to the arms:
  // a cape at the shoulders), but it narrows to a shoulder slope that lies inside it (see fitContours for the
  // limit).
  FitView frontTrunk = front;
  if (const PlaneFeature* la = findFeature(pF, "l_armpit"), *ra = findFeature(pF, "r_armpit"); la && ra)
    frontTrunk.shrinkOnlyAbove = std::min(la->hy.y(), ra->hy.y());
  // Arms and hands over the torso (side views) or beside it (front view) do not make the torso's edge.
  // (Counting only the forearms and hands in the side views gained side IoU +0.002 but lost 40-60 mm of
  // chest girth on female_average and female_heavy in the photo-only chain: the upper arm stays.)
  const std::vector<std::uint8_t> arms = armVertices(generic);
  frontTrunk.occluders = leftTrunk.occluders = rightTrunk.occluders = &arms;
  fitContours(generic, kTrunk, frontTrunk, leftTrunk, rightTrunk, options, capture);
  // The head is not contour-fitted (hair and ears make its silhouette edges cross the contours: that fit
  // striped the face); it gets the smooth head fit below.
  PhotoOptions legOptions = options;
  legOptions.occlusionFactor = std::max(options.occlusionFactor, 2.2);
  FitView frontLegs = front;
  frontLegs.occluders = &arms;  // hands beside the thighs
  // In a side view the far foot shows above the near one (the perspective lifts it), so the near foot's
  // top edge there is the far foot's: each foot's top side is not fitted where the other foot may make it
  // (it takes the sole side's scale).
  // One foot: the ankle's segment (the hindfoot) and the mid- and forefoot under it.
  const std::vector<std::uint8_t> feetL = verticesUnder(generic, {"l_ankle"}),
                                  feetR = verticesUnder(generic, {"r_ankle"});
  FitView leftLegs = left, rightLegs = right;
  if (options.fitFootTops) {
    leftLegs.occluders = &feetR;
    rightLegs.occluders = &feetL;
  }
  fitContours(generic, kLegs, frontLegs, leftLegs, rightLegs, legOptions, capture);
  // Each foot's top from the other side view, where it is the far foot and its top is the silhouette's.
  if (options.fitFootTops && left.camera && right.camera) {
    FitView leftTop = left, rightTop = right;
    leftTop.upperSideOnly = rightTop.upperSideOnly = true;
    fitContours(generic, kLeftFoot, rightTop, FitView{}, FitView{}, legOptions, capture);
    fitContours(generic, kRightFoot, leftTop, FitView{}, FitView{}, legOptions, capture);
  }
  fitContours(generic, kArms, front, FitView{}, FitView{}, options, capture);
  // The shoulders' tops onto the front silhouette's upper edge between the neck and the acromia.
  if (options.fitShoulderTops) {
    const PlaneFeature *nl = findFeature(pF, "neck_l"), *nr = findFeature(pF, "neck_r"),
                       *al = findFeature(pF, "l_acromion"), *ar = findFeature(pF, "r_acromion");
    if (nl && nr && al && ar) {
      std::vector<std::uint8_t> movable = verticesUnder(generic, {"skullbase"});
      for (std::uint8_t& m : movable)
        m = !m;
      const ShoulderFitReport shoulders =
          fitShoulderTops(front, generic.skin.triangles, movable, {nl->hy.x(), -nr->hy.x()},
                          {nl->hy.y(), nr->hy.y()}, {al->hy.x(), -ar->hy.x()}, capture);
      logger("photo")->debug("shoulder tops: {} + {} columns, largest move {:.1f} / {:.1f} mm",
                             shoulders.columns[0], shoulders.columns[1], 1000 * shoulders.maxMove[0],
                             1000 * shoulders.maxMove[1]);
    }
  }
  logger("photo")->debug("fine fit: y range {:.3f} .. {:.3f}", yRange(capture).first, yRange(capture).second);
  result.timings.shape = msSince(t2);
  // 5. Face and head: a smooth deformation of the neck and head to the face views' features and
  // silhouettes (the body views when the face views are missing or unusable).
  const auto t3 = Clock::now();
  const bool faceViews = sil.count("face_front") && sil.count("face_side");
  bool profileMerged = false;  // face_side profile features already in result.features
  if (options.fitFace) {
    const PlaneFeature *nl = findFeature(pF, "neck_l"), *nr = findFeature(pF, "neck_r");
    const double neckY = nl && nr ? 0.5 * (nl->hy.y() + nr->hy.y()) : (nl ? nl->hy.y() : 1.5);
    HeadViews hv;
    std::string viewsUsed;
    const HeadView bodyFront{&frontCam, &sil["front"].mask}, bodySide{&sideCam, &sil[sideName].mask};
    if (faceViews) {
      hv = {{&byName["face_front"]->camera, &sil["face_front"].mask},
            {&byName["face_side"]->camera, &sil["face_side"].mask},
            bodyFront,
            bodySide};
      viewsUsed = "face views";
    } else {
      hv = {bodyFront, bodySide, {}, {}};
      viewsUsed = "body views";
    }
    // The face_side profile features go to features.json as the head fit finds them on its plane, and an
    // operator's face_side points replace them before the fit.
    ProfileMerge merge;
    if (faceViews) {
      merge = [&](const PlaneMask& plane, const std::vector<PlaneFeature>& detected) {
        profileMerged = true;
        return mergeView("face_side", byName["face_side"]->camera, plane, detected, operatorFeatures,
                         result.features);
      };
    }
    const HeadFitReport head = fitHead(generic, hv, neckY, HeadFitOptions{}, capture, merge);
    logger("photo")->debug(
        "head fit ({}): {} feature + {} silhouette constraints, scale {:.3f} (refinement {:.3f}), {} turned "
        "at "
        "full, max move {:.1f} mm",
        viewsUsed, head.featureConstraints, head.silhouetteConstraints, head.minScale, head.refineScale,
        head.turnedAtFull, 1000.0 * head.maxMoveMetres);
    for (const std::string& note : head.notes)
      logger("photo")->debug("head fit: {}", note);
    if (head.minScale < 0.5) {
      result.warnings.push_back(
          viewsUsed + ": the head fit had to be scaled down to " +
          std::to_string(static_cast<int>(std::lround(100.0 * head.minScale))) +
          "% so no triangle turns over (" + std::to_string(head.turnedAtFull) +
          " would have); check the head in the photos (hair, hat, hands near the face)");
    }
  }
  if (faceViews && !profileMerged) {
    const CameraModel& fsCam = byName["face_side"]->camera;
    const PlaneMask profile = resampleMask(sil["face_side"].mask, fsCam, 2, 0.0, -0.25, 0.3, 1.2, 2.1, 0.001);
    const PlaneFeature* neck = findFeature(pF, "neck_l");
    mergeView("face_side", fsCam, profile, detectProfileFeatures(profile, neck ? neck->hy.y() : 1.5),
              operatorFeatures, result.features);
  }
  result.timings.face = msSince(t3);
  STATION_ASSIGN_OR_RETURN(fitted.restPositions, avatar::restFromCapture(generic, fitted, capture));
  STATION_TRY(placeLimbJoints(generic, fitted, capture));
  // Skeleton and posture into the features.
  STATION_ASSIGN_OR_RETURN(std::vector<Vec3> joints, avatar::captureJointCentres(fitted));
  for (std::size_t j = 0; j < joints.size(); ++j)
    result.features.skeleton.push_back({std::string(hanim::joints()[j].name), joints[j]});
  result.features.posture = posture;
  for (auto& [name, s] : sil)
    result.silhouettes.push_back(std::move(s));
  // 6. Texture.
  const auto t4 = Clock::now();
  if (options.texture) {
    STATION_ASSIGN_OR_RETURN(
        result.texture, retexture(generic, views, result.silhouettes, options, skinMesh(generic, capture)));
  }
  result.timings.texture = msSince(t4);
  result.body = std::move(fitted);
  result.timings.total = msSince(t0);
  return result;
}

}  // namespace station::photo
