#pragma once
// Length units of mesh files and their detection from a standing human's height.

#include <optional>
#include <string>
#include <string_view>

#include "core/result.h"

namespace station {

enum class LengthUnit { kMetre, kDecimetre, kCentimetre, kMillimetre };

// Metres per unit (1, 0.1, 0.01, 0.001).
double metresPerUnit(LengthUnit unit);
// "m", "dm", "cm", "mm".
const char* unitName(LengthUnit unit);
// Parses "m", "dm", "cm", "mm" (also "metres", "decimetres", ...). nullopt for anything else.
std::optional<LengthUnit> parseUnit(std::string_view text);

// The unit that makes `extent` (a body's height in file units) a plausible human height, 0.5 m to 2.5 m.
// Error if no unit does (the mesh is not a standing person at any scale).
Result<LengthUnit> detectUnitFromHeight(double extent);

// Explicit unit ("m", "dm", "cm", "mm") or "auto" (detect from the height). Errors name the bad value.
Result<LengthUnit> resolveUnit(std::string_view setting, double extent);

}  // namespace station
