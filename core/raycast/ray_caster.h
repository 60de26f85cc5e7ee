#pragma once
// RayCaster: ray and closest-point queries on one triangle mesh (Embree 3 behind a pimpl).
// Every rtc* call of the project lives in ray_caster.cpp.

#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include "core/mesh.h"
#include "core/result.h"

namespace station {

struct RayCasterOptions {
  // RTC_SCENE_FLAG_ROBUST plus one sideways re-cast of misses that start inside the mesh's box: no leaks
  // through shared edges/vertices (~10% slower on camera rays, ~40% on normal projection).
  bool robust = true;
  bool highQualityBuild = false;  // RTC_BUILD_QUALITY_HIGH: slower build, faster queries
};

// One ray: origin, direction (need not be unit; t is in units of |direction|), [tNear, tFar].
// tNear below 0 is treated as 0 (Embree 3 rays start at or after their origin).
struct Ray {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f direction = Eigen::Vector3f::UnitZ();
  float tNear = 0.0f;
  float tFar = std::numeric_limits<float>::infinity();
};

// A ray hit. triangle == kNoHit when nothing was hit.
struct Hit {
  static constexpr std::uint32_t kNoHit = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t triangle = kNoHit;                   // index into the mesh's triangles
  float t = std::numeric_limits<float>::infinity();  // ray parameter; negative for a backward hit of a line
  float u = 0, v = 0;                                // barycentric: point = (1-u-v) a + u b + v c
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // unit geometric normal (a->b x a->c)
  bool hit() const { return triangle != kNoHit; }
};

// The closest surface point to a query point. triangle == Hit::kNoHit when none within the radius.
struct ClosestPoint {
  std::uint32_t triangle = Hit::kNoHit;
  Eigen::Vector3f point = Eigen::Vector3f::Zero();
  float distance = std::numeric_limits<float>::infinity();
  float u = 0, v = 0;  // barycentric of `point` in the triangle
  bool found() const { return triangle != Hit::kNoHit; }
};

class RayCaster {
 public:
  // Builds the acceleration structure over a copy of the mesh (positions as float).
  static Result<RayCaster> build(const Mesh& mesh, const RayCasterOptions& options = {});
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  ~RayCaster();

  std::size_t triangleCount() const;

  // First hit along the ray within [tNear, tFar].
  Hit closestHit(const Ray& ray) const;
  // Any hit within [tNear, tFar] (shadow/visibility test); true if occluded.
  bool occluded(const Ray& ray) const;
  // Nearest hit along the whole line origin + t * direction, |t| <= maxT, both directions (the paper's
  // normal projection). The returned t is signed: negative when the hit lies behind the origin.
  Hit nearestAlongLine(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                       float maxT = std::numeric_limits<float>::infinity()) const;
  // Closest point on the surface within maxDistance.
  ClosestPoint closestPoint(const Eigen::Vector3f& point,
                            float maxDistance = std::numeric_limits<float>::infinity()) const;

  // Batch forms: out.size() must equal the input size; run on all cores with packets where it helps.
  void closestHits(std::span<const Ray> rays, std::span<Hit> out) const;
  void occludedBatch(std::span<const Ray> rays, std::span<std::uint8_t> out) const;
  void nearestAlongLines(std::span<const Eigen::Vector3f> origins,
                         std::span<const Eigen::Vector3f> directions, float maxT, std::span<Hit> out) const;
  void closestPoints(std::span<const Eigen::Vector3f> points, float maxDistance,
                     std::span<ClosestPoint> out) const;

 private:
  struct Impl;
  explicit RayCaster(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace station
