#include "core/raycast/ray_caster.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/log.h"
#include "core/parallel.h"

namespace station {
namespace {

// Debian's Embree is built with ray masks: a ray with mask 0 would hit nothing.
constexpr unsigned kAllMask = 0xFFFFFFFFu;
constexpr std::size_t kPacketSize = 16;
constexpr std::size_t kRayGrain = 512;  // rays per parallel chunk (32 packets): enough work per task
constexpr std::size_t kPointGrain = 256;
// Below this many queries, sorting them spatially costs more than the cache misses it saves.
constexpr std::size_t kMortonMinQueries = 2048;
// Sideways shift of a re-cast ray, relative to the scene size plus the origin's distance from it.
constexpr float kLeakShift = 1e-6f;
constexpr int kLeakRetries = 1;

std::shared_ptr<spdlog::logger> raycastLog() {
  static const std::shared_ptr<spdlog::logger> instance = logger("raycast");
  return instance;
}

const char* embreeErrorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "none";
    case RTC_ERROR_UNKNOWN:
      return "unknown";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unrecognised";
}

// What the device's error callback saw; build() turns the first one into an Error.
struct DeviceErrors {
  std::mutex mutex;
  RTCError firstCode = RTC_ERROR_NONE;
  std::string firstMessage;
  std::size_t count = 0;

  bool any() {
    std::lock_guard lock(mutex);
    return count > 0;
  }
  std::string describe() {
    std::lock_guard lock(mutex);
    return std::string(embreeErrorName(firstCode)) + ": " + firstMessage;
  }
};

void onDeviceError(void* userPtr, RTCError code, const char* text) {
  auto* errors = static_cast<DeviceErrors*>(userPtr);
  const std::string message = text ? text : "";
  raycastLog()->error("Embree error ({}): {}", embreeErrorName(code), message);
  std::lock_guard lock(errors->mutex);
  if (errors->count++ == 0) {
    errors->firstCode = code;
    errors->firstMessage = message;
  }
}

struct TrianglePoint {
  Eigen::Vector3f point;
  float u, v;  // point = (1-u-v) a + u b + v c
};

// Closest point on segment [a, b] to p, as the parameter along it.
inline float segmentParameter(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const Eigen::Vector3f ab = b - a;
  const float lengthSq = ab.squaredNorm();
  if (!(lengthSq > 0.0f)) return 0.0f;
  return std::clamp((p - a).dot(ab) / lengthSq, 0.0f, 1.0f);
}

// Zero-area triangles: the closest point lies on one of the three edges.
TrianglePoint closestOnDegenerateTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                          const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  const float sAb = segmentParameter(p, a, b);
  const float sAc = segmentParameter(p, a, c);
  const float sBc = segmentParameter(p, b, c);
  const TrianglePoint candidates[3] = {
      {a + sAb * (b - a), sAb, 0.0f}, {a + sAc * (c - a), 0.0f, sAc}, {b + sBc * (c - b), 1.0f - sBc, sBc}};
  const TrianglePoint* best = &candidates[0];
  float bestSq = (candidates[0].point - p).squaredNorm();
  for (int i = 1; i < 3; ++i) {
    const float d = (candidates[i].point - p).squaredNorm();
    if (d < bestSq) {
      bestSq = d;
      best = &candidates[i];
    }
  }
  return *best;
}

