#include "core/units.h"

#include <cmath>
#include <cstdio>

namespace station {

double metresPerUnit(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre:
      return 1.0;
    case LengthUnit::kDecimetre:
      return 0.1;
    case LengthUnit::kCentimetre:
      return 0.01;
    case LengthUnit::kMillimetre:
      return 0.001;
  }
  return 1.0;
}

const char* unitName(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre:
      return "m";
    case LengthUnit::kDecimetre:
      return "dm";
    case LengthUnit::kCentimetre:
      return "cm";
    case LengthUnit::kMillimetre:
      return "mm";
  }
  return "?";
}

std::optional<LengthUnit> parseUnit(std::string_view t) {
  if (t == "m" || t == "metre" || t == "metres" || t == "meter" || t == "meters") return LengthUnit::kMetre;
  if (t == "dm" || t == "decimetre" || t == "decimetres" || t == "decimeters") return LengthUnit::kDecimetre;
  if (t == "cm" || t == "centimetre" || t == "centimetres" || t == "centimeters")
    return LengthUnit::kCentimetre;
  if (t == "mm" || t == "millimetre" || t == "millimetres" || t == "millimeters")
    return LengthUnit::kMillimetre;
  return std::nullopt;
}

Result<LengthUnit> detectUnitFromHeight(double extent) {
  constexpr double kMinHeightM = 0.5, kMaxHeightM = 2.5;
  if (!std::isfinite(extent) || extent <= 0) {
    return Error(ErrorCode::kInvalidArgument, "cannot detect units: the mesh has no height");
  }
  // Ranges do not overlap (factor 10 between units, 5x span), so at most one unit fits.
  for (LengthUnit u :
       {LengthUnit::kMetre, LengthUnit::kDecimetre, LengthUnit::kCentimetre, LengthUnit::kMillimetre}) {
    const double metres = extent * metresPerUnit(u);
    if (metres >= kMinHeightM && metres <= kMaxHeightM) return u;
  }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "cannot detect units: a height of %g file units is %g m, %g m, %g m or %g m as m/dm/cm/mm; "
                "none is a person's height (0.5-2.5 m). Give the unit explicitly or check the file",
                extent, extent, extent * 0.1, extent * 0.01, extent * 0.001);
  return Error(ErrorCode::kInvalidArgument, buf);
}

Result<LengthUnit> resolveUnit(std::string_view setting, double extent) {
  if (setting == "auto") return detectUnitFromHeight(extent);
  if (auto u = parseUnit(setting)) return *u;
  return Error(ErrorCode::kInvalidArgument,
               "unknown length unit '" + std::string(setting) + "'; use auto, m, dm, cm or mm");
}

}  // namespace station
