#pragma once
// Seeded degradation of ideal depth frames into range-head-like frames: axial noise growing with depth²,
// lateral jitter, quantization, grazing-angle dropout, dropout blobs, dark/hair dropout, flying pixels.

#include <cstdint>
#include <string>

#include "core/image.h"
#include "core/render/render.h"
#include "core/result.h"

namespace station::sim {

// Parameters of the degradation; every probability is per pixel unless said otherwise.
struct NoiseOptions {
  double axialSigmaBaseMetres = 0.0;    // axial noise sigma at zero depth, metres, >= 0
  double axialSigmaPerMetre2 = 0.0;     // axial sigma growth: sigma = base + k * depth^2, 1/m, >= 0
  double lateralJitterPx = 0.0;         // sigma of the sampling position jitter, pixels, >= 0
  double quantizationMetres = 0.001;    // depth step, metres (uint16 mm frames: at least 0.001)
  double grazingStartDeg = 90.0;        // incidence angle (from the normal) where dropout starts, degrees
  double grazingFullDeg = 90.0;         // incidence angle beyond which every pixel drops, degrees, >= start
  double blobsPerFrame = 0.0;           // mean number of random dropout blobs per frame (Poisson), >= 0
  double blobRadiusMinPx = 3.0;         // blob radius range, pixels
  double blobRadiusMaxPx = 10.0;        // blob radius range, pixels, >= min
  double hairDropout = 0.0;             // probability of no return on hair, [0, 1]
  double darkDropout = 0.0;             // probability of no return on dark surfaces, [0, 1]
  double darkLuminance = 50.0;          // albedo luminance (0-255) under which a surface counts as dark
  double flyingPixelProbability = 0.0;  // probability that a pixel at a depth edge flies, [0, 1]
  double edgeJumpMetres = 0.05;         // depth step between neighbours that makes an edge, metres
  double flyingMaxMetres = 0.25;        // farthest a flying pixel lands behind the edge, metres
};

// The named presets: "ideal", "structured-light", "tof", "harsh" (documented in sim/README.md).
Result<NoiseOptions> noisePreset(const std::string& name);
// Checks ranges; the error names the sim.noise key.
Status validateNoise(const NoiseOptions& options);

// What the surface under each pixel is, for material-dependent dropout.
struct SurfaceInfo {
  Image<std::uint8_t> hair;       // 1 where the hit is hair
  Image<std::uint8_t> luminance;  // albedo luminance of the hit, 0-255
};

// An ideal render turned into the head's frames.
struct DegradedFrame {
  DepthImage ideal;              // the ideal depth, mm, range-gated, no noise
  DepthImage depth;              // the degraded depth, mm, 0 = no return
  Image<std::uint8_t> holeMask;  // 255 where the ideal frame has a return and the degraded frame has none
};

// A 64-bit seed for one device's one frame (splitmix of the three), so frames are independent of order.
std::uint64_t frameSeed(std::uint64_t seed, std::uint64_t device, std::uint64_t frame);

// Degrades one ideal render; deterministic for a given seed. minRange/maxRange gate the depth (metres).
DegradedFrame degrade(const DepthRender& render, const SurfaceInfo& surface, const NoiseOptions& options,
                      double minRangeMetres, double maxRangeMetres, std::uint64_t seed);

}  // namespace station::sim