// Ericson, Real-Time Collision Detection §5.1.5: classify p against the Voronoi regions of the
// vertices, then the edges, then the face, using only dot products (no normal, no square root).
TrianglePoint closestOnTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a;
  const Eigen::Vector3f ac = c - a;
  const Eigen::Vector3f ap = p - a;
  const float d1 = ab.dot(ap);
  const float d2 = ac.dot(ap);
  if (d1 <= 0.0f && d2 <= 0.0f) return {a, 0.0f, 0.0f};

  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp);
  const float d4 = ac.dot(bp);
  if (d3 >= 0.0f && d4 <= d3) return {b, 1.0f, 0.0f};

  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) {
    // d1 - d3 = |ab|^2, zero only when a == b.
    const float den = d1 - d3;
    const float s = den > 0.0f ? d1 / den : 0.0f;
    return {a + s * ab, s, 0.0f};
  }

  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp);
  const float d6 = ac.dot(cp);
  if (d6 >= 0.0f && d5 <= d6) return {c, 0.0f, 1.0f};

  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) {
    const float den = d2 - d6;
    const float s = den > 0.0f ? d2 / den : 0.0f;
    return {a + s * ac, 0.0f, s};
  }

  const float va = d3 * d6 - d5 * d4;
  const float e43 = d4 - d3;
  const float e56 = d5 - d6;
  if (va <= 0.0f && e43 >= 0.0f && e56 >= 0.0f) {
    const float den = e43 + e56;
    const float s = den > 0.0f ? e43 / den : 0.0f;
    return {b + s * (c - b), 1.0f - s, s};
  }

  // va + vb + vc = |ab x ac|^2 in exact arithmetic; not positive means a (near-)degenerate triangle.
  const float sum = va + vb + vc;
  if (!(sum > 0.0f)) return closestOnDegenerateTriangle(p, a, b, c);
  const float v = vb / sum;
  const float w = vc / sum;
  return {a + v * ab + w * ac, v, w};
}

inline void setRay(RTCRay& out, const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float tNear,
                   float tFar) {
  out.org_x = origin.x();
  out.org_y = origin.y();
  out.org_z = origin.z();
  // Embree 3 requires tnear >= 0; the comparison also maps NaN to 0.
  out.tnear = tNear > 0.0f ? tNear : 0.0f;
  out.dir_x = direction.x();
  out.dir_y = direction.y();
  out.dir_z = direction.z();
  out.time = 0.0f;
  out.tfar = tFar;
  out.mask = kAllMask;
  out.id = 0;
  out.flags = 0;
}

