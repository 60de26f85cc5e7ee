// Wrist turn of each hand by coordinate descent on the silhouette mismatch around the hand.
#include "fitting/photo/hand_fit.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "fitting/animation/skeleton.h"
#include "fitting/photo/raster.h"

namespace station::photo {
namespace {

constexpr int kWrist[2] = {27, 51};      // l_wrist, r_wrist
constexpr int kHandLast[2] = {46, 70};   // the hand's joints: wrist .. last finger joint
constexpr int kThumb[2] = {28, 52};      // l_thumb1, r_thumb1 (carpometacarpal)
constexpr int kThumbLast[2] = {30, 54};  // .. l_thumb3, r_thumb3
constexpr double kMaxThumbTurnDeg = 90.0;
constexpr double kThumbStartDeg = 45.0;  // the thumb's extra descent starts, degrees about each world axis
// Coordinate descent steps (degrees about world x, y, z): coarse to fine.
constexpr double kSteps[] = {16.0, 8.0, 4.0, 2.0};
constexpr double kFineBelowDeg = 16.0;  // steps below this are taken from the best start only

// Every skin vertex projected into one view (shared by the windows of both hands and both passes).
struct Projection {
  std::vector<Eigen::Vector2d> px;
  std::vector<std::uint8_t> valid;
};

// Projects the vertices `which` (all when empty) of P into `view` (nothing without a camera).
void project(const HandView& view, std::span<const Vec3> P, std::span<const std::uint32_t> which,
             Projection& out) {
  if (!view.camera) return;
  out.px.resize(P.size(), Eigen::Vector2d::Zero());
  out.valid.resize(P.size(), 0);
  auto one = [&](std::size_t i) {
    const auto q = view.camera->project(P[i]);
    out.valid[i] = q.has_value();
    if (q) out.px[i] = *q;
  };
  if (which.empty()) {
    for (std::size_t i = 0; i < P.size(); ++i)
      one(i);
  } else {
    for (std::uint32_t i : which)
      one(i);
  }
}

// The silhouette mismatch of one view in a window around one hand: the rest of the body rasterised once,
// the hand's triangles per candidate turn.
class HandWindow {
 public:
  HandWindow(const HandView& view, const Projection& projected, std::span<const Tri> triangles,
             const std::vector<double>& handWeight, const Vec3& wrist, double reach)
      : view_(view) {
    if (!view.camera || !view.mask || projected.px.size() != handWeight.size()) return;
    const auto c = view.camera->project(wrist);
    const auto r = view.camera->project(wrist + Vec3(reach, 0, 0));
    const auto r2 = view.camera->project(wrist + Vec3(0, 0, reach));
    if (!c || !r || !r2) return;
    const double radius = std::max((*r - *c).norm(), (*r2 - *c).norm());
    x0_ = std::max(0, static_cast<int>(c->x() - radius));
    y0_ = std::max(0, static_cast<int>(c->y() - radius));
    w_ = std::min(view.camera->width, static_cast<int>(c->x() + radius) + 1) - x0_;
    h_ = std::min(view.camera->height, static_cast<int>(c->y() + radius) + 1) - y0_;
    if (w_ <= 0 || h_ <= 0) return;
    cameraFromWorld_ = view.camera->worldFromCamera.inverse();
    const Eigen::Vector2d origin(x0_, y0_);
    px_.resize(projected.px.size());
    for (std::size_t i = 0; i < px_.size(); ++i)
      px_[i] = projected.px[i] - origin;
    valid_ = projected.valid;
    std::vector<Tri> still;
    for (const Tri& t : triangles) {
      const bool moves = handWeight[t[0]] > 0 || handWeight[t[1]] > 0 || handWeight[t[2]] > 0;
      (moves ? moving_ : still).push_back(t);
    }
    std::vector<std::uint8_t> base;
    fillTriangles(px_, valid_, still, w_, h_, 1, base);
    // A cell the hand covers changes the mismatch by gain_ = [photo empty] - [base differs from photo].
    gain_.resize(base.size());
    stamp_.assign(base.size(), 0);
    for (int y = 0; y < h_; ++y) {
      for (int x = 0; x < w_; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * w_ + x;
        const int photo = view.mask->at(x0_ + x, y0_ + y) ? 1 : 0;
        baseMismatch_ += base[i] != photo;
        gain_[i] = static_cast<std::int8_t>((photo == 0) - (base[i] != photo));
      }
    }
    active_ = true;
  }
  bool active() const { return active_; }
  // Mismatching cells in the window with the hand's vertices at `moved` (indices `handVertices`): the rest
  // of the body's mismatch plus the gains of the cells the hand covers (each once).
  long mismatch(std::span<const std::uint32_t> handVertices, std::span<const Vec3> moved) {
    if (!active_) return 0;
    for (std::size_t k = 0; k < handVertices.size(); ++k) {
      const std::uint32_t i = handVertices[k];
      auto q = view_.camera->projectCamera(cameraFromWorld_ * moved[k]);
      valid_[i] = q.has_value();
      if (q) px_[i] = *q - Eigen::Vector2d(x0_, y0_);
    }
    ++round_;
    long n = baseMismatch_;
    for (const Tri& t : moving_) {
      if (!valid_[t[0]] || !valid_[t[1]] || !valid_[t[2]]) continue;
      forEachCoveredCell(px_[t[0]], px_[t[1]], px_[t[2]], w_, h_, [&](int x, int y) {
        const std::size_t i = static_cast<std::size_t>(y) * w_ + x;
        if (stamp_[i] == round_) return;
        stamp_[i] = round_;
        n += gain_[i];
      });
    }
    return n;
  }

