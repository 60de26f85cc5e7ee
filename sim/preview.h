#pragma once
// `station sim-preview`: one simulated capture written as PNGs to look at, with its ground truth.

#include <filesystem>

#include "core/config.h"
#include "core/result.h"
#include "sim/booth.h"

namespace station::sim {

// What writeSimPreview wrote.
struct PreviewSummary {
  std::size_t depthFrames = 0;  // range heads written
  std::size_t photos = 0;       // photos written
  double holeFraction = 0.0;    // pixels lost by degradation / pixels with an ideal return, all heads
};

// Writes, under outDir: depth/<head>.png (false colour), raw/<head>.png (16-bit mm), photos/<camera>.png,
// plates/<camera>.png (empty booth), body_preview.png (front/side/back of the reference body) and truth/.
Result<PreviewSummary> writeSimPreview(const SimBooth& booth, const std::filesystem::path& outDir);

// Builds the booth from a config (validated with simConfigSchema(); relative paths from baseDir) and writes
// it.
Result<PreviewSummary> writeSimPreview(const Config& config, const std::filesystem::path& baseDir,
                                       const std::filesystem::path& outDir);

}  // namespace station::sim