inline void clearHit(RTCHit& hit) {
  hit.geomID = RTC_INVALID_GEOMETRY_ID;
  hit.primID = RTC_INVALID_GEOMETRY_ID;
  hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

inline void setLane(RTCRayHit16& packet, std::size_t lane, const Eigen::Vector3f& origin,
                    const Eigen::Vector3f& direction, float tNear, float tFar) {
  RTCRay16& r = packet.ray;
  r.org_x[lane] = origin.x();
  r.org_y[lane] = origin.y();
  r.org_z[lane] = origin.z();
  r.tnear[lane] = tNear > 0.0f ? tNear : 0.0f;
  r.dir_x[lane] = direction.x();
  r.dir_y[lane] = direction.y();
  r.dir_z[lane] = direction.z();
  r.time[lane] = 0.0f;
  r.tfar[lane] = tFar;
  r.mask[lane] = kAllMask;
  r.id[lane] = static_cast<unsigned>(lane);
  r.flags[lane] = 0;
  packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
  packet.hit.primID[lane] = RTC_INVALID_GEOMETRY_ID;
  packet.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
}

inline void setLane(RTCRay16& r, std::size_t lane, const Ray& ray) {
  r.org_x[lane] = ray.origin.x();
  r.org_y[lane] = ray.origin.y();
  r.org_z[lane] = ray.origin.z();
  r.tnear[lane] = ray.tNear > 0.0f ? ray.tNear : 0.0f;
  r.dir_x[lane] = ray.direction.x();
  r.dir_y[lane] = ray.direction.y();
  r.dir_z[lane] = ray.direction.z();
  r.time[lane] = 0.0f;
  r.tfar[lane] = ray.tFar;
  r.mask[lane] = kAllMask;
  r.id[lane] = static_cast<unsigned>(lane);
  r.flags[lane] = 0;
}

// Lanes past `count` are switched off and given an empty segment so nothing reads garbage.
inline void prepareValid(int (&valid)[kPacketSize], std::size_t count) {
  for (std::size_t lane = 0; lane < kPacketSize; ++lane)
    valid[lane] = lane < count ? -1 : 0;
}

// Spreads the low 10 bits of x to every third bit (Morton interleaving).
inline std::uint32_t spreadBits(std::uint32_t x) {
  x &= 0x3FF;
  x = (x | (x << 16)) & 0x030000FF;
  x = (x | (x << 8)) & 0x0300F00F;
  x = (x | (x << 4)) & 0x030C30C3;
  x = (x | (x << 2)) & 0x09249249;
  return x;
}

}  // namespace

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  DeviceErrors errors;
  // Four floats per vertex: Embree reads 16 bytes per vertex, so the padding keeps the last one in bounds.
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;    // three per triangle
  std::vector<Eigen::Vector3f> normals;  // unit geometric normal per triangle (zero if degenerate)
  Eigen::AlignedBox3f bounds;
  bool retryLeaks = false;       // re-cast misses that may have slipped through a vertex (robust mode)
  Eigen::AlignedBox3f retryBox;  // bounds grown a little: only misses starting inside it are re-cast
  float extent = 0.0f;           // largest side of the bounds, scale of the retry shift

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  Eigen::Vector3f vertex(std::uint32_t index) const {
    const float* p = vertices.data() + 4 * static_cast<std::size_t>(index);
    return {p[0], p[1], p[2]};
  }

  Hit makeHit(unsigned primId, float t, float u, float v) const {
    Hit hit;
    hit.triangle = primId;
    hit.t = t;
    hit.u = u;
    hit.v = v;
    hit.normal = normals[primId];
    return hit;
  }

  Hit intersectOnce(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float tNear,
                    float tFar) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rayHit;
    setRay(rayHit.ray, origin, direction, tNear, tFar);
    clearHit(rayHit.hit);
    rtcIntersect1(scene, &context, &rayHit);
    if (rayHit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
    return makeHit(rayHit.hit.primID, rayHit.ray.tfar, rayHit.hit.u, rayHit.hit.v);
  }

  bool occludedOnce(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float tNear,
                    float tFar) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray;
    setRay(ray, origin, direction, tNear, tFar);
    rtcOccluded1(scene, &context, &ray);
    // Embree marks an occluded ray by setting tfar to -inf.
    return ray.tfar == -std::numeric_limits<float>::infinity();
  }

  // Embree's robust Plücker test is watertight along shared edges but not at shared vertices: rounding
  // can make a ray through a vertex miss every triangle of its fan (~1e-4 of such rays, ~5% without the
  // robust flag). A miss is re-cast once from an origin moved sideways by a millionth of the scene size,
  // far outside the rounding band and far below any tolerance of ours. Only rays that start inside the
  // mesh's box are re-cast: a ray from outside that slips through a closed mesh hits its far side (a
  // retry on misses cannot fix that), and camera rays would pay ~30% for nothing.
  bool mayHaveLeaked(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float tNear) const {
    if (!retryLeaks) return false;
    const Eigen::Vector3f start = origin + (tNear > 0.0f ? tNear : 0.0f) * direction;
    return retryBox.contains(start) && direction.squaredNorm() > 0.0f;
  }

  // Origin of a retry: moved perpendicular to the ray (a further attempt turns 90 degrees about it).
  Eigen::Vector3f shiftedOrigin(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                                int attempt) const {
    int axis = 0;
    const Eigen::Vector3f absDir = direction.cwiseAbs();
    if (absDir.y() < absDir[axis]) axis = 1;
    if (absDir.z() < absDir[axis]) axis = 2;
    const Eigen::Vector3f unitDir = direction.normalized();
    Eigen::Vector3f side = unitDir.cross(Eigen::Vector3f::Unit(axis)).normalized();
    if (attempt == 1) side = unitDir.cross(side);
    const float scale = extent + (origin - retryBox.center()).cwiseAbs().maxCoeff();
    return origin + (kLeakShift * scale) * side;
  }

  Hit retryMiss(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float tNear,
                float tFar) const {
    for (int attempt = 0; attempt < kLeakRetries; ++attempt) {
      const Hit hit = intersectOnce(shiftedOrigin(origin, direction, attempt), direction, tNear, tFar);
      if (hit.hit()) return hit;
    }
    return {};
  }

  Hit intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float tNear,
                float tFar) const {
    const Hit hit = intersectOnce(origin, direction, tNear, tFar);
    if (hit.hit() || !mayHaveLeaked(origin, direction, tNear)) return hit;
    return retryMiss(origin, direction, tNear, tFar);
  }

  bool occluded(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float tNear,
                float tFar) const {
    if (occludedOnce(origin, direction, tNear, tFar)) return true;
    if (!mayHaveLeaked(origin, direction, tNear)) return false;
    for (int attempt = 0; attempt < kLeakRetries; ++attempt) {
      if (occludedOnce(shiftedOrigin(origin, direction, attempt), direction, tNear, tFar)) return true;
    }
    return false;
  }

  Hit line(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float maxT) const {
    if (!(maxT >= 0.0f)) return {};
    const Hit forward = intersect(origin, direction, 0.0f, maxT);
    // The backward search only needs to beat the forward hit, which prunes its traversal.
    const float backLimit = forward.hit() ? forward.t : maxT;
    Hit backward = intersect(origin, -direction, 0.0f, backLimit);
    if (backward.hit() && (!forward.hit() || backward.t < forward.t)) {
      backward.t = -backward.t;
      return backward;
    }
    return forward;
  }

  struct PointQueryState {
    const Impl* impl;
    Eigen::Vector3f point;
    float bestSq;
    ClosestPoint best;
  };
  ClosestPoint closest(const Eigen::Vector3f& point, float maxDistance) const;
  static bool pointQueryCallback(RTCPointQueryFunctionArguments* args);

  template <class Fill, class Read>
  void packets16(std::size_t begin, std::size_t end, RTCIntersectContextFlags flags, Fill&& fill,
                 Read&& read) const;
};

