#pragma once
// Sparse truncated signed distance volume: 8^3-voxel blocks allocated only in a narrow band around the
// observed surface (memory follows the person, not the booth), integrated from filtered views on all cores.
// Positive = free space (outside), negative = behind the surface (inside). Internal to acquisition/fusion.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "acquisition/fusion/depth_filter.h"
#include "core/result.h"

namespace station::acquisition::detail {

// One voxel: normalised truncated signed distance, its weight and observation counters.
struct Voxel {
  float tsdf = 1.0f;           // [-1, 1], signed distance / truncation
  float weight = 0.0f;         // sum of observation weights (0 = never observed)
  float sumCos = 0.0f;         // sum over views seeing the surface here of cos(incidence)
  std::uint8_t views = 0;      // views whose truncation band contains the voxel (saturates at 255)
  std::uint8_t freeViews = 0;  // views that saw through the voxel (free space beyond the band, saturates)
  std::uint8_t pad[2] = {};    // explicit padding

  // Seen through by at least as many views as saw a surface here: free space (a phantom), never meshed.
  bool carved() const { return freeViews > 0 && freeViews >= views; }
};

class TsdfVolume {
 public:
  static constexpr int kBlockSide = 8;  // voxels per block edge
  static constexpr int kBlockVoxels = kBlockSide * kBlockSide * kBlockSide;

  explicit TsdfVolume(double voxelSize) : voxelSize_(voxelSize) {}

  // Allocates every block within the truncation band of a kept pixel inside the booth bounds. Errors when
  // the volume would exceed options.maxMemoryMb or nothing is in bounds.
  Status allocate(std::span<const FilteredView> views, const FusionOptions& options);
  // Updates every allocated voxel from every view (surface band, and free space when carving).
  void integrate(std::span<const FilteredView> views, const FusionOptions& options);

  double voxelSize() const { return voxelSize_; }
  std::size_t blockCount() const { return blockCoords_.size(); }
  std::size_t bytes() const;
  // Block coordinates (voxel coordinate / 8, floored) of block i.
  const Eigen::Vector3i& blockCoord(std::size_t i) const { return blockCoords_[i]; }
  // The voxels of block i (x fastest, then y, then z).
  const Voxel* blockVoxels(std::size_t i) const { return voxels_.data() + i * kBlockVoxels; }
  // Index of the block with these block coordinates, or -1 when not allocated.
  long findBlock(const Eigen::Vector3i& blockCoord) const;
  // The voxel at a global voxel coordinate (centre at coord * voxelSize), nullptr when not allocated.
  const Voxel* voxel(const Eigen::Vector3i& coord) const;

  // Packs block coordinates into one key (21 bits per axis).
  static std::uint64_t packKey(const Eigen::Vector3i& c);

 private:
  double voxelSize_;
  std::vector<Eigen::Vector3i> blockCoords_;
  std::vector<Voxel> voxels_;
  std::unordered_map<std::uint64_t, std::uint32_t> index_;
};

}  // namespace station::acquisition::detail
