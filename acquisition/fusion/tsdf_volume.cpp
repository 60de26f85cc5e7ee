#include "acquisition/fusion/tsdf_volume.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>

#include "core/parallel.h"

namespace station::acquisition::detail {
namespace {

constexpr std::int64_t kKeyOffset = 1 << 20;
constexpr std::uint64_t kKeyMask = (1u << 21) - 1;

// Floor division of a voxel coordinate by the block side.
int floorDiv(int v, int d) {
  return v >= 0 ? v / d : -((-v + d - 1) / d);
}

}  // namespace

std::uint64_t TsdfVolume::packKey(const Eigen::Vector3i& c) {
  const auto pack = [](int v) { return static_cast<std::uint64_t>(v + kKeyOffset) & kKeyMask; };
  return pack(c.x()) | (pack(c.y()) << 21) | (pack(c.z()) << 42);
}

std::size_t TsdfVolume::bytes() const {
  return voxels_.capacity() * sizeof(Voxel) + blockCoords_.capacity() * sizeof(Eigen::Vector3i) +
         index_.size() * (sizeof(std::uint64_t) + sizeof(std::uint32_t) + 2 * sizeof(void*));
}

long TsdfVolume::findBlock(const Eigen::Vector3i& blockCoord) const {
  const auto it = index_.find(packKey(blockCoord));
  return it == index_.end() ? -1 : static_cast<long>(it->second);
}

const Voxel* TsdfVolume::voxel(const Eigen::Vector3i& coord) const {
  const Eigen::Vector3i b(floorDiv(coord.x(), kBlockSide), floorDiv(coord.y(), kBlockSide),
                          floorDiv(coord.z(), kBlockSide));
  const long block = findBlock(b);
  if (block < 0) return nullptr;
  const Eigen::Vector3i l = coord - b * kBlockSide;
  return blockVoxels(static_cast<std::size_t>(block)) + l.x() + kBlockSide * (l.y() + kBlockSide * l.z());
}

Status TsdfVolume::allocate(std::span<const FilteredView> views, const FusionOptions& o) {
  const double mu = o.truncationVoxels * voxelSize_;
  const double blockSize = voxelSize_ * kBlockSide;
  const double halfBox = 1.5 * voxelSize_;
  const double minY = o.floorCutMetres - mu;
  const double radius2 = o.boothRadiusMetres * o.boothRadiusMetres;
  std::vector<std::vector<std::uint64_t>> perView(views.size());
  parallelFor(views.size(), 1, [&](std::size_t v0, std::size_t v1) {
    for (std::size_t vi = v0; vi < v1; ++vi) {
      const FilteredView& view = views[vi];
      const Eigen::Matrix3d worldFromCameraR = view.cameraFromWorldR.transpose();
      std::unordered_set<std::uint64_t> keys;
      keys.reserve(8192);
      const auto addPoint = [&](const Eigen::Vector3d& p) {
        const Eigen::Vector3i b(static_cast<int>(std::floor((p.x() + 0.5 * voxelSize_) / blockSize)),
                                static_cast<int>(std::floor((p.y() + 0.5 * voxelSize_) / blockSize)),
                                static_cast<int>(std::floor((p.z() + 0.5 * voxelSize_) / blockSize)));
        keys.insert(packKey(b));
      };
      for (int y = 0; y < view.height; y += 2) {
        for (int x = 0; x < view.width; x += 2) {
          const FilteredPixel& px = view.pixels[static_cast<std::size_t>(y) * view.width + x];
          if (px.depth <= 0) continue;
          const Eigen::Vector2d n = view.normalisedOf(x, y);
          const Eigen::Vector3d cam(n.x() * px.depth, n.y() * px.depth, px.depth);
          const Eigen::Vector3d p = worldFromCameraR * (cam - view.cameraFromWorldT);
          if (p.y() < minY || p.y() > o.maxHeightMetres) continue;
          if (p.x() * p.x() + p.z() * p.z() > radius2) continue;
          const Eigen::Vector3d dir = (p - view.centreWorld).normalized();
          addPoint(p - mu * dir);
          addPoint(p + mu * dir);
          for (int c = 0; c < 8; ++c) {
            addPoint(p + Eigen::Vector3d((c & 1) ? halfBox : -halfBox, (c & 2) ? halfBox : -halfBox,
                                         (c & 4) ? halfBox : -halfBox));
          }
        }
      }
      perView[vi].assign(keys.begin(), keys.end());
    }
  });
  std::vector<std::uint64_t> all;
  for (const auto& k : perView)
    all.insert(all.end(), k.begin(), k.end());
  perView.clear();
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  if (all.empty()) {
    return Error(ErrorCode::kFailedPrecondition,
                 "fusion: no depth return lies inside the booth bounds (fusion.booth_radius_m, "
                 "fusion.max_height_m, above fusion.floor_cut_m); check the calibration poses");
  }
  const double needMb = static_cast<double>(all.size()) * kBlockVoxels * sizeof(Voxel) / (1024.0 * 1024.0);
  if (needMb > o.maxMemoryMb) {
    return Error(
        ErrorCode::kFailedPrecondition,
        "fusion: the volume needs " + std::to_string(static_cast<long>(needMb)) +
            " MiB, above fusion.max_memory_mb = " + std::to_string(static_cast<long>(o.maxMemoryMb)) +
            "; raise fusion.voxel_size or the limit, or check the calibration");
  }
  blockCoords_.resize(all.size());
  index_.reserve(all.size() * 2);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const auto unpack = [](std::uint64_t v) {
      return static_cast<int>(static_cast<std::int64_t>(v & kKeyMask) - kKeyOffset);
    };
    blockCoords_[i] = Eigen::Vector3i(unpack(all[i]), unpack(all[i] >> 21), unpack(all[i] >> 42));
    index_.emplace(all[i], static_cast<std::uint32_t>(i));
  }
  voxels_.assign(all.size() * kBlockVoxels, Voxel{});
  return ok();
}