bool RayCaster::Impl::pointQueryCallback(RTCPointQueryFunctionArguments* args) {
  auto* state = static_cast<PointQueryState*>(args->userPtr);
  const Impl& self = *state->impl;
  const std::uint32_t* tri = self.indices.data() + 3 * static_cast<std::size_t>(args->primID);
  const TrianglePoint candidate =
      closestOnTriangle(state->point, self.vertex(tri[0]), self.vertex(tri[1]), self.vertex(tri[2]));
  const float distanceSq = (candidate.point - state->point).squaredNorm();
  // The first candidate may sit exactly on maxDistance (inclusive); later ones must be strictly closer.
  const bool better = state->best.found() ? distanceSq < state->bestSq : distanceSq <= state->bestSq;
  if (!better) return false;
  state->bestSq = distanceSq;
  state->best.triangle = args->primID;
  state->best.point = candidate.point;
  state->best.u = candidate.u;
  state->best.v = candidate.v;
  state->best.distance = std::sqrt(distanceSq);
  // Shrinking the radius lets Embree cull every box farther than the best triangle so far.
  if (state->best.distance < args->query->radius) {
    args->query->radius = state->best.distance;
    return true;
  }
  return false;
}

ClosestPoint RayCaster::Impl::closest(const Eigen::Vector3f& point, float maxDistance) const {
  if (!(maxDistance >= 0.0f) || !point.allFinite()) return {};
  PointQueryState state{this, point, maxDistance * maxDistance, {}};
  RTCPointQuery query;
  query.x = point.x();
  query.y = point.y();
  query.z = point.z();
  query.time = 0.0f;
  query.radius = maxDistance;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(scene, &query, &context, &Impl::pointQueryCallback, &state);
  return state.best;
}

template <class Fill, class Read>
void RayCaster::Impl::packets16(std::size_t begin, std::size_t end, RTCIntersectContextFlags flags,
                                Fill&& fill, Read&& read) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = flags;
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[kPacketSize];
  for (std::size_t first = begin; first < end; first += kPacketSize) {
    const std::size_t count = std::min(kPacketSize, end - first);
    prepareValid(valid, count);
    for (std::size_t lane = 0; lane < kPacketSize; ++lane) {
      if (lane < count) {
        fill(packet, lane, first + lane);
      } else {
        setLane(packet, lane, Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ(), 0.0f, -1.0f);
      }
    }
    rtcIntersect16(valid, scene, &context, &packet);
    for (std::size_t lane = 0; lane < count; ++lane) {
      Hit hit;
      if (packet.hit.geomID[lane] != RTC_INVALID_GEOMETRY_ID) {
        hit = makeHit(packet.hit.primID[lane], packet.ray.tfar[lane], packet.hit.u[lane], packet.hit.v[lane]);
      } else {
        // A miss leaves the segment untouched, so these are the values the single-ray path sees.
        const Eigen::Vector3f origin(packet.ray.org_x[lane], packet.ray.org_y[lane], packet.ray.org_z[lane]);
        const Eigen::Vector3f direction(packet.ray.dir_x[lane], packet.ray.dir_y[lane],
                                        packet.ray.dir_z[lane]);
        if (mayHaveLeaked(origin, direction, packet.ray.tnear[lane])) {
          hit = retryMiss(origin, direction, packet.ray.tnear[lane], packet.ray.tfar[lane]);
        }
      }
      read(first + lane, hit);
    }
  }
}

