#pragma once
// Shared, built-once test bodies and booths (meshing the built-in visitor is the slow part).

#include <memory>

#include "sim/booth.h"

namespace station::sim::testing {

// The built-in visitor meshed on a coarse grid (fast), placed and coloured.
const SimBody& coarseBody();
// Options for a small booth: the coarse body, towers4x2 at 160x120, small photos; noise from `preset`.
SimOptions smallBoothOptions(const std::string& preset = "structured-light");
// A small booth built once per preset name.
std::shared_ptr<const SimBooth> smallBooth(const std::string& preset = "structured-light");

}  // namespace station::sim::testing
