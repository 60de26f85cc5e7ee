// writeScan / readScan round trip and errors.
#include <gtest/gtest.h>

#include "acquisition/fusion/fusion.h"
#include "core/fs.h"
#include "tests/support/test_data.h"

namespace station::acquisition {
namespace {

TEST(ScanIo, RoundTripKeepsGeometryConfidenceAndViews) {
  Scan scan;
  scan.mesh.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  scan.mesh.triangles = {Tri(0, 2, 1), Tri(0, 1, 3), Tri(0, 3, 2), Tri(1, 2, 3)};
  scan.mesh.normals = computeVertexNormals(scan.mesh);
  scan.confidence = {0.1f, 0.5f, 0.75f, 1.0f};
  scan.viewCount = {1, 2, 3, 200};
  const auto path = station::testing::makeTempDir("scan_io") / "scan.ply";
  ASSERT_TRUE(writeScan(path, scan));
  auto back = readScan(path);
  ASSERT_TRUE(back) << back.error().toString();
  ASSERT_EQ(back->mesh.vertexCount(), 4u);
  ASSERT_EQ(back->mesh.triangleCount(), 4u);
  for (std::size_t v = 0; v < 4; ++v) {
    EXPECT_LT((back->mesh.positions[v] - scan.mesh.positions[v]).norm(), 1e-6);
    EXPECT_LT((back->mesh.normals[v] - scan.mesh.normals[v]).norm(), 1e-6);
    EXPECT_FLOAT_EQ(back->confidence[v], scan.confidence[v]);
    EXPECT_EQ(back->viewCount[v], scan.viewCount[v]);
  }
  for (std::size_t t = 0; t < 4; ++t)
    EXPECT_EQ(back->mesh.triangles[t], scan.mesh.triangles[t]);
}

// An imported scanner's file keeps its vertex colours through scan.ply (the views rendered of the scan for
// photo-cloning show them, so the avatar's texture is the scan's); a fused scan has none and gets none.
TEST(ScanIo, ColoursRoundTripWhenTheScanHasThem) {
  Scan scan;
  scan.mesh.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  scan.mesh.triangles = {Tri(0, 1, 2)};
  scan.confidence = {1, 1, 1};
  scan.viewCount = {1, 1, 1};
  const auto dir = station::testing::makeTempDir("scan_io_colours");
  ASSERT_TRUE(writeScan(dir / "plain.ply", scan));
  auto plain = readScan(dir / "plain.ply");
  ASSERT_TRUE(plain) << plain.error().toString();
  EXPECT_FALSE(plain->mesh.hasColours());
  scan.mesh.colours = {Rgb8(255, 0, 0), Rgb8(0, 128, 0), Rgb8(10, 20, 250)};
  ASSERT_TRUE(writeScan(dir / "coloured.ply", scan));
  auto coloured = readScan(dir / "coloured.ply");
  ASSERT_TRUE(coloured) << coloured.error().toString();
  ASSERT_TRUE(coloured->mesh.hasColours());
  for (std::size_t v = 0; v < 3; ++v)
    EXPECT_EQ(coloured->mesh.colours[v], scan.mesh.colours[v]) << v;
  EXPECT_FLOAT_EQ(coloured->confidence[2], 1.0f);
}

TEST(ScanIo, ErrorsNameTheFile) {
  const auto dir = station::testing::makeTempDir("scan_io_bad");
  Scan bad;
  bad.mesh.positions = {Vec3(0, 0, 0)};
  auto w = writeScan(dir / "bad.ply", bad);
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().message().find("one entry per vertex"), std::string::npos);

  ASSERT_TRUE(writeFileAtomic(dir / "plain.ply",
                              "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                              "property float y\nproperty float z\nend_header\n\0\0\0\0\0\0\0\0\0\0\0\0"));
  auto r = readScan(dir / "plain.ply");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("plain.ply"), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().message().find("confidence"), std::string::npos) << r.error().message();

  ASSERT_TRUE(
      writeFileAtomic(dir / "cut.ply",
                      "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\n"
                      "property float y\nproperty float z\nproperty float confidence\nproperty uchar views\n"
                      "end_header\nxx"));
  auto c = readScan(dir / "cut.ply");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message().find("ends inside"), std::string::npos) << c.error().message();
  EXPECT_FALSE(readScan(dir / "missing.ply"));
}

}  // namespace
}  // namespace station::acquisition
