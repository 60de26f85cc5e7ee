#include <cmath>
#include <string>

#include "acquisition/fusion/fusion.h"

namespace station::acquisition {
namespace {

Error keyError(const std::string& key, const std::string& what) {
  return Error(ErrorCode::kInvalidArgument, "fusion." + key + ": " + what);
}

// Checks lo <= value <= hi (finite); the message names the key.
Status inRange(const std::string& key, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    return keyError(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                             std::to_string(value));
  }
  return ok();
}

}  // namespace

ConfigSchema fusionConfigSchema() {
  const FusionOptions d;
  ConfigSchema s;
  s.addDouble("fusion.voxel_size", d.voxelSize, 0.0005, 0.05, "m",
              "edge of one voxel of the distance volume");
  s.addDouble("fusion.truncation_voxels", d.truncationVoxels, 1.5, 12, "voxels",
              "truncation distance of the signed distance, in voxels");
  s.addDouble("fusion.sigma_base_m", d.sigmaBaseMetres, 0, 0.05, "m",
              "depth uncertainty sigma(z) = base + per_m2 * z^2: the base (weights, outlier test)");
  s.addDouble("fusion.sigma_per_m2", d.sigmaPerMetre2, 0, 0.1, "1/m",
              "depth uncertainty growth with depth squared");
  s.addInt("fusion.smooth_radius_px", d.smoothRadiusPx, 0, 6, "px",
           "half size of the edge-aware plane-fit window that averages depth noise; 0 = raw depth");
  s.addDouble("fusion.smooth_jump_sigmas", d.smoothJumpSigmas, 1, 20, "sigma",
              "neighbours farther than this many sigma (plus a 60 degree slope) from a pixel are outliers");
  s.addDouble("fusion.min_support", d.minSupport, 0, 1, "",
              "share of the window that must agree with a pixel, else it is dropped (flying pixels, specks)");
  s.addDouble("fusion.fill_support", d.fillSupport, 0, 1, "",
              "a dropout pixel is interpolated when this share of its window agrees and returns surround it; "
              "1 = never");
  s.addDouble("fusion.min_cos_incidence", d.minCosIncidence, 0, 1, "",
              "pixels seen more grazing than this cosine of the incidence angle are dropped");
  s.addDouble("fusion.edge_jump_m", d.edgeJumpMetres, 0.001, 1, "m",
              "depth step between neighbours that marks a depth edge (edge pixels never carve)");
  s.addBool("fusion.carve", d.carve, "free-space carving: views that see through a voxel push it outside");
  s.addDouble("fusion.carve_weight", d.carveWeight, 0, 10, "",
              "weight of a free-space observation relative to a surface observation");
  s.addDouble("fusion.min_weight", d.minWeight, 0, 100, "",
              "surface only in cells whose eight corners have at least this observation weight");
  s.addDouble("fusion.max_tsdf_step", d.maxTsdfStep, 0.05, 2, "",
              "cells whose zero crossing jumps more than this (normalised distance) are not meshed");
  s.addDouble("fusion.min_component_share", d.minComponentShare, 0, 1, "",
              "components with fewer triangles than this share of the largest are removed");
  s.addDouble("fusion.floor_cut_m", d.floorCutMetres, -1, 0.5, "m",
              "surface below this height (the floor) is cut");
  s.addDouble("fusion.booth_radius_m", d.boothRadiusMetres, 0.1, 10, "m",
              "only points within this distance of the booth axis are fused");
  s.addDouble("fusion.max_height_m", d.maxHeightMetres, 0.1, 5, "m",
              "only points below this height are fused");
  s.addDouble("fusion.max_memory_mb", d.maxMemoryMb, 1, 1 << 20, "MiB", "refuse volumes larger than this");
  return s;
}

Status validateFusionOptions(const FusionOptions& o) {
  STATION_TRY(inRange("voxel_size", o.voxelSize, 0.0005, 0.05));
  STATION_TRY(inRange("truncation_voxels", o.truncationVoxels, 1.5, 12));
  STATION_TRY(inRange("sigma_base_m", o.sigmaBaseMetres, 0, 0.05));
  STATION_TRY(inRange("sigma_per_m2", o.sigmaPerMetre2, 0, 0.1));
  if (o.sigmaBaseMetres + o.sigmaPerMetre2 <= 0) {
    return keyError("sigma_base_m", "sigma_base_m and sigma_per_m2 cannot both be 0 (no uncertainty model)");
  }
  STATION_TRY(inRange("smooth_radius_px", o.smoothRadiusPx, 0, 6));
  STATION_TRY(inRange("smooth_jump_sigmas", o.smoothJumpSigmas, 1, 20));
  STATION_TRY(inRange("min_support", o.minSupport, 0, 1));
  STATION_TRY(inRange("fill_support", o.fillSupport, 0, 1));
  STATION_TRY(inRange("min_cos_incidence", o.minCosIncidence, 0, 1));
  STATION_TRY(inRange("edge_jump_m", o.edgeJumpMetres, 0.001, 1));
  STATION_TRY(inRange("carve_weight", o.carveWeight, 0, 10));
  STATION_TRY(inRange("min_weight", o.minWeight, 0, 100));
  STATION_TRY(inRange("max_tsdf_step", o.maxTsdfStep, 0.05, 2));
  STATION_TRY(inRange("min_component_share", o.minComponentShare, 0, 1));
  STATION_TRY(inRange("floor_cut_m", o.floorCutMetres, -1, 0.5));
  STATION_TRY(inRange("booth_radius_m", o.boothRadiusMetres, 0.1, 10));
  STATION_TRY(inRange("max_height_m", o.maxHeightMetres, 0.1, 5));
  if (o.maxHeightMetres <= o.floorCutMetres) {
    return keyError("max_height_m", "must be above fusion.floor_cut_m");
  }
  STATION_TRY(inRange("max_memory_mb", o.maxMemoryMb, 1, 1 << 20));
  return ok();
}

Result<FusionOptions> fusionOptionsFromConfig(const Config& c) {
  FusionOptions o;
  o.voxelSize = c.getDouble("fusion.voxel_size");
  o.truncationVoxels = c.getDouble("fusion.truncation_voxels");
  o.sigmaBaseMetres = c.getDouble("fusion.sigma_base_m");
  o.sigmaPerMetre2 = c.getDouble("fusion.sigma_per_m2");
  o.smoothRadiusPx = static_cast<int>(c.getInt("fusion.smooth_radius_px"));
  o.smoothJumpSigmas = c.getDouble("fusion.smooth_jump_sigmas");
  o.minSupport = c.getDouble("fusion.min_support");
  o.fillSupport = c.getDouble("fusion.fill_support");
  o.minCosIncidence = c.getDouble("fusion.min_cos_incidence");
  o.edgeJumpMetres = c.getDouble("fusion.edge_jump_m");
  o.carve = c.getBool("fusion.carve");
  o.carveWeight = c.getDouble("fusion.carve_weight");
  o.minWeight = c.getDouble("fusion.min_weight");
  o.maxTsdfStep = c.getDouble("fusion.max_tsdf_step");
  o.minComponentShare = c.getDouble("fusion.min_component_share");
  o.floorCutMetres = c.getDouble("fusion.floor_cut_m");
  o.boothRadiusMetres = c.getDouble("fusion.booth_radius_m");
  o.maxHeightMetres = c.getDouble("fusion.max_height_m");
  o.maxMemoryMb = c.getDouble("fusion.max_memory_mb");
  STATION_TRY(validateFusionOptions(o));
  return o;
}

}  // namespace station::acquisition
