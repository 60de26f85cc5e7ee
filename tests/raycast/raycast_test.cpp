// Ray caster: analytic checks on boxes, planes and spheres, brute-force closest points, batch == single,
// vertex leaks, bad meshes, move semantics and concurrent queries.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "core/raycast/ray_caster.h"
#include "tests/raycast/test_shapes.h"

namespace station {
namespace {

using testing::makeBox;
using testing::makeBumpySphere;
using testing::makeIcosphere;
using testing::makeTwoPlanes;

constexpr float kInf = std::numeric_limits<float>::infinity();

RayCaster buildOrDie(const Mesh& mesh, const RayCasterOptions& options = {}) {
  auto caster = RayCaster::build(mesh, options);
  if (!caster) ADD_FAILURE() << "build failed: " << caster.error().toString();
  return std::move(caster).value();
}

Ray makeRay(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float tNear = 0.0f,
            float tFar = kInf) {
  Ray ray;
  ray.origin = origin;
  ray.direction = direction;
  ray.tNear = tNear;
  ray.tFar = tFar;
  return ray;
}

Eigen::Vector3d corner(const Mesh& mesh, std::uint32_t triangle, int k) {
  return mesh.positions[mesh.triangles[triangle][k]];
}

Eigen::Vector3d unitNormal(const Mesh& mesh, std::uint32_t triangle) {
  const Vec3 a = corner(mesh, triangle, 0);
  return (corner(mesh, triangle, 1) - a).cross(corner(mesh, triangle, 2) - a).normalized();
}

// The point given by a hit's barycentric coordinates on its triangle.
Eigen::Vector3d pointOf(const Mesh& mesh, std::uint32_t triangle, float u, float v) {
  return (1.0 - u - v) * corner(mesh, triangle, 0) + double(u) * corner(mesh, triangle, 1) +
         double(v) * corner(mesh, triangle, 2);
}

// Independent of the caster's region method: project onto the plane, keep it if inside, else the best
// of the three edges. Double precision, plain arithmetic (Eigen in a sanitized debug build is too slow
// for millions of calls).
struct D3 {
  double x, y, z;
};
inline D3 operator-(D3 a, D3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline D3 operator+(D3 a, D3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline D3 operator*(double s, D3 a) {
  return {s * a.x, s * a.y, s * a.z};
}
inline double dot(D3 a, D3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline D3 cross(D3 a, D3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

double bruteDistanceSqToTriangle(D3 p, D3 a, D3 b, D3 c) {
  const D3 n = cross(b - a, c - a);
  const double area2 = dot(n, n);
  if (area2 > 0.0) {
    const double h = dot(p - a, n) / area2;
    const D3 q = p - h * n;
    if (dot(cross(b - q, c - q), n) >= 0 && dot(cross(c - q, a - q), n) >= 0 &&
        dot(cross(a - q, b - q), n) >= 0) {
      return h * h * area2;
    }
  }
  double best = std::numeric_limits<double>::infinity();
  const D3 ends[3][2] = {{a, b}, {b, c}, {c, a}};
  for (const auto& e : ends) {
    const D3 d = e[1] - e[0];
    const double len2 = dot(d, d);
    const double s = len2 > 0 ? std::clamp(dot(p - e[0], d) / len2, 0.0, 1.0) : 0.0;
    const D3 r = p - (e[0] + s * d);
    best = std::min(best, dot(r, r));
  }
  return best;
}

double bruteDistance(const Mesh& mesh, const Vec3& point) {
  const D3 p{point.x(), point.y(), point.z()};
  const auto at = [&](std::uint32_t i) {
    const Vec3& v = mesh.positions[i];
    return D3{v.x(), v.y(), v.z()};
  };
  double best = std::numeric_limits<double>::infinity();
  for (const Tri& t : mesh.triangles)
    best = std::min(best, bruteDistanceSqToTriangle(p, at(t[0]), at(t[1]), at(t[2])));
  return std::sqrt(best);
}

double signedVolume6(const Mesh& mesh) {
  double v = 0;
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    v += corner(mesh, t, 0).dot(corner(mesh, t, 1).cross(corner(mesh, t, 2)));
  }
  return v;
}

Eigen::Vector3f randomInBox(std::mt19937& rng, float half) {
  std::uniform_real_distribution<float> d(-half, half);
  return {d(rng), d(rng), d(rng)};
}

Eigen::Vector3f randomDirection(std::mt19937& rng) {
  std::normal_distribution<float> d(0.0f, 1.0f);
  Eigen::Vector3f v;
  do
    v = Eigen::Vector3f(d(rng), d(rng), d(rng));
  while (v.norm() < 1e-3f);
  return v.normalized();
}

void expectSameHit(const Hit& a, const Hit& b, std::size_t i) {
  ASSERT_EQ(a.triangle, b.triangle) << "ray " << i;
  if (!a.hit()) return;
  EXPECT_EQ(a.t, b.t) << "ray " << i;
  EXPECT_EQ(a.u, b.u) << "ray " << i;
  EXPECT_EQ(a.v, b.v) << "ray " << i;
  EXPECT_EQ(a.normal, b.normal) << "ray " << i;
}

TEST(RayCasterShapes, ShapesAreClosedAndOutward) {
  EXPECT_GT(signedVolume6(makeBox(Vec3(-1, -1, -1), Vec3(1, 1, 1))), 0.0);
  EXPECT_GT(signedVolume6(makeIcosphere(2)), 0.0);
  EXPECT_EQ(makeIcosphere(3).triangles.size(), 1280u);
}

TEST(RayCaster, BoxHitDistanceNormalAndBarycentrics) {
  const Mesh box = makeBox(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const RayCaster caster = buildOrDie(box);
  EXPECT_EQ(caster.triangleCount(), 12u);

  const Hit hit = caster.closestHit(makeRay({0.3f, 0.2f, -5.0f}, {0, 0, 1}));
  ASSERT_TRUE(hit.hit());
  EXPECT_FLOAT_EQ(hit.t, 4.0f);
  EXPECT_NEAR((hit.normal - Eigen::Vector3f(0, 0, -1)).norm(), 0.0f, 1e-6f);
  EXPECT_NEAR((pointOf(box, hit.triangle, hit.u, hit.v) - Vec3(0.3, 0.2, -1)).norm(), 0.0, 1e-6);

  // t is in units of |direction|.
  const Hit scaled = caster.closestHit(makeRay({0.3f, 0.2f, -5.0f}, {0, 0, 2}));
  ASSERT_TRUE(scaled.hit());
  EXPECT_FLOAT_EQ(scaled.t, 2.0f);

  // A side face, hit from +x.
  const Hit side = caster.closestHit(makeRay({3.0f, -0.4f, 0.5f}, {-1, 0, 0}));
  ASSERT_TRUE(side.hit());
  EXPECT_FLOAT_EQ(side.t, 2.0f);
  EXPECT_NEAR((side.normal - Eigen::Vector3f(1, 0, 0)).norm(), 0.0f, 1e-6f);
}

TEST(RayCaster, NormalFollowsMeshOrientationNotRayDirection) {
  Mesh box = makeBox(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  for (Tri& t : box.triangles)
    std::swap(t[1], t[2]);  // now facing inward
  const RayCaster caster = buildOrDie(box);
  const Hit outside = caster.closestHit(makeRay({0, 0, -5}, {0, 0, 1}));
  ASSERT_TRUE(outside.hit());
  EXPECT_NEAR((outside.normal - Eigen::Vector3f(0, 0, 1)).norm(), 0.0f, 1e-6f);
  const Hit inside = caster.closestHit(makeRay({0.1f, 0.1f, 0}, {0, 0, 1}));
  ASSERT_TRUE(inside.hit());
  EXPECT_NEAR((inside.normal - Eigen::Vector3f(0, 0, -1)).norm(), 0.0f, 1e-6f);
  EXPECT_NEAR((inside.normal.cast<double>() - unitNormal(box, inside.triangle)).norm(), 0.0, 1e-6);
}

TEST(RayCaster, SphereHitsMatchAnalyticDistanceAndNormal) {
  const Mesh sphere = makeIcosphere(5);  // 20480 triangles, chord error < 1e-3
  const RayCaster caster = buildOrDie(sphere);
  std::mt19937 rng(7);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3f dir = randomDirection(rng);
    const float distance = 2.0f + 3.0f * std::uniform_real_distribution<float>(0, 1)(rng);
    const Eigen::Vector3f origin = -distance * dir;
    const Hit hit = caster.closestHit(makeRay(origin, dir));
    ASSERT_TRUE(hit.hit()) << i;
    EXPECT_NEAR(hit.t, distance - 1.0f, 1e-3f) << i;
    const Eigen::Vector3f point = origin + hit.t * dir;
    EXPECT_NEAR(point.norm(), 1.0f, 1e-3f);
    EXPECT_NEAR(hit.normal.norm(), 1.0f, 1e-5f);
    EXPECT_GT(hit.normal.dot(-dir), 0.999f) << i;  // outward, radial
    EXPECT_NEAR((hit.normal.cast<double>() - unitNormal(sphere, hit.triangle)).norm(), 0.0, 1e-6);
    EXPECT_NEAR((pointOf(sphere, hit.triangle, hit.u, hit.v) - point.cast<double>()).norm(), 0.0, 1e-5);
  }
}

TEST(RayCaster, MissesReturnNoHit) {
  const RayCaster caster = buildOrDie(makeBox(Vec3(-1, -1, -1), Vec3(1, 1, 1)));
  const Hit away = caster.closestHit(makeRay({0, 0, -5}, {0, 0, -1}));
  EXPECT_FALSE(away.hit());
  EXPECT_EQ(away.triangle, Hit::kNoHit);
  EXPECT_EQ(away.t, kInf);
  EXPECT_FALSE(caster.closestHit(makeRay({1.5f, 0, -5}, {0, 0, 1})).hit());  // passes beside
  EXPECT_FALSE(caster.closestHit(makeRay({0, 0, -5}, {0, 1, 0})).hit());
}

TEST(RayCaster, TNearAndTFarBoundTheSegment) {
  const RayCaster caster = buildOrDie(makeBox(Vec3(-1, -1, -1), Vec3(1, 1, 1)));
  const Eigen::Vector3f o(0.1f, 0.2f, -5.0f), d(0, 0, 1);
  EXPECT_FALSE(caster.closestHit(makeRay(o, d, 0.0f, 3.9f)).hit());
  EXPECT_TRUE(caster.closestHit(makeRay(o, d, 0.0f, 4.1f)).hit());
  const Hit far = caster.closestHit(makeRay(o, d, 4.5f, kInf));
  ASSERT_TRUE(far.hit());
  EXPECT_FLOAT_EQ(far.t, 6.0f);
  EXPECT_NEAR((far.normal - Eigen::Vector3f(0, 0, 1)).norm(), 0.0f, 1e-6f);
  EXPECT_FALSE(caster.closestHit(makeRay(o, d, 6.5f, kInf)).hit());
  EXPECT_FALSE(caster.closestHit(makeRay(o, d, 5.0f, 4.0f)).hit());  // empty segment
  // A negative tNear is treated as 0: the face behind the origin is not found.
  const Hit inside = caster.closestHit(makeRay({0, 0, 0.5f}, d, -10.0f, kInf));
  ASSERT_TRUE(inside.hit());
  EXPECT_FLOAT_EQ(inside.t, 0.5f);
}

TEST(RayCaster, Occluded) {
  const RayCaster caster = buildOrDie(makeBox(Vec3(-1, -1, -1), Vec3(1, 1, 1)));
  const Eigen::Vector3f o(0.1f, 0.2f, -5.0f), d(0, 0, 1);
  EXPECT_FALSE(caster.occluded(makeRay(o, d, 0.0f, 3.9f)));
  EXPECT_TRUE(caster.occluded(makeRay(o, d, 0.0f, 4.1f)));
  EXPECT_TRUE(caster.occluded(makeRay(o, d)));
  EXPECT_FALSE(caster.occluded(makeRay(o, -d)));
  EXPECT_FALSE(caster.occluded(makeRay(o, d, 6.5f, kInf)));
}

TEST(RayCaster, NearestAlongLinePicksTheNearerSideWithSign) {
  const Mesh planes = makeTwoPlanes(1.0);
  const RayCaster caster = buildOrDie(planes);
  const Eigen::Vector3f up(0, 0, 1);

  const Hit below = caster.nearestAlongLine({0.1f, 0.2f, 0.3f}, up);
  ASSERT_TRUE(below.hit());
  EXPECT_FLOAT_EQ(below.t, -0.3f);
  EXPECT_LT(below.triangle, 2u);                         // the z = 0 square
  EXPECT_NEAR((below.normal - up).norm(), 0.0f, 1e-6f);  // mesh orientation, not ray direction
  EXPECT_NEAR((pointOf(planes, below.triangle, below.u, below.v) - Vec3(0.1, 0.2, 0)).norm(), 0.0, 1e-6);

  const Hit above = caster.nearestAlongLine({0.1f, 0.2f, 0.7f}, up);
  ASSERT_TRUE(above.hit());
  EXPECT_NEAR(above.t, 0.3f, 1e-6f);
  EXPECT_GE(above.triangle, 2u);

  // Flipping the direction flips the sign, not the point.
  const Hit flipped = caster.nearestAlongLine({0.1f, 0.2f, 0.3f}, -up);
  ASSERT_TRUE(flipped.hit());
  EXPECT_FLOAT_EQ(flipped.t, 0.3f);
  EXPECT_EQ(flipped.triangle, below.triangle);

  // t in units of |direction|.
  EXPECT_FLOAT_EQ(caster.nearestAlongLine({0.1f, 0.2f, 0.3f}, 2.0f * up).t, -0.15f);

  // maxT limits both sides.
  EXPECT_FALSE(caster.nearestAlongLine({0.1f, 0.2f, 0.4f}, up, 0.35f).hit());
  const Hit limited = caster.nearestAlongLine({0.1f, 0.2f, 0.4f}, up, 0.45f);
  ASSERT_TRUE(limited.hit());
  EXPECT_FLOAT_EQ(limited.t, -0.4f);

  // Only one side has a surface.
  const Hit onlyBehind = caster.nearestAlongLine({0, 0, 2.5f}, up);
  ASSERT_TRUE(onlyBehind.hit());
  EXPECT_FLOAT_EQ(onlyBehind.t, -1.5f);
  const Hit onlyAhead = caster.nearestAlongLine({0, 0, -2.0f}, up);
  ASSERT_TRUE(onlyAhead.hit());
  EXPECT_FLOAT_EQ(onlyAhead.t, 2.0f);
  EXPECT_FALSE(caster.nearestAlongLine({5, 0, 0.5f}, up).hit());
  EXPECT_FALSE(caster.nearestAlongLine({0, 0, 0.5f}, up, -1.0f).hit());
}

TEST(RayCaster, ClosestPointOnVerticesEdgesAndFacesOfAConvexMesh) {
  const Mesh sphere = makeIcosphere(2);
  const RayCaster caster = buildOrDie(sphere);
  // Outside a convex mesh, a point pushed out along a vertex normal is closest to that vertex, a point
  // pushed out from an edge midpoint along the bisector is closest to that midpoint, and so on.
  for (std::uint32_t t = 0; t < sphere.triangles.size(); ++t) {
    const Vec3 a = corner(sphere, t, 0), b = corner(sphere, t, 1), c = corner(sphere, t, 2);
    const Vec3 centroid = (a + b + c) / 3.0;
    const ClosestPoint face = caster.closestPoint((centroid + 0.2 * unitNormal(sphere, t)).cast<float>());
    ASSERT_TRUE(face.found());
    EXPECT_EQ(face.triangle, t);
    EXPECT_NEAR((face.point.cast<double>() - centroid).norm(), 0.0, 1e-5);
    EXPECT_NEAR(face.distance, 0.2f, 1e-5f);
    EXPECT_NEAR(face.u, 1.0f / 3.0f, 1e-5f);
    EXPECT_NEAR(face.v, 1.0f / 3.0f, 1e-5f);

    const Vec3 vertex = a;
    const ClosestPoint atVertex = caster.closestPoint((1.3 * vertex).cast<float>());
    ASSERT_TRUE(atVertex.found());
    EXPECT_NEAR((atVertex.point.cast<double>() - vertex).norm(), 0.0, 1e-5);
    EXPECT_NEAR(atVertex.distance, 0.3f, 1e-5f);

    const Vec3 middle = (a + b) / 2.0;
    const ClosestPoint onEdge = caster.closestPoint((middle + 0.3 * middle.normalized()).cast<float>());
    ASSERT_TRUE(onEdge.found());
    EXPECT_NEAR((onEdge.point.cast<double>() - middle).norm(), 0.0, 1e-5);
  }
}

TEST(RayCaster, ClosestPointMatchesBruteForce) {
  const Mesh bumpy = makeBumpySphere(2, 0.3, 11);  // 320 triangles, non-convex
  const RayCaster caster = buildOrDie(bumpy);
  std::mt19937 rng(3);
  for (int i = 0; i < 4000; ++i) {
    // Half far away (vertex and edge regions dominate), half close to the surface (faces dominate).
    Eigen::Vector3f p = randomInBox(rng, i % 2 ? 2.5f : 1.4f);
    const ClosestPoint cp = caster.closestPoint(p);
    ASSERT_TRUE(cp.found()) << i;
    const double expected = bruteDistance(bumpy, p.cast<double>());
    ASSERT_NEAR(cp.distance, expected, 1e-5) << "point " << i << " " << p.transpose();
    EXPECT_NEAR((cp.point - p).norm(), cp.distance, 1e-5);
    EXPECT_NEAR((pointOf(bumpy, cp.triangle, cp.u, cp.v) - cp.point.cast<double>()).norm(), 0.0, 1e-5);
    EXPECT_GE(cp.u, -1e-6f);
    EXPECT_GE(cp.v, -1e-6f);
    EXPECT_LE(cp.u + cp.v, 1.0f + 1e-6f);
  }
}

TEST(RayCaster, ClosestPointRespectsMaxDistance) {
  const RayCaster caster = buildOrDie(makeBox(Vec3(-1, -1, -1), Vec3(1, 1, 1)));
  const Eigen::Vector3f p(0.1f, 0.2f, 3.0f);  // 2 above the top face
  EXPECT_FALSE(caster.closestPoint(p, 1.999f).found());
  const ClosestPoint within = caster.closestPoint(p, 2.001f);
  ASSERT_TRUE(within.found());
  EXPECT_NEAR(within.distance, 2.0f, 1e-6f);
  EXPECT_NEAR((within.point - Eigen::Vector3f(0.1f, 0.2f, 1.0f)).norm(), 0.0f, 1e-6f);
  EXPECT_FALSE(caster.closestPoint(p, 0.0f).found());
  EXPECT_FALSE(caster.closestPoint(p, -1.0f).found());
  EXPECT_TRUE(caster.closestPoint(Eigen::Vector3f(0.1f, 0.2f, 1.0f), 1e-6f).found());  // on the surface
  EXPECT_FALSE(caster.closestPoint(Eigen::Vector3f(kInf, 0, 0)).found());

  // Random points and radii on a bumpy sphere: found exactly when the brute-force distance is within.
  const Mesh bumpy = makeBumpySphere(2, 0.3, 5);
  const RayCaster bumpyCaster = buildOrDie(bumpy);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> radius(0.0f, 0.6f);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3f q = randomInBox(rng, 2.0f);
    const float r = radius(rng);
    const double expected = bruteDistance(bumpy, q.cast<double>());
    if (std::abs(expected - r) < 1e-5) continue;  // too close to call in float
    const ClosestPoint cp = bumpyCaster.closestPoint(q, r);
    ASSERT_EQ(cp.found(), expected <= r) << i;
    if (cp.found()) {
      EXPECT_NEAR(cp.distance, expected, 1e-5);
    }
  }
}

TEST(RayCaster, DegenerateTrianglesAreHarmless) {
  Mesh box = makeBox(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  box.positions.push_back(Vec3(2, 2, 2));
  box.positions.push_back(Vec3(3, 3, 3));
  box.triangles.push_back(Tri(0, 0, 1));  // repeated index
  box.triangles.push_back(Tri(8, 9, 7));  // collinear: (2,2,2) (3,3,3) (1,1,1)
  const RayCaster caster = buildOrDie(box);
  const ClosestPoint cp = caster.closestPoint(Eigen::Vector3f(2.5f, 2.5f, 3.0f));
  ASSERT_TRUE(cp.found());
  EXPECT_TRUE(cp.point.allFinite());
  EXPECT_NEAR(cp.distance, bruteDistance(box, Vec3(2.5, 2.5, 3.0)), 1e-5);
  EXPECT_TRUE(caster.closestHit(makeRay({0, 0, -5}, {0, 0, 1})).hit());
}

class RayCasterBatch : public ::testing::TestWithParam<std::size_t> {};

TEST_P(RayCasterBatch, BatchEqualsSingle) {
  const std::size_t count = GetParam();
  const Mesh bumpy = makeBumpySphere(3, 0.2, 21);
  const RayCaster caster = buildOrDie(bumpy);
  std::mt19937 rng(static_cast<std::uint32_t>(count) + 1);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<Ray> rays(count);
  std::vector<Eigen::Vector3f> origins(count), directions(count), points(count);
  for (std::size_t i = 0; i < count; ++i) {
    // Some coherent (a fan from one origin), some random, some with a short segment.
    const Eigen::Vector3f origin = i % 3 == 0 ? Eigen::Vector3f(0, 0, -3) : randomInBox(rng, 2.0f);
    const Eigen::Vector3f dir =
        i % 3 == 0 ? (randomInBox(rng, 0.3f) - origin).normalized() : randomDirection(rng);
    rays[i] = makeRay(origin, dir, i % 5 == 0 ? unit(rng) : 0.0f, i % 7 == 0 ? 1.0f + unit(rng) : kInf);
    origins[i] = origin;
    directions[i] = dir * (0.5f + unit(rng));
    points[i] = randomInBox(rng, 1.6f);
  }

  std::vector<Hit> hits(count);
  caster.closestHits(rays, hits);
  std::size_t hitCount = 0;
  for (std::size_t i = 0; i < count; ++i) {
    expectSameHit(hits[i], caster.closestHit(rays[i]), i);
    hitCount += hits[i].hit();
  }
  if (count >= 100) {
    EXPECT_GT(hitCount, count / 4);
  }

  std::vector<std::uint8_t> blocked(count, 7);
  caster.occludedBatch(rays, blocked);
  for (std::size_t i = 0; i < count; ++i) {
    EXPECT_EQ(blocked[i] != 0, caster.occluded(rays[i])) << i;
    EXPECT_EQ(blocked[i] != 0, hits[i].hit()) << i;
    EXPECT_LE(blocked[i], 1);
  }

  for (float maxT : {kInf, 0.4f}) {
    std::vector<Hit> lines(count);
    caster.nearestAlongLines(origins, directions, maxT, lines);
    for (std::size_t i = 0; i < count; ++i) {
      expectSameHit(lines[i], caster.nearestAlongLine(origins[i], directions[i], maxT), i);
    }
  }

  for (float maxDistance : {kInf, 0.1f}) {
    std::vector<ClosestPoint> closest(count);
    caster.closestPoints(points, maxDistance, closest);
    for (std::size_t i = 0; i < count; ++i) {
      const ClosestPoint single = caster.closestPoint(points[i], maxDistance);
      ASSERT_EQ(closest[i].triangle, single.triangle) << i;
      EXPECT_EQ(closest[i].distance, single.distance) << i;
      EXPECT_EQ(closest[i].point, single.point) << i;
      EXPECT_EQ(closest[i].u, single.u) << i;
      EXPECT_EQ(closest[i].v, single.v) << i;
    }
  }
}

// 0, below one packet, exactly one, one plus a partial, and large enough for threads and Morton order.
INSTANTIATE_TEST_SUITE_P(Counts, RayCasterBatch, ::testing::Values(0, 1, 15, 16, 17, 1000, 5003));

// Rays from inside a closed mesh aimed exactly at its vertices (and edge midpoints), where they cross
// shared edges; every one must hit.
std::size_t countVertexLeaks(const RayCaster& caster, const Mesh& mesh, std::size_t* rayCount) {
  std::mt19937 rng(17);
  std::vector<Eigen::Vector3f> origins = {Eigen::Vector3f::Zero()};
  for (int i = 0; i < 15; ++i)
    origins.push_back(randomInBox(rng, 0.35f));
  std::vector<Eigen::Vector3f> targets;
  for (const Vec3& p : mesh.positions)
    targets.push_back(p.cast<float>());
  for (const Tri& t : mesh.triangles) {
    targets.push_back(((mesh.positions[t[0]] + mesh.positions[t[1]]) / 2.0).cast<float>());
  }
  std::size_t leaks = 0, rays = 0;
  std::vector<Ray> batch;
  for (const Eigen::Vector3f& o : origins) {
    for (const Eigen::Vector3f& target : targets) {
      const Ray ray = makeRay(o, target - o);
      batch.push_back(ray);
      ++rays;
      const Hit hit = caster.closestHit(ray);
      if (!hit.hit() || std::abs(hit.t - 1.0f) > 1e-3f) ++leaks;
      if (!caster.occluded(ray)) ++leaks;
      if (!caster.nearestAlongLine(o, ray.direction).hit()) ++leaks;
    }
  }
  std::vector<Hit> hits(batch.size());
  caster.closestHits(batch, hits);
  for (const Hit& hit : hits)
    leaks += !hit.hit();
  *rayCount = rays;
  return leaks;
}

TEST(RayCaster, RobustSceneDoesNotLeakThroughVertices) {
  const Mesh sphere = makeIcosphere(3);
  std::size_t rays = 0;
  const RayCaster robust = buildOrDie(sphere);
  EXPECT_EQ(countVertexLeaks(robust, sphere, &rays), 0u) << "of " << rays << " rays";
  const Mesh bumpy = makeBumpySphere(3, 0.1, 4);
  EXPECT_EQ(countVertexLeaks(buildOrDie(bumpy), bumpy, &rays), 0u) << "of " << rays << " rays";

  // For information: the same rays in a default (non-robust) scene.
  RayCasterOptions fast;
  fast.robust = false;
  const std::size_t fastLeaks = countVertexLeaks(buildOrDie(sphere, fast), sphere, &rays);
  std::cout << "[ info ] non-robust scene: " << fastLeaks << " leaks in " << 4 * rays << " queries\n";
}

TEST(RayCaster, HighQualityBuildGivesTheSameHits) {
  const Mesh bumpy = makeBumpySphere(3, 0.2, 8);
  RayCasterOptions high;
  high.highQualityBuild = true;
  const RayCaster a = buildOrDie(bumpy), b = buildOrDie(bumpy, high);
  std::mt19937 rng(2);
  for (int i = 0; i < 2000; ++i) {
    const Ray ray = makeRay(randomInBox(rng, 2.0f), randomDirection(rng));
    const Hit ha = a.closestHit(ray), hb = b.closestHit(ray);
    ASSERT_EQ(ha.hit(), hb.hit()) << i;
    if (ha.hit()) {
      EXPECT_NEAR(ha.t, hb.t, 1e-5f);
    }
  }
}

TEST(RayCaster, BadMeshesAreRejectedWithAClearMessage) {
  const auto expectInvalid = [](const Mesh& mesh, const std::string& fragment) {
    const auto caster = RayCaster::build(mesh);
    ASSERT_FALSE(caster.has_value()) << fragment;
    EXPECT_EQ(caster.error().code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(caster.error().message().find(fragment), std::string::npos) << caster.error().message();
  };
  expectInvalid(Mesh{}, "no vertices");
  Mesh noTriangles = makeBox(Vec3(0, 0, 0), Vec3(1, 1, 1));
  noTriangles.triangles.clear();
  expectInvalid(noTriangles, "no triangles");

  Mesh outOfRange = makeBox(Vec3(0, 0, 0), Vec3(1, 1, 1));
  outOfRange.triangles[3][1] = 8;
  expectInvalid(outOfRange, "triangle 3 references vertex 8 but the mesh has 8 vertices");

  Mesh notANumber = makeBox(Vec3(0, 0, 0), Vec3(1, 1, 1));
  notANumber.positions[5].y() = std::numeric_limits<double>::quiet_NaN();
  expectInvalid(notANumber, "vertex 5 is not finite");

  Mesh infinite = makeBox(Vec3(0, 0, 0), Vec3(1, 1, 1));
  infinite.positions[2].z() = std::numeric_limits<double>::infinity();
  expectInvalid(infinite, "vertex 2 is not finite");

  Mesh tooBigForFloat = makeBox(Vec3(0, 0, 0), Vec3(1, 1, 1));
  tooBigForFloat.positions[0].x() = 1e300;
  expectInvalid(tooBigForFloat, "vertex 0 is not finite");
}

TEST(RayCaster, MoveSemanticsAndMeshLifetime) {
  auto built = [] {
    const Mesh box = makeBox(Vec3(-1, -1, -1), Vec3(1, 1, 1));  // destroyed when the lambda returns
    return RayCaster::build(box);
  }();
  ASSERT_TRUE(built.has_value());
  RayCaster first = std::move(built).value();
  const Ray ray = makeRay({0, 0, -5}, {0, 0, 1});
  EXPECT_FLOAT_EQ(first.closestHit(ray).t, 4.0f);

  RayCaster second(std::move(first));
  EXPECT_FLOAT_EQ(second.closestHit(ray).t, 4.0f);
  EXPECT_EQ(second.triangleCount(), 12u);
  // A moved-from caster is empty: it answers "nothing" instead of crashing.
  EXPECT_EQ(first.triangleCount(), 0u);  // NOLINT(bugprone-use-after-move)
  EXPECT_FALSE(first.closestHit(ray).hit());
  EXPECT_FALSE(first.occluded(ray));
  EXPECT_FALSE(first.closestPoint(Eigen::Vector3f::Zero()).found());
  std::vector<Hit> out(3);
  std::vector<Ray> rays(3, ray);
  first.closestHits(rays, out);
  EXPECT_FALSE(out[0].hit());

  RayCaster third = buildOrDie(makeTwoPlanes(1.0));
  third = std::move(second);
  EXPECT_EQ(third.triangleCount(), 12u);
  EXPECT_FLOAT_EQ(third.closestHit(ray).t, 4.0f);
  first = std::move(third);  // assigning into a moved-from caster revives it
  EXPECT_FLOAT_EQ(first.closestHit(ray).t, 4.0f);
}

TEST(RayCaster, ConcurrentQueriesAgreeWithSerialOnes) {
  const Mesh bumpy = makeBumpySphere(3, 0.2, 31);
  const RayCaster caster = buildOrDie(bumpy);
  std::mt19937 rng(5);
  std::vector<Ray> rays(1000);
  for (Ray& r : rays)
    r = makeRay(randomInBox(rng, 2.0f), randomDirection(rng));
  std::vector<Hit> serial(rays.size());
  std::vector<ClosestPoint> serialPoints(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    serial[i] = caster.closestHit(rays[i]);
    serialPoints[i] = caster.closestPoint(rays[i].origin);
  }
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k) {
    threads.emplace_back([&, k] {
      for (int repeat = 0; repeat < 2; ++repeat) {
        for (std::size_t i = 0; i < rays.size(); ++i) {
          if (caster.closestHit(rays[i]).t != serial[i].t) ++mismatches[k];
          if (caster.closestPoint(rays[i].origin).distance != serialPoints[i].distance) ++mismatches[k];
        }
        std::vector<Hit> batch(rays.size());
        caster.closestHits(rays, batch);  // nested parallelism from several threads at once
        for (std::size_t i = 0; i < rays.size(); ++i)
          mismatches[k] += batch[i].t != serial[i].t;
      }
    });
  }
  for (auto& t : threads)
    t.join();
  for (int k = 0; k < 4; ++k)
    EXPECT_EQ(mismatches[k], 0) << "thread " << k;
}

}  // namespace
}  // namespace station