RayCaster::RayCaster(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;
RayCaster::~RayCaster() = default;

Result<RayCaster> RayCaster::build(const Mesh& mesh, const RayCasterOptions& options) {
  // Embree accepts NaNs and bad indices silently (or crashes in the build), so refuse them here.
  if (mesh.positions.empty()) {
    return Error(ErrorCode::kInvalidArgument, "ray caster: the mesh has no vertices");
  }
  if (mesh.triangles.empty()) {
    return Error(ErrorCode::kInvalidArgument, "ray caster: the mesh has no triangles");
  }
  if (mesh.positions.size() >= RTC_INVALID_GEOMETRY_ID || mesh.triangles.size() >= RTC_INVALID_GEOMETRY_ID) {
    return Error(ErrorCode::kInvalidArgument,
                 "ray caster: the mesh has more than 2^32-1 vertices or triangles");
  }
  const std::size_t vertexCount = mesh.positions.size();
  const std::size_t triangleCount = mesh.triangles.size();

  auto impl = std::make_unique<Impl>();
  impl->vertices.resize(4 * vertexCount);
  for (std::size_t i = 0; i < vertexCount; ++i) {
    const Eigen::Vector3f p = mesh.positions[i].cast<float>();
    if (!p.allFinite()) {
      const Vec3& d = mesh.positions[i];
      return Error(ErrorCode::kInvalidArgument,
                   "ray caster: vertex " + std::to_string(i) + " is not finite in single precision (" +
                       std::to_string(d.x()) + ", " + std::to_string(d.y()) + ", " + std::to_string(d.z()) +
                       "); fix or drop it before building");
    }
    float* out = impl->vertices.data() + 4 * i;
    out[0] = p.x();
    out[1] = p.y();
    out[2] = p.z();
    out[3] = 0.0f;
    impl->bounds.extend(p);
  }
  impl->indices.resize(3 * triangleCount);
  impl->normals.resize(triangleCount);
  for (std::size_t t = 0; t < triangleCount; ++t) {
    const Tri& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] >= vertexCount) {
        return Error(ErrorCode::kInvalidArgument, "ray caster: triangle " + std::to_string(t) +
                                                      " references vertex " + std::to_string(tri[k]) +
                                                      " but the mesh has " + std::to_string(vertexCount) +
                                                      " vertices");
      }
      impl->indices[3 * t + k] = tri[k];
    }
    // From the double positions so the normal is as exact as the input allows.
    const Vec3 n = (mesh.positions[tri[1]] - mesh.positions[tri[0]])
                       .cross(mesh.positions[tri[2]] - mesh.positions[tri[0]]);
    const double length = n.norm();
    impl->normals[t] = length > 0.0 ? Eigen::Vector3f((n / length).cast<float>()) : Eigen::Vector3f::Zero();
  }

  impl->retryLeaks = options.robust;
  impl->extent = impl->bounds.sizes().maxCoeff();
  impl->retryBox = impl->bounds;
  const float margin = 1e-4f * impl->extent + 1e-6f;
  impl->retryBox.extend(impl->bounds.max() + Eigen::Vector3f::Constant(margin));
  impl->retryBox.extend(impl->bounds.min() - Eigen::Vector3f::Constant(margin));

  const auto start = std::chrono::steady_clock::now();
  impl->device = rtcNewDevice(nullptr);
  if (!impl->device) {
    return Error(ErrorCode::kInternal, std::string("ray caster: could not create the Embree device (") +
                                           embreeErrorName(rtcGetDeviceError(nullptr)) + ")");
  }
  rtcSetDeviceErrorFunction(impl->device, &onDeviceError, &impl->errors);

  RTCGeometry geometry = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (geometry) {
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, impl->vertices.data(),
                               0, 4 * sizeof(float), vertexCount);
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, impl->indices.data(), 0,
                               3 * sizeof(std::uint32_t), triangleCount);
    rtcCommitGeometry(geometry);
    impl->scene = rtcNewScene(impl->device);
    if (impl->scene) {
      rtcSetSceneFlags(impl->scene, options.robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
      rtcSetSceneBuildQuality(impl->scene,
                              options.highQualityBuild ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM);
      rtcAttachGeometry(impl->scene, geometry);
    }
    // The scene holds its own reference once attached.
    rtcReleaseGeometry(geometry);
    if (impl->scene && !impl->errors.any()) rtcCommitScene(impl->scene);
  }
  if (impl->errors.any() || !geometry || !impl->scene) {
    return Error(ErrorCode::kInternal, "ray caster: Embree could not build the scene of " +
                                           std::to_string(triangleCount) + " triangles (" +
                                           impl->errors.describe() + ")");
  }
  const double buildMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  raycastLog()->debug("built {} BVH over {} triangles in {:.2f} ms", options.robust ? "robust" : "fast",
                      triangleCount, buildMs);
  return RayCaster(std::move(impl));
}

