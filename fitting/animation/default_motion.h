#pragma once
// A built-in motion that needs no data file: a procedural walk-in-place loop on the H-Anim joints.

#include <string>

#include "fitting/animation/motion.h"

namespace station::animation {

// Options of defaultMotion.
struct DefaultMotionOptions {
  double fps = 30;              // frames per second, (0, 1000]
  double periodSeconds = 1.2;   // one full step cycle (left and right), seconds, > 0
  int cycles = 2;               // step cycles in the clip, >= 1
  double hipFlexDegrees = 45;   // thigh lift at the top of a step, degrees, 0..80
  double armSwingDegrees = 20;  // arm swing forward/backward, degrees, 0..60
};

// The walk-in-place loop on the H-Anim LOA-2 joints (hanimSkeleton() order): knees lift in turn, arms swing
// opposite, the spine and head counter-rotate. The last frame equals the first, so it loops seamlessly.
// Errors on options out of range.
Result<Motion> defaultMotion(const DefaultMotionOptions& options = {});

}  // namespace station::animation
