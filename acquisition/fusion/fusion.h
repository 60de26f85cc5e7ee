#pragma once
// Range fusion: depth frames of calibrated range heads -> one triangle surface of the visitor (a Scan).
//
// Method: every depth image is filtered edge-aware (local plane fit, outlier and flying-pixel rejection,
// per-pixel incidence), the pixels allocate 8^3-voxel blocks of a sparse truncated signed distance volume
// in a narrow band around the observed surface, every allocated voxel is updated from every view
// (weighted by the measurement uncertainty sigma(z) = base + k z^2 and the incidence, free space carved
// where a view sees through), and marching cubes meshes the zero level only where every corner was
// observed. Holes stay holes; the floor and small floating components are cut away. Runs on all cores.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/result.h"
#include "drivers/api/device.h"

namespace station::acquisition {

// One depth image and the calibration of the head that took it. The image is borrowed, not copied.
struct DepthView {
  std::string deviceId;               // for messages and provenance
  const DepthImage* depth = nullptr;  // depth units (Calibration::depthScaleMetres), 0 = no return
  Calibration calibration;            // camera (size must match the image) + depth scale
};

// Parameters of fuseRange; mirrors the `fusion` config section (fusionConfigSchema documents each key).
struct FusionOptions {
  double voxelSize = 0.004;         // voxel edge, metres, [0.0005, 0.05]
  double truncationVoxels = 3.0;    // truncation distance of the signed distance, in voxels, [1.5, 12]
  double sigmaBaseMetres = 0.0005;  // depth uncertainty sigma(z) = base + perM2 * z^2: base, metres
  double sigmaPerMetre2 = 0.0025;   // depth uncertainty growth with depth squared, 1/metres
  int smoothRadiusPx = 2;           // half size of the edge-aware plane-fit window, pixels, [0, 6]; 0 = off
  double smoothJumpSigmas = 4.0;    // neighbours farther than this many sigma (plus slope) are outliers
  double minSupport = 0.4;          // share of the window that must agree with a pixel, else it is dropped
  double fillSupport = 0.4;         // a dropout pixel is interpolated when this share of its window agrees
                                    // and returns surround it on all four sides; 1 = never
  double minCosIncidence = 0.17;    // pixels seen more grazing than this (cos of the angle) are dropped
  double edgeJumpMetres = 0.03;     // depth step between neighbours that marks a depth edge, metres
  bool carve = true;  // free-space carving: views that see through a voxel push it outside, and a voxel seen
                      // through by at least as many views as saw a surface there is never meshed
  double carveWeight = 0.5;         // weight of a carving observation relative to a surface observation
  double minWeight = 0.05;          // marching cubes only where every corner has at least this weight
  double maxTsdfStep = 1.5;         // cells whose zero crossing jumps more than this (normalised) are skipped
  double minComponentShare = 0.01;  // components with fewer triangles than this share of the largest go
  double floorCutMetres = 0.005;    // surface below this height (the floor) is cut away, metres
  double boothRadiusMetres = 1.2;   // only points within this distance of the booth axis are fused, metres
  double maxHeightMetres = 2.5;     // only points below this height are fused, metres
  double maxMemoryMb = 2048.0;      // refuse to allocate a volume larger than this, MiB
};

// Counters of one fusion run, for logs and reports.
struct FusionStats {
  std::size_t views = 0;                  // views given
  std::size_t validPixels = 0;            // pixels with a return before filtering
  std::size_t keptPixels = 0;             // pixels kept by the filter
  std::size_t blocks = 0;                 // allocated 8^3 blocks
  std::size_t voxels = 0;                 // allocated voxels (blocks * 512)
  std::size_t bytes = 0;                  // peak memory of the volume and filtered images, bytes
  std::size_t componentsRemoved = 0;      // floating components removed
  std::size_t trianglesRemoved = 0;       // triangles of those components
  std::size_t floorTrianglesRemoved = 0;  // triangles cut away as floor
  double seconds = 0.0;                   // wall time of fuseRange, seconds
  double filterSeconds = 0.0;             // of which depth filtering
  double integrateSeconds = 0.0;          // block allocation and integration
  double extractSeconds = 0.0;            // marching cubes
  double cleanupSeconds = 0.0;            // floor cut, components, normals, confidence
};

// The fused surface plus per-vertex provenance for the fitting.
struct Scan {
  Mesh mesh;                            // world frame (H-Anim), metres, outward normals, counter-clockwise
  std::vector<float> confidence;        // per vertex, [0, 1]: 1 - exp(-sum over views of cos(incidence))
  std::vector<std::uint8_t> viewCount;  // per vertex: how many views saw it (imported scans: 1)
  FusionStats stats;                    // how the scan was made (not stored in files)
};

// Every key of the `fusion` section with defaults, ranges, units and one-line docs.
ConfigSchema fusionConfigSchema();
// FusionOptions from a config validated against a schema that includes fusionConfigSchema(); errors name
// the key.
Result<FusionOptions> fusionOptionsFromConfig(const Config& config);
// Checks ranges and consistency of options; the error names the fusion key.
Status validateFusionOptions(const FusionOptions& options);

// Fuses the views into one surface. Errors: no views, a view without an image, an image whose size does
// not match its calibration, an invalid camera or depth scale, no valid pixel in any view, no surface.
Result<Scan> fuseRange(std::span<const DepthView> views, const FusionOptions& options);

// Writes a scan as binary little-endian PLY (x y z, nx ny nz, confidence, views per vertex), atomically.
Status writeScan(const std::filesystem::path& plyPath, const Scan& scan);
// Reads a scan written by writeScan (any binary little-endian PLY with x y z, confidence and views vertex
// properties; normals optional, recomputed when absent). Errors name the file and what is missing.
Result<Scan> readScan(const std::filesystem::path& plyPath);

}  // namespace station::acquisition
