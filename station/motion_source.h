#pragma once
// The motion an exported avatar plays: the built-in walk, or a BVH file retargeted onto H-Anim joints.

#include <span>
#include <string>

#include "core/result.h"
#include "fitting/animation/motion.h"

namespace station {

// spec: "builtin" (or empty) for the built-in loop, else a BVH path retargeted onto the H-Anim skeleton with
// these default-pose joint centres (the avatar's own, so root motion is scaled by the visitor's legs). Errors
// name the file.
Result<animation::Motion> loadExportMotion(const std::string& spec, double fps,
                                           std::span<const Eigen::Vector3d> centres);

}  // namespace station
