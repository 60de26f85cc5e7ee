#include "core/mesh.h"

#include <gtest/gtest.h>

namespace station {
namespace {

// A unit cube [0,1]^3 with outward triangles.
Mesh cube() {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

TEST(Mesh, CubeMeasures) {
  Mesh m = cube();
  EXPECT_DOUBLE_EQ(surfaceArea(m), 6.0);
  EXPECT_NEAR(signedVolume(m), 1.0, 1e-12);
  const auto box = boundingBox(m);
  EXPECT_EQ(box.min(), Vec3(0, 0, 0));
  EXPECT_EQ(box.max(), Vec3(1, 1, 1));
  const EdgeReport edges = analyseEdges(m);
  EXPECT_EQ(edges.edges, 18u);
  EXPECT_TRUE(edges.closed());
  EXPECT_EQ(edges.misorientedEdges, 0u);
  EXPECT_EQ(connectedComponents(m).count(), 1u);
}

TEST(Mesh, NormalsPointOutward) {
  Mesh m = cube();
  const auto normals = computeVertexNormals(m);
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const Vec3 outward = (m.positions[i] - Vec3(0.5, 0.5, 0.5)).normalized();
    EXPECT_GT(normals[i].cast<double>().dot(outward), 0.5) << "vertex " << i;
  }
  EXPECT_NEAR(triangleNormal(m, 0).norm(), 1.0, 1e-12);
}

TEST(Mesh, OpenAndFlippedAreDetected) {
  Mesh m = cube();
  m.triangles.pop_back();
  EdgeReport open = analyseEdges(m);
  EXPECT_FALSE(open.closed());
  EXPECT_EQ(open.boundaryEdges, 3u);
  Mesh flipped = cube();
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_GT(analyseEdges(flipped).misorientedEdges, 0u);
}

TEST(Mesh, AppendKeepsComponentsAndGroups) {
  Mesh a = cube();
  a.groupNames = {"left"};
  a.triangleGroup.assign(a.triangles.size(), 0);
  Mesh b = cube();
  transformMesh(b, Eigen::Affine3d(Eigen::Translation3d(3, 0, 0)));
  b.groupNames = {"right"};
  b.triangleGroup.assign(b.triangles.size(), 0);
  appendMesh(a, b);
  EXPECT_EQ(a.vertexCount(), 16u);
  EXPECT_EQ(a.triangleCount(), 24u);
  ASSERT_TRUE(a.hasGroups());
  EXPECT_EQ(a.groupNames.size(), 2u);
  EXPECT_EQ(a.triangleGroup.back(), 1);
  const Components c = connectedComponents(a);
  EXPECT_EQ(c.count(), 2u);
  EXPECT_EQ(c.triangleCounts[0], 12u);
  EXPECT_NEAR(boundingBox(a).max().x(), 4.0, 1e-12);
}

TEST(Mesh, RemovesDegenerateTriangles) {
  Mesh m = cube();
  m.triangles.emplace_back(0, 0, 1);
  m.triangles.emplace_back(0, 1, 1);
  EXPECT_EQ(analyseEdges(m).degenerateTriangles, 2u);
  EXPECT_EQ(removeDegenerateTriangles(m), 2u);
  EXPECT_EQ(m.triangleCount(), 12u);
}

TEST(Mesh, TransformMovesNormals) {
  Mesh m = cube();
  m.normals = computeVertexNormals(m);
  const Eigen::Affine3d rot(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()));
  const Vec3f before = m.normals[1];
  transformMesh(m, rot);
  EXPECT_TRUE(m.normals[1].isApprox((rot.linear().cast<float>() * before), 1e-5f));
}

}  // namespace
}  // namespace station
