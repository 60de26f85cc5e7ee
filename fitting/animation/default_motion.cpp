#include "fitting/animation/default_motion.h"

#include <cmath>

namespace station::animation {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Eigen::Quaterniond aboutX(double degrees) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * kDeg, Eigen::Vector3d::UnitX()));
}
Eigen::Quaterniond aboutY(double degrees) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * kDeg, Eigen::Vector3d::UnitY()));
}
Eigen::Quaterniond aboutZ(double degrees) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * kDeg, Eigen::Vector3d::UnitZ()));
}

}  // namespace

Result<Motion> defaultMotion(const DefaultMotionOptions& o) {
  if (!(o.fps > 0) || o.fps > 1000 || !(o.periodSeconds > 0) || o.cycles < 1 || o.cycles > 1000 ||
      !(o.hipFlexDegrees >= 0 && o.hipFlexDegrees <= 80) ||
      !(o.armSwingDegrees >= 0 && o.armSwingDegrees <= 60)) {
    return Error(ErrorCode::kInvalidArgument,
                 "default motion: need 0 < fps <= 1000, periodSeconds > 0, 1 <= cycles <= 1000, "
                 "hipFlexDegrees in [0, 80], armSwingDegrees in [0, 60]");
  }
  const Skeleton& s = hanimSkeleton();
  const double duration = o.periodSeconds * o.cycles;
  const auto frames = static_cast<std::size_t>(std::llround(duration * o.fps)) + 1;
  Motion m = identityMotion(s, frames, o.fps, "builtin:walk-in-place");
  auto at = [&](std::string_view name) { return *s.find(name); };
  const std::size_t lHip = at("l_hip"), rHip = at("r_hip"), lKnee = at("l_knee"), rKnee = at("r_knee");
  const std::size_t lAnkle = at("l_ankle"), rAnkle = at("r_ankle"), lShoulder = at("l_shoulder");
  const std::size_t rShoulder = at("r_shoulder"), lElbow = at("l_elbow"), rElbow = at("r_elbow");
  const std::size_t vl5 = at("vl5"), skullbase = at("skullbase");
  const std::size_t n = s.size();
  for (std::size_t f = 0; f < frames; ++f) {
    // The phase runs over whole cycles, so the last frame (t = duration) repeats the first exactly.
    const double t = f + 1 == frames ? duration : static_cast<double>(f) / o.fps;
    const double phase = 2 * kPi * t / o.periodSeconds;
    const double sw = std::sin(phase);
    const double liftL = std::max(0.0, sw), liftR = std::max(0.0, -sw);
    Eigen::Quaterniond* q = m.rotations.data() + f * n;
    // Flexing the hip turns the thigh forward (negative about +X); the knee folds the shank back twice as far
    // and the ankle turns the foot level again, so the shank stays at the thigh's angle and the sole stays
    // flat.
    q[lHip] = aboutX(-o.hipFlexDegrees * liftL);
    q[rHip] = aboutX(-o.hipFlexDegrees * liftR);
    q[lKnee] = aboutX(2 * o.hipFlexDegrees * liftL);
    q[rKnee] = aboutX(2 * o.hipFlexDegrees * liftR);
    q[lAnkle] = aboutX(-o.hipFlexDegrees * liftL);
    q[rAnkle] = aboutX(-o.hipFlexDegrees * liftR);
    // Arms swing opposite the legs and hang slightly away from the thighs.
    q[lShoulder] = aboutZ(6) * aboutX(o.armSwingDegrees * sw);
    q[rShoulder] = aboutZ(-6) * aboutX(-o.armSwingDegrees * sw);
    q[lElbow] = aboutX(-(12 + 10 * std::abs(sw)));
    q[rElbow] = aboutX(-(12 + 10 * std::abs(sw)));
    q[vl5] = aboutY(4 * sw);
    q[skullbase] = aboutY(-4 * sw);
  }
  return m;
}

}  // namespace station::animation