void TsdfVolume::integrate(std::span<const FilteredView> views, const FusionOptions& o) {
  const float mu = static_cast<float>(o.truncationVoxels * voxelSize_);
  const float invMu = 1.0f / mu;
  const float vs = static_cast<float>(voxelSize_);
  const float carveWeight = static_cast<float>(o.carveWeight);
  const bool carve = o.carve;
  struct ViewF {
    Eigen::Matrix3f r;
    Eigen::Vector3f t;
    float fx, fy, cx, cy;
    int width, height;
    bool distorted;
    const FilteredView* view;
  };
  std::vector<ViewF> vf;
  for (const FilteredView& v : views) {
    vf.push_back({v.cameraFromWorldR.cast<float>(), v.cameraFromWorldT.cast<float>(),
                  static_cast<float>(v.fx), static_cast<float>(v.fy), static_cast<float>(v.cx),
                  static_cast<float>(v.cy), v.width, v.height, v.distorted, &v});
  }
  parallelFor(blockCoords_.size(), 4, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      Voxel* block = voxels_.data() + b * kBlockVoxels;
      const Eigen::Vector3f origin = (blockCoords_[b] * kBlockSide).cast<float>() * vs;
      for (const ViewF& v : vf) {
        const Eigen::Vector3f stepX = v.r.col(0) * vs;
        const FilteredPixel* pixels = v.view->pixels.data();
        for (int lz = 0; lz < kBlockSide; ++lz) {
          for (int ly = 0; ly < kBlockSide; ++ly) {
            const Eigen::Vector3f p0 = origin + Eigen::Vector3f(0, ly * vs, lz * vs);
            Eigen::Vector3f cam = v.r * p0 + v.t;
            Voxel* row = block + kBlockSide * (ly + kBlockSide * lz);
            for (int lx = 0; lx < kBlockSide; ++lx, cam += stepX) {
              if (cam.z() <= 1e-4f) continue;
              long idx;
              if (v.distorted) {
                idx = v.view->pixelOf(cam.cast<double>());
                if (idx < 0) continue;
              } else {
                const float iz = 1.0f / cam.z();
                const float u = v.fx * cam.x() * iz + v.cx;
                const float w = v.fy * cam.y() * iz + v.cy;
                if (!(u >= 0.0f && w >= 0.0f && u < static_cast<float>(v.width) &&
                      w < static_cast<float>(v.height)))
                  continue;
                idx = static_cast<long>(w) * v.width + static_cast<long>(u);
              }
              const FilteredPixel& px = pixels[idx];
              if (px.depth <= 0.0f) continue;
              // Distance along the ray, projected on the fitted surface normal.
              const float rayScale = cam.norm() / cam.z();
              const float sdf = (px.depth - cam.z()) * rayScale * px.cosIncidence;
              if (sdf < -mu) continue;
              float obs;
              float w;
              Voxel& vox = row[lx];
              if (sdf > mu) {
                if (!carve || px.edge) continue;
                obs = 1.0f;
                w = carveWeight * px.weight;
                if (vox.freeViews < 255) ++vox.freeViews;
              } else {
                obs = sdf * invMu;
                w = px.weight;
                if (vox.views < 255) ++vox.views;
                vox.sumCos += px.cosIncidence;
              }
              const float total = vox.weight + w;
              vox.tsdf = (vox.tsdf * vox.weight + obs * w) / total;
              vox.weight = total;
            }
          }
        }
      }
    }
  });
}

}  // namespace station::acquisition::detail