 private:
  HandView view_;
  Eigen::Isometry3d cameraFromWorld_ = Eigen::Isometry3d::Identity();
  std::vector<Tri> moving_;
  std::vector<Eigen::Vector2d> px_;
  std::vector<std::uint8_t> valid_;
  std::vector<std::int8_t> gain_;
  std::vector<std::uint32_t> stamp_;  // the evaluation that last counted each cell
  std::uint32_t round_ = 0;
  long baseMismatch_ = 0;
  int x0_ = 0, y0_ = 0, w_ = 0, h_ = 0;
  bool active_ = false;
};

Eigen::Matrix3d turn(const Eigen::Vector3d& degrees) {
  const double a = degrees.norm();
  if (a < 1e-9) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a * M_PI / 180.0, degrees / a).toRotationMatrix();
}

// One turn per side (0 = left, 1 = right) of the skin driven by joints first[s]..last[s] (a joint and its
// descendants, which must have identity rotations below `first`) about the centre of joint first[s], by
// coordinate descent on the silhouette mismatch in a window around that part (front view, the part's own
// side view and the other side view, where the part is seen behind the body's other side): a coarse descent
// from each of `starts` (degrees about world x, y, z), the fine steps from the best end. `projected` holds
// every vertex of `capture` projected into front, left and right and is kept current. The turns go into
// fitted.pose and `capture` is recomputed.
struct TurnResult {
  double turnDeg[2] = {0, 0};
  long before[2] = {0, 0}, after[2] = {0, 0};
};
Result<TurnResult> turnParts(const body::GenericBody& generic, const HandView& front, const HandView& left,
                             const HandView& right, const int first[2], const int last[2], double maxTurnDeg,
                             std::span<const Eigen::Vector3d> starts, Projection projected[3],
                             avatar::FittedBody& fitted, std::vector<Vec3>& capture) {
  TurnResult report;
  STATION_ASSIGN_OR_RETURN(std::vector<Eigen::Isometry3d> world, avatar::captureJointWorld(fitted));
  const std::size_t n = capture.size();
  // The two sides in parallel (each reads the capture, writes only its own turn: degrees about world x, y,
  // z).
  Eigen::Vector3d found[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  auto fitOne = [&](int s) {
    // Part weight per vertex: the skin weight of its joints. With identity rotations below first[s] every
    // joint of the part moves like first[s], so turning the part by Q about its centre c moves a vertex of
    // part weight w to p + w (Q - I)(p - c) (exact for LBS).
    std::vector<double> weight(n, 0.0);
    std::vector<std::uint32_t> part;
    for (std::size_t i = 0; i < n; ++i) {
      const body::SkinWeights& sw = generic.weights[i];
      for (int k = 0; k < body::kMaxInfluences; ++k)
        if (sw.joints[k] >= first[s] && sw.joints[k] <= last[s]) weight[i] += sw.weights[k];
      if (weight[i] > 0) part.push_back(static_cast<std::uint32_t>(i));
    }
    if (part.empty()) return;
    const Vec3 c = world[first[s]].translation();
    double reach = 0;
    for (std::uint32_t i : part)
      reach = std::max(reach, (capture[i] - c).norm());
    const HandView& own = s == 0 ? (left.camera ? left : right) : (right.camera ? right : left);
    const HandView& other = &own == &left ? right : left;
    const Projection& ownProjected = &own == &left ? projected[1] : projected[2];
    const Projection& otherProjected = &own == &left ? projected[2] : projected[1];
    HandWindow windows[3] = {
        HandWindow(front, projected[0], generic.skin.triangles, weight, c, reach * 1.1),
        HandWindow(own, ownProjected, generic.skin.triangles, weight, c, reach * 1.1),
        HandWindow(other, otherProjected, generic.skin.triangles, weight, c, reach * 1.1)};
    if (!windows[0].active() && !windows[1].active() && !windows[2].active()) return;
    std::vector<Vec3> moved(part.size());
    auto cost = [&](const Eigen::Vector3d& deg) {
      const Eigen::Matrix3d Q = turn(deg) - Eigen::Matrix3d::Identity();
      for (std::size_t k = 0; k < part.size(); ++k)
        moved[k] = capture[part[k]] + weight[part[k]] * (Q * (capture[part[k]] - c));
      long e = 0;
      for (HandWindow& w : windows)
        e += w.mismatch(part, moved);
      return e;
    };
    const long costBefore = cost(Eigen::Vector3d::Zero());
    report.before[s] = costBefore;
    Eigen::Vector3d overall = Eigen::Vector3d::Zero();
    long overallCost = costBefore;
    // Coordinate descent from `at` over the steps in [lo, hi] degrees.
    auto descend = [&](Eigen::Vector3d& at, long& atCost, double lo, double hi) {
      for (double step : kSteps) {
        if (step > maxTurnDeg / 4 || step < lo || step > hi) continue;
        for (bool improved = true; improved;) {
          improved = false;
          for (int axis = 0; axis < 3; ++axis) {
            for (double sign : {1.0, -1.0}) {
              Eigen::Vector3d trial = at;
              trial[axis] += sign * step;
              if (trial.norm() > maxTurnDeg) continue;
              const long e = cost(trial);
              if (e < atCost) {
                atCost = e;
                at = trial;
                improved = true;
              }
            }
          }
        }
      }
    };
    // A coarse descent (16 degree steps) from each start (the first is no turn), then the finer steps from
    // the best end only.
    for (const Eigen::Vector3d& start : starts) {
      if (start.norm() > maxTurnDeg) continue;
      Eigen::Vector3d best = start;
      long bestCost = start.isZero() ? costBefore : cost(start);
      descend(best, bestCost, kFineBelowDeg, 1e9);
      if (bestCost < overallCost) {
        overallCost = bestCost;
        overall = best;
      }
    }
    descend(overall, overallCost, 0.0, kFineBelowDeg - 1e-9);
    report.after[s] = overallCost;
    found[s] = overall;
  };
  parallelFor(2, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t s = begin; s < end; ++s)
      fitOne(static_cast<int>(s));
  });
  bool changed = false;
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3d& best = found[s];
    report.turnDeg[s] = best.norm();
    if (best.norm() < 1e-9) continue;
    // Into the pose: the joint's world rotation becomes Q times its current one, A R -> Q A R with A the
    // parent's accumulated rotation, so the local rotation R -> A^-1 Q A R.
    const int parent = generic.jointParents[first[s]];
    const Eigen::Matrix3d A = world[parent].linear();
    Eigen::Quaterniond& r = fitted.pose.rotations[first[s]];
    r = Eigen::Quaterniond(A.transpose() * turn(best) * A * r.toRotationMatrix()).normalized();
    changed = true;
  }
  if (changed) {
    STATION_ASSIGN_OR_RETURN(std::vector<Vec3> moved, avatar::capturePositions(generic, fitted));
    // The projections follow the vertices that moved (the turned parts only).
    std::vector<std::uint32_t> which;
    for (std::size_t i = 0; i < n; ++i)
      if (moved[i] != capture[i]) which.push_back(static_cast<std::uint32_t>(i));
    capture = std::move(moved);
    if (!which.empty()) {
      const HandView* views[3] = {&front, &left, &right};
      for (int v = 0; v < 3; ++v)
        project(*views[v], capture, which, projected[v]);
    }
  }
  return report;
}

}  // namespace

