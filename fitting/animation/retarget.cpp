#include "fitting/animation/retarget.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "core/log.h"
#include "fitting/hanim/hanim.h"

namespace station::animation {
namespace {

std::string normaliseName(std::string_view name) {
  const auto colon = name.rfind(':');
  if (colon != std::string_view::npos) name.remove_prefix(colon + 1);
  std::string s(name);
  for (char& c : s) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return s;
}

bool isSideName(std::string_view name) {
  return name.starts_with("l_") || name.starts_with("r_");
}

// Rounds a direction to the nearest signed coordinate axis.
Eigen::Vector3d snapToAxis(const Eigen::Vector3d& v) {
  Eigen::Index axis = 0;
  v.cwiseAbs().maxCoeff(&axis);
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  s[axis] = v[axis] < 0 ? -1.0 : 1.0;
  return s;
}

struct TargetTree {
  std::vector<std::vector<int>> children;
};

TargetTree buildTree(const Skeleton& s) {
  TargetTree t;
  t.children.resize(s.size());
  for (std::size_t j = 1; j < s.size(); ++j)
    t.children[static_cast<std::size_t>(s.parents[j])].push_back(static_cast<int>(j));
  return t;
}

// The child that continues a joint's bone: the only child; else the spine child of a centre joint; else the
// middle finger of a hand. -1 when the bone has no natural continuation (pelvis, root).
int chainNext(const Skeleton& s, const TargetTree& tree, int joint) {
  const auto& kids = tree.children[static_cast<std::size_t>(joint)];
  if (kids.size() == 1) return kids[0];
  int pick = -1, count = 0;
  const bool centre = !isSideName(s.names[static_cast<std::size_t>(joint)]);
  for (int c : kids) {
    const std::string& name = s.names[static_cast<std::size_t>(c)];
    const bool match = centre ? !isSideName(name) : name.find("middle") != std::string::npos;
    if (match) {
      pick = c;
      ++count;
    }
  }
  return count == 1 ? pick : -1;
}

// Lowest point (along `up`) of the rest pose under a BVH joint, end sites included.
double lowestUnder(const Bvh& bvh, const std::vector<Eigen::Isometry3d>& global, std::size_t joint,
                   const Eigen::Vector3d& up) {
  double lowest = up.dot(global[joint].translation());
  for (std::size_t b = joint; b < bvh.joints.size(); ++b) {
    bool under = b == joint;
    for (int p = bvh.joints[b].parent; !under && p >= 0; p = bvh.joints[static_cast<std::size_t>(p)].parent) {
      under = static_cast<std::size_t>(p) == joint;
    }
    if (!under) continue;
    lowest = std::min(lowest, up.dot(global[b].translation()));
    for (const Eigen::Vector3d& site : bvh.joints[b].endSites)
      lowest = std::min(lowest, up.dot(global[b] * site));
  }
  return lowest;
}

std::string fileStem(const std::string& name) {
  const std::string stem = std::filesystem::path(name).stem().string();
  return stem.empty() ? name : stem;
}

// Moves `share` of the twist about the bone from `parent` to `child` (their default-pose centres; local
// rotations act in the default-pose frame) between the two joints of each side, keeping their product, so
// everything below the child turns exactly as before. The twist t of a rotation q about that axis is the
// same quaternion whether taken before or after its swing (q = t s = s' t). From the child (wrist to
// elbow): q_c = t s becomes t^(1-a) s and q_p becomes q_p t^a. From the parent (shoulder to elbow): q_p = s t
// becomes s t^(1-a) and q_c becomes t^a q_c.
void moveTwist(std::size_t p, std::size_t c, const Eigen::Vector3d& d, bool fromChild, double share,
               Motion& motion) {
  const std::size_t n = motion.joints.size();
  for (std::size_t f = 0; f < motion.frameCount; ++f) {
    Eigen::Quaterniond& qp = motion.rotations[f * n + p];
    Eigen::Quaterniond& qc = motion.rotations[f * n + c];
    const Eigen::Quaterniond& from = fromChild ? qc : qp;
    const Eigen::Vector3d along = from.vec().dot(d) * d;
    Eigen::Quaterniond twist(from.w(), along.x(), along.y(), along.z());
    if (twist.norm() < 1e-12) continue;  // a half turn of pure swing: no twist to speak of
    twist.normalize();
    if (twist.w() < 0) twist.coeffs() = -twist.coeffs();  // the short way round
    Eigen::Quaterniond moved = Eigen::Quaterniond::Identity().slerp(share, twist);
    if (!fromChild) moved = moved.conjugate();
    qp = (qp * moved).normalized();
    qc = (moved.conjugate() * qc).normalized();
  }
}

// moveTwist on both sides' `parent` and `child` (names without the l_/r_ prefix), about the bone between.
void moveLimbTwist(const Skeleton& target, std::string_view parent, std::string_view child, bool fromChild,
                   double share, Motion& motion) {
  for (const char* side : {"l_", "r_"}) {
    const auto p = target.find(side + std::string(parent));
    const auto c = target.find(side + std::string(child));
    if (!p || !c || target.parents[*c] != static_cast<int>(*p)) continue;
    const Eigen::Vector3d axis = target.centres[*c] - target.centres[*p];
    if (axis.norm() < 1e-9) continue;
    moveTwist(*p, *c, axis.normalized(), fromChild, share, motion);
  }
}

}  // namespace

std::optional<std::string> lookupJoint(const NameMap& map, std::string_view bvhName) {
  for (const auto& [from, to] : map.joints) {
    if (from == bvhName) return to;
  }
  const std::string n = normaliseName(bvhName);
  for (const auto& [from, to] : map.joints) {
    if (normaliseName(from) == n) return to;
  }
  for (const std::string& prefix : map.knownPrefixes) {
    if (n.starts_with(normaliseName(prefix))) return std::string();
  }
  return std::nullopt;
}

std::pair<const NameMap*, std::size_t> chooseNameMap(std::span<const std::string> bvhNames) {
  const NameMap* best = nullptr;
  std::size_t bestMapped = 0, bestKnown = 0;
  for (const NameMap& map : builtinNameMaps()) {
    std::size_t mapped = 0, known = 0;
    for (const std::string& name : bvhNames) {
      const auto h = lookupJoint(map, name);
      if (!h) continue;
      ++known;
      if (!h->empty()) ++mapped;
    }
    if (best == nullptr || mapped > bestMapped || (mapped == bestMapped && known > bestKnown)) {
      best = &map;
      bestMapped = mapped;
      bestKnown = known;
    }
  }
  return {best, bestMapped};
}

Result<RetargetResult> retargetBvh(const Bvh& bvh, const RetargetOptions& options, const Skeleton& target) {
  const auto log = logger("animation");
  STATION_TRY(target.check());
  if (bvh.joints.empty()) return Error(ErrorCode::kInvalidArgument, bvh.name + ": the BVH has no joints");
  if (bvh.frameCount == 0)
    return Error(ErrorCode::kInvalidArgument, bvh.name + ": the BVH has no frames to retarget");
  for (const auto& [name, share] : {std::pair{"wristTwistToElbow", options.wristTwistToElbow},
                                    std::pair{"shoulderTwistToElbow", options.shoulderTwistToElbow},
                                    std::pair{"headTwistToNeck", options.headTwistToNeck}}) {
    if (!(share >= 0 && share <= 1)) {
      return Error(ErrorCode::kInvalidArgument,
                   std::string("retarget: ") + name + " must be in [0, 1], is " + std::to_string(share));
    }
  }
  if (options.fps < 0 || options.fps > 1000 || !std::isfinite(options.fps)) {
    return Error(ErrorCode::kInvalidArgument,
                 "retarget: fps must be 0 (keep) or in (0, 1000], is " + std::to_string(options.fps));
  }

  // 1. The name map.
  std::vector<std::string> bvhNames;
  for (const BvhJoint& j : bvh.joints)
    bvhNames.push_back(j.name);
  const NameMap* map = nullptr;
  if (!options.mapName.empty()) {
    for (const NameMap& m : builtinNameMaps()) {
      if (m.name == options.mapName) map = &m;
    }
    if (map == nullptr) {
      std::string names;
      for (const NameMap& m : builtinNameMaps())
        names += (names.empty() ? "" : ", ") + m.name;
      return Error(ErrorCode::kInvalidArgument,
                   "retarget: unknown name map '" + options.mapName + "'; the built-in maps are " + names);
    }
  } else {
    map = chooseNameMap(bvhNames).first;
  }

  RetargetResult result;
  RetargetReport& report = result.report;
  report.mapName = map->name;
  const std::size_t n = target.size();
  std::vector<int> bvhOf(n, -1);
  for (std::size_t b = 0; b < bvh.joints.size(); ++b) {
    const auto h = lookupJoint(*map, bvh.joints[b].name);
    if (!h) {
      report.unknownJoints.push_back(bvh.joints[b].name);
      continue;
    }
    if (h->empty()) continue;
    const auto t = target.find(*h);
    // A joint the target skeleton lacks (a lower LOA) or a second joint mapped to the same target: its
    // rotation still reaches the children through the global transforms, so it is dropped without loss.
    if (!t || bvhOf[*t] >= 0) continue;
    bvhOf[*t] = static_cast<int>(b);
    report.mappedJoints.push_back(bvh.joints[b].name + " -> " + *h);
  }
  if (report.mappedJoints.size() < options.minMappedJoints) {
    std::string sample;
    for (std::size_t b = 0; b < bvh.joints.size() && b < 8; ++b)
      sample += (b ? ", " : "") + bvh.joints[b].name;
    return Error(ErrorCode::kInvalidArgument,
                 bvh.name + ": only " + std::to_string(report.mappedJoints.size()) +
                     " joints match the best name map (" + map->name + "), at least " +
                     std::to_string(options.minMappedJoints) + " are needed; joints start with " + sample +
                     ". Is this a human skeleton with known names?");
  }
  // The whole-body motion must reach the root even when the map does not name the file's root.
  if (bvhOf[0] < 0) bvhOf[0] = 0;

  auto driven = [&](std::string_view name) -> int {
    const auto t = target.find(name);
    return t ? bvhOf[*t] : -1;
  };
  const int lHip = driven("l_hip"), rHip = driven("r_hip");
  const int lKnee = driven("l_knee"), rKnee = driven("r_knee");
  const int lAnkle = driven("l_ankle"), rAnkle = driven("r_ankle");
  if (lHip < 0 || rHip < 0 || lKnee < 0 || rKnee < 0 || lAnkle < 0 || rAnkle < 0) {
    return Error(
        ErrorCode::kInvalidArgument,
        bvh.name + ": the legs were not found (map " + map->name +
            " must give l_hip, l_knee, l_ankle, r_hip, r_knee and r_ankle); cannot scale the root motion");
  }

  // 2. Axes of the file from the rest pose: up from the hips to the head, left from the right hip to the
  // left.
  const std::vector<Eigen::Isometry3d> rest = bvhGlobalTransforms(bvh, std::nullopt);
  auto restPos = [&](int b) { return rest[static_cast<std::size_t>(b)].translation(); };
  const Eigen::Vector3d hipMidRest = 0.5 * (restPos(lHip) + restPos(rHip));
  int top = -1;
  for (const char* name : {"skullbase", "vc2", "vc4", "vt1", "vt6", "vt10", "vl1", "vl3", "vl5"}) {
    top = driven(name);
    if (top >= 0) break;
  }
  if (top < 0) {
    return Error(ErrorCode::kInvalidArgument,
                 bvh.name + ": no head or spine joint is mapped, so the up direction of the file is unknown");
  }
  Eigen::Vector3d up = restPos(top) - hipMidRest;
  Eigen::Vector3d left = restPos(lHip) - restPos(rHip);
  if (up.norm() < 1e-9 || left.norm() < 1e-9) {
    return Error(ErrorCode::kInvalidArgument, bvh.name +
                                                  ": the rest pose has the head on the hips or both hips at "
                                                  "one point; cannot find the file's axes");
  }
  up.normalize();
  left = (left - left.dot(up) * up).normalized();
  if (options.snapAxes) {
    const Eigen::Vector3d su = snapToAxis(up), sl = snapToAxis(left);
    if (std::abs(su.dot(sl)) < 0.5) {
      up = su;
      left = sl;
    }
  }
  const Eigen::Vector3d forward = left.cross(up);
  Eigen::Matrix3d axes;
  axes.row(0) = left.transpose();
  axes.row(1) = up.transpose();
  axes.row(2) = forward.transpose();
  report.axes = axes;

  // 3. Scale = target hip height / BVH hip height. The target's default pose stands, so its hip height is
  // read directly; a BVH rest pose may splay the legs (the CMU files do), so its standing hip height is the
  // hip-knee-ankle length plus the ankle's height above the sole.
  auto chain = [&](int a, int b, int c) {
    return (restPos(b) - restPos(a)).norm() + (restPos(c) - restPos(b)).norm();
  };
  const double bvhLeg = 0.5 * (chain(lHip, lKnee, lAnkle) + chain(rHip, rKnee, rAnkle));
  const double bvhAnkle =
      0.5 * (up.dot(restPos(lAnkle)) - lowestUnder(bvh, rest, static_cast<std::size_t>(lAnkle), up) +
             up.dot(restPos(rAnkle)) - lowestUnder(bvh, rest, static_cast<std::size_t>(rAnkle), up));
  const TargetTree tree = buildTree(target);
  auto targetIndex = [&](std::string_view name) { return static_cast<std::size_t>(*target.find(name)); };
  auto lowestBelow = [&](std::string_view joint) {
    double lowest = target.centres[targetIndex(joint)].y();
    std::vector<int> stack = {static_cast<int>(targetIndex(joint))};
    while (!stack.empty()) {
      const int j = stack.back();
      stack.pop_back();
      lowest = std::min(lowest, target.centres[static_cast<std::size_t>(j)].y());
      for (int c : tree.children[static_cast<std::size_t>(j)])
        stack.push_back(c);
    }
    return lowest;
  };
  const double targetHip = 0.5 * (target.centres[targetIndex("l_hip")].y() - lowestBelow("l_hip") +
                                  target.centres[targetIndex("r_hip")].y() - lowestBelow("r_hip"));
  if (!(bvhLeg + bvhAnkle > 0) || !(targetHip > 0)) {
    return Error(
        ErrorCode::kInvalidArgument,
        bvh.name + ": zero leg length in the BVH rest pose or the target skeleton; cannot scale the root");
  }
  const double scale = targetHip / (bvhLeg + bvhAnkle);
  report.bvhLegLength = bvhLeg;
  report.bvhHipHeight = bvhLeg + bvhAnkle;
  report.targetHipHeight = targetHip;
  report.rootScale = scale;

  // 4. Rest-pose alignment: per driven joint, the swing taking the target's default bone direction to the BVH
  // rest bone direction (both in the H-Anim frame). A joint without a usable bone keeps its parent's swing.
  std::vector<Eigen::Matrix3d> align(n, Eigen::Matrix3d::Identity());
  std::vector<char> inHand(n, 0);  // a descendant of a wrist
  for (std::size_t j = 1; j < n; ++j) {
    const int parent = target.parents[j];
    const std::string& parentName = target.names[static_cast<std::size_t>(parent)];
    inHand[j] =
        inHand[static_cast<std::size_t>(parent)] || parentName == "l_wrist" || parentName == "r_wrist";
    align[j] = align[static_cast<std::size_t>(parent)];
    if (!options.alignRestPose || bvhOf[j] < 0) continue;
    if (inHand[j] && options.keepTargetHandShape) continue;
    if (!isSideName(target.names[j]) && options.keepTargetSpineShape) continue;
    int end = chainNext(target, tree, static_cast<int>(j));
    while (end >= 0 && bvhOf[static_cast<std::size_t>(end)] < 0)
      end = chainNext(target, tree, end);
    if (end < 0) continue;
    const Eigen::Vector3d dt = target.centres[static_cast<std::size_t>(end)] - target.centres[j];
    const Eigen::Vector3d db = axes * (restPos(bvhOf[static_cast<std::size_t>(end)]) - restPos(bvhOf[j]));
    if (dt.norm() < 1e-9 || db.norm() < 1e-9) continue;
    align[j] = Eigen::Quaterniond::FromTwoVectors(dt, db).toRotationMatrix();
  }

  // 5. Every frame: world rotation of each driven joint = (BVH global rotation in the H-Anim frame) * swing;
  // local = parent world^-1 * world. Root: the scaled hip midpoint, put back through the root's rotation.
  Motion& motion = result.motion;
  motion.name = fileStem(bvh.name);
  motion.fps = bvh.fps();
  motion.joints = target.names;
  motion.frameCount = bvh.frameCount;
  motion.rotations.resize(bvh.frameCount * n);
  motion.rootTranslation.resize(bvh.frameCount);
  std::vector<Eigen::Vector3d> hipMid(bvh.frameCount);
  std::vector<Eigen::Matrix3d> rootWorld(bvh.frameCount);
  double floor = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Matrix3d> world(n);
  const Eigen::Matrix3d axesT = axes.transpose();
  std::vector<Eigen::Matrix3d> gr;
  std::vector<Eigen::Vector3d> gp;
  std::vector<Eigen::Matrix3d> fromFile(n);  // axes^T * align, constant per joint
  for (std::size_t j = 0; j < n; ++j)
    fromFile[j] = axesT * align[j];
  for (std::size_t f = 0; f < bvh.frameCount; ++f) {
    bvhForwardKinematics(bvh, f, gr, gp);
    for (std::size_t b = 0; b < gp.size(); ++b) {
      floor = std::min(floor, up.dot(gp[b]));
      for (const Eigen::Vector3d& site : bvh.joints[b].endSites)
        floor = std::min(floor, up.dot(gp[b] + gr[b] * site));
    }
    for (std::size_t j = 0; j < n; ++j) {
      const int b = bvhOf[j];
      if (b >= 0) {
        world[j].noalias() = axes * gr[static_cast<std::size_t>(b)] * fromFile[j];
      } else {
        world[j] = world[static_cast<std::size_t>(target.parents[j])];
      }
      if (j == 0) {
        motion.rotations[f * n] = Eigen::Quaterniond(world[0]).normalized();
      } else {
        const Eigen::Matrix3d local =
            world[static_cast<std::size_t>(target.parents[j])].transpose() * world[j];
        motion.rotations[f * n + j] = Eigen::Quaterniond(local).normalized();
      }
    }
    hipMid[f] = axes * (0.5 * (gp[static_cast<std::size_t>(lHip)] + gp[static_cast<std::size_t>(rHip)]));
    rootWorld[f] = world[0];
  }
  report.floorHeight = floor;
  const Eigen::Vector3d root = target.centres[0];
  const Eigen::Vector3d hipMidTarget =
      0.5 * (target.centres[targetIndex("l_hip")] + target.centres[targetIndex("r_hip")]);
  for (std::size_t f = 0; f < bvh.frameCount; ++f) {
    Eigen::Vector3d hips = hipMid[f];
    hips.y() -= floor;
    const Eigen::Vector3d rootPos = scale * hips - rootWorld[f] * (hipMidTarget - root);
    motion.rootTranslation[f] = rootPos - root;
  }
  if (options.recentre) {
    const Eigen::Vector3d start = motion.rootTranslation[0];
    for (Eigen::Vector3d& t : motion.rootTranslation) {
      t.x() -= start.x();
      t.z() -= start.z();
    }
  }

  for (std::size_t j = 0; j < n; ++j) {
    const auto h = hanim::jointIndex(target.names[j]);
    if (h && hanim::joints()[static_cast<std::size_t>(*h)].loa <= 1 && bvhOf[j] < 0) {
      report.undrivenLoa1.push_back(target.names[j]);
    }
  }

  log->info("{}: map {} ({} joints mapped), {} frames at {:.1f} fps, root scale {:.4f} m per file unit",
            bvh.name, map->name, report.mappedJoints.size(), bvh.frameCount, bvh.fps(), scale);
  if (!report.unknownJoints.empty()) {
    std::string list;
    for (std::size_t i = 0; i < report.unknownJoints.size() && i < 24; ++i)
      list += (i ? ", " : "") + report.unknownJoints[i];
    if (report.unknownJoints.size() > 24)
      list += ", ... (" + std::to_string(report.unknownJoints.size() - 24) + " more)";
    log->warn("{}: {} joints unknown to map {} are ignored: {}", bvh.name, report.unknownJoints.size(),
              map->name, list);
  }

  if (options.fps > 0 && std::abs(options.fps - motion.fps) > 1e-9) {
    STATION_ASSIGN_OR_RETURN(Motion resampled, resample(motion, options.fps));
    motion = std::move(resampled);
  }
  // Twist shared between joints last, on the output frames, so each frame keeps its products exactly.
  if (options.wristTwistToElbow > 0)
    moveLimbTwist(target, "elbow", "wrist", true, options.wristTwistToElbow, motion);
  if (options.shoulderTwistToElbow > 0)
    moveLimbTwist(target, "shoulder", "elbow", false, options.shoulderTwistToElbow, motion);
  if (options.headTwistToNeck > 0) {
    // About the vertical: the neck's centres lean forward 30-50 degrees, no bone axis to twist about.
    const auto neck = target.find("vc2"), head = target.find("skullbase");
    if (neck && head && target.parents[*head] == static_cast<int>(*neck))
      moveTwist(*neck, *head, Eigen::Vector3d::UnitY(), true, options.headTwistToNeck, motion);
  }
  return result;
}

}  // namespace station::animation