std::size_t RayCaster::triangleCount() const {
  return impl_ ? impl_->normals.size() : 0;
}

Hit RayCaster::closestHit(const Ray& ray) const {
  if (!impl_) return {};
  return impl_->intersect(ray.origin, ray.direction, ray.tNear, ray.tFar);
}

bool RayCaster::occluded(const Ray& ray) const {
  if (!impl_) return false;
  return impl_->occluded(ray.origin, ray.direction, ray.tNear, ray.tFar);
}

Hit RayCaster::nearestAlongLine(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                                float maxT) const {
  if (!impl_) return {};
  return impl_->line(origin, direction, maxT);
}

ClosestPoint RayCaster::closestPoint(const Eigen::Vector3f& point, float maxDistance) const {
  if (!impl_) return {};
  return impl_->closest(point, maxDistance);
}

namespace {

// Batch sizes that disagree are a caller bug: assert in debug, log and do the common prefix otherwise.
std::size_t batchCount(std::size_t in, std::size_t out, const char* what) {
  assert(in == out);
  if (in != out)
    raycastLog()->error("{}: {} inputs but {} outputs; processing {}", what, in, out, std::min(in, out));
  return std::min(in, out);
}

}  // namespace

void RayCaster::closestHits(std::span<const Ray> rays, std::span<Hit> out) const {
  const std::size_t count = batchCount(rays.size(), out.size(), "closestHits");
  if (!impl_) {
    std::fill_n(out.begin(), count, Hit{});
    return;
  }
  const Impl& impl = *impl_;
  parallelFor(count, kRayGrain, [&](std::size_t begin, std::size_t end) {
    impl.packets16(
        begin, end, RTC_INTERSECT_CONTEXT_FLAG_COHERENT,
        [&](RTCRayHit16& packet, std::size_t lane, std::size_t i) {
          const Ray& ray = rays[i];
          setLane(packet, lane, ray.origin, ray.direction, ray.tNear, ray.tFar);
        },
        [&](std::size_t i, const Hit& hit) { out[i] = hit; });
  });
}