Result<HandFitReport> fitHands(const body::GenericBody& generic, const HandView& front, const HandView& left,
                               const HandView& right, double maxTurnDeg, avatar::FittedBody& fitted,
                               std::vector<Vec3>& capture) {
  HandFitReport report;
  // The whole hand about the wrist. (A size change about the wrist as well was tried: side IoU +0.004, but
  // the surface 0.15 mm farther from the truth; the photos' hands differ in the fingers' spread and curl,
  // not in size.)
  // Every vertex projected once per view (in parallel); the passes re-project only what they turned.
  Projection projected[3];
  const HandView* views[3] = {&front, &left, &right};
  parallelFor(3, 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v)
      project(*views[v], capture, {}, projected[v]);
  });
  const Eigen::Vector3d noTurn[] = {Eigen::Vector3d::Zero()};
  STATION_ASSIGN_OR_RETURN(const TurnResult hands, turnParts(generic, front, left, right, kWrist, kHandLast,
                                                             maxTurnDeg, noTurn, projected, fitted, capture));
  // Then the thumb about its base (the generic thumb points forward, most visitors' lie along the index).
  // The thumb's mismatch has local minima (a descent from no turn kept the thumb sticking up beside the
  // index in the side views): descents from no turn and from 45 degrees about each world axis either way.
  std::vector<Eigen::Vector3d> thumbStarts = {Eigen::Vector3d::Zero()};
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0})
      thumbStarts.push_back(sign * kThumbStartDeg * Eigen::Vector3d::Unit(axis));
  STATION_ASSIGN_OR_RETURN(const TurnResult thumbs,
                           turnParts(generic, front, left, right, kThumb, kThumbLast, kMaxThumbTurnDeg,
                                     thumbStarts, projected, fitted, capture));
  for (int s = 0; s < 2; ++s) {
    report.turnDeg[s] = hands.turnDeg[s];
    report.mismatchBefore[s] = hands.before[s];
    report.mismatchAfter[s] = thumbs.after[s];
    report.thumbTurnDeg[s] = thumbs.turnDeg[s];
  }
  return report;
}

}  // namespace station::photo
