#pragma once
// The motion an exported avatar plays: the built-in walk, or a BVH file retargeted onto H-Anim joints.

#include <string>

#include "core/result.h"
#include "fitting/animation/motion.h"

namespace station {

// spec: "builtin" (or empty) for the built-in loop, else a BVH path. Errors name the file.
Result<animation::Motion> loadExportMotion(const std::string& spec, double fps);

}  // namespace station
