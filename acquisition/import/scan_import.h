#pragma once
// Scan import: a third-party scanner's mesh file (PLY, OBJ, STL, WRL, WRZ, X3D) as the range input of a
// session, converted to metres and placed in the H-Anim frame (+Y up, facing +Z, floor y = 0, origin
// between the feet). Refused with a clear message when it cannot be a standing person.

#include <filesystem>
#include <string>

#include "acquisition/fusion/fusion.h"
#include "core/config.h"
#include "core/result.h"

namespace station::acquisition {

// How to read the file's frame; mirrors the `scan_import` config section.
struct ImportOptions {
  std::string units = "auto";    // auto (from the height), m, dm, cm, mm, in
  std::string up = "auto";       // auto (the longest axis of Y and Z), y, z (the file's up axis)
  std::string facing = "auto";   // auto (toes forward, shoulders across), +x, -x, +y, -y, +z, -z (file frame)
  double minHeightMetres = 0.5;  // refuse shorter meshes, metres
  double maxHeightMetres = 2.5;  // refuse taller meshes, metres
  double minPieceShare = 0.01;   // pieces with less area than this share of the largest are dropped
  std::size_t maxPieces = 12;    // refuse meshes with more significant pieces than this
};

// Keys under "scan_import." (path, units, up, facing, min_height_m, max_height_m, min_piece_share,
// max_pieces).
ConfigSchema importConfigSchema();
// ImportOptions from a config validated against a schema that includes importConfigSchema().
Result<ImportOptions> importOptionsFromConfig(const Config& config);

// Reads and places a scan; confidence 1 and viewCount 1 on every vertex, normals recomputed. Errors name
// the file: unreadable, empty, not a standing person (too small or large, lying down), too many pieces.
Result<Scan> importScan(const std::filesystem::path& path, const ImportOptions& options);

}  // namespace station::acquisition