void RayCaster::occludedBatch(std::span<const Ray> rays, std::span<std::uint8_t> out) const {
  const std::size_t count = batchCount(rays.size(), out.size(), "occludedBatch");
  if (!impl_) {
    std::fill_n(out.begin(), count, std::uint8_t{0});
    return;
  }
  const Impl& impl = *impl_;
  parallelFor(count, kRayGrain, [&](std::size_t begin, std::size_t end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRay16 packet;
    alignas(64) int valid[kPacketSize];
    const Ray idle{Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitZ(), 0.0f, -1.0f};
    for (std::size_t first = begin; first < end; first += kPacketSize) {
      const std::size_t n = std::min(kPacketSize, end - first);
      prepareValid(valid, n);
      for (std::size_t lane = 0; lane < kPacketSize; ++lane)
        setLane(packet, lane, lane < n ? rays[first + lane] : idle);
      rtcOccluded16(valid, impl.scene, &context, &packet);
      for (std::size_t lane = 0; lane < n; ++lane) {
        const Ray& ray = rays[first + lane];
        bool blocked = packet.tfar[lane] == -std::numeric_limits<float>::infinity();
        if (!blocked && impl.mayHaveLeaked(ray.origin, ray.direction, ray.tNear)) {
          for (int attempt = 0; attempt < kLeakRetries && !blocked; ++attempt) {
            blocked = impl.occludedOnce(impl.shiftedOrigin(ray.origin, ray.direction, attempt), ray.direction,
                                        ray.tNear, ray.tFar);
          }
        }
        out[first + lane] = blocked ? 1 : 0;
      }
    }
  });
}

void RayCaster::nearestAlongLines(std::span<const Eigen::Vector3f> origins,
                                  std::span<const Eigen::Vector3f> directions, float maxT,
                                  std::span<Hit> out) const {
  const std::size_t count =
      batchCount(std::min(origins.size(), directions.size()), out.size(), "nearestAlongLines");
  assert(origins.size() == directions.size());
  if (!impl_ || !(maxT >= 0.0f)) {
    std::fill_n(out.begin(), count, Hit{});
    return;
  }
  const Impl& impl = *impl_;
  parallelFor(count, kRayGrain, [&](std::size_t begin, std::size_t end) {
    // Same two casts as line(): forward first, then backward limited to the forward hit.
    impl.packets16(
        begin, end, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT,
        [&](RTCRayHit16& packet, std::size_t lane, std::size_t i) {
          setLane(packet, lane, origins[i], directions[i], 0.0f, maxT);
        },
        [&](std::size_t i, const Hit& hit) { out[i] = hit; });
    impl.packets16(
        begin, end, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT,
        [&](RTCRayHit16& packet, std::size_t lane, std::size_t i) {
          setLane(packet, lane, origins[i], -directions[i], 0.0f, out[i].hit() ? out[i].t : maxT);
        },
        [&](std::size_t i, const Hit& hit) {
          if (hit.hit() && (!out[i].hit() || hit.t < out[i].t)) {
            out[i] = hit;
            out[i].t = -hit.t;
          }
        });
  });
}

void RayCaster::closestPoints(std::span<const Eigen::Vector3f> points, float maxDistance,
                              std::span<ClosestPoint> out) const {
  const std::size_t count = batchCount(points.size(), out.size(), "closestPoints");
  if (!impl_) {
    std::fill_n(out.begin(), count, ClosestPoint{});
    return;
  }
  const Impl& impl = *impl_;
  if (count < kMortonMinQueries || count > std::numeric_limits<std::uint32_t>::max()) {
    parallelFor(count, kPointGrain, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i)
        out[i] = impl.closest(points[i], maxDistance);
    });
    return;
  }
  // Visiting queries in Morton order keeps consecutive traversals in the same BVH nodes (cache hits).
  Eigen::AlignedBox3f box = impl.bounds;
  for (std::size_t i = 0; i < count; ++i) {
    if (points[i].allFinite()) box.extend(points[i]);
  }
  const Eigen::Vector3f scale = (1023.0f / box.sizes().array().max(1e-20f)).matrix();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order(count);
  for (std::size_t i = 0; i < count; ++i) {
    std::uint32_t code = 0;
    if (points[i].allFinite()) {
      const Eigen::Vector3f cell = (points[i] - box.min()).cwiseProduct(scale);
      code = spreadBits(static_cast<std::uint32_t>(cell.x())) |
             (spreadBits(static_cast<std::uint32_t>(cell.y())) << 1) |
             (spreadBits(static_cast<std::uint32_t>(cell.z())) << 2);
    }
    order[i] = {code, static_cast<std::uint32_t>(i)};
  }
  std::sort(order.begin(), order.end());
  parallelFor(count, kPointGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const std::uint32_t i = order[k].second;
      out[i] = impl.closest(points[i], maxDistance);
    }
  });
}

}  // namespace station
