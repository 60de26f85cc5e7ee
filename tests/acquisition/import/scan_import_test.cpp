// Scan import: a centimetre, Z-up, facing -Y OBJ is placed in the H-Anim frame; non-persons are refused.
#include <gtest/gtest.h>

#include "acquisition/import/scan_import.h"
#include "core/fs.h"
#include "core/meshio/mesh_io.h"
#include "sim/body.h"
#include "tests/support/test_data.h"

namespace station::acquisition {
namespace {

// The built-in visitor (H-Anim frame, metres), coarse, without colours (an OBJ keeps vertex order).
const Mesh& visitor() {
  static const Mesh mesh = [] {
    sim::BodyOptions o;
    o.builtinGridMetres = 0.02;
    auto b = sim::loadBody(o);
    EXPECT_TRUE(b) << b.error().toString();
    Mesh m = b ? b->mesh : Mesh{};
    m.colours.clear();
    m.normals.clear();
    m.uvs.clear();
    return m;
  }();
  return mesh;
}

// Writes `mesh` after mapping world points with `f` (file frame) to an OBJ.
template <class F>
std::filesystem::path writeMapped(const std::string& name, F f) {
  Mesh m = visitor();
  for (Vec3& p : m.positions)
    p = f(p);
  const auto path = station::testing::makeTempDir("scan_import") / name;
  EXPECT_TRUE(writeObj(path, m));
  return path;
}

// Largest distance between imported and original vertices.
double maxDeviation(const Scan& scan) {
  double worst = 0;
  EXPECT_EQ(scan.mesh.vertexCount(), visitor().vertexCount());
  for (std::size_t v = 0; v < std::min(scan.mesh.vertexCount(), visitor().vertexCount()); ++v) {
    worst = std::max(worst, (scan.mesh.positions[v] - visitor().positions[v]).norm());
  }
  return worst;
}

TEST(ScanImport, CentimetreZUpFacingMinusYIsPlacedInTheHAnimFrame) {
  // World (x, y, z) -> file (x, -z, y) in centimetres, shifted: up = +Z, the person faces -Y.
  const auto path = writeMapped("zup_cm.obj", [](const Vec3& p) {
    return Vec3(100 * p.x() + 37, -100 * p.z() - 12, 100 * p.y() + 80);
  });
  ImportOptions o;
  o.up = "z";
  o.facing = "-y";
  auto scan = importScan(path, o);
  ASSERT_TRUE(scan) << scan.error().toString();
  EXPECT_NEAR(boundingBox(scan->mesh).min().y(), 0.0, 1e-6);
  EXPECT_LT(maxDeviation(*scan), 0.02) << "placement differs from the H-Anim placement by more than 2 cm";
  // Orientation exactly right: the deviation is only a translation.
  const Vec3 shift = scan->mesh.positions[0] - visitor().positions[0];
  for (std::size_t v = 0; v < scan->mesh.vertexCount(); v += 97) {
    ASSERT_LT((scan->mesh.positions[v] - visitor().positions[v] - shift).norm(), 1e-4);
  }
  for (float c : scan->confidence)
    ASSERT_EQ(c, 1.0f);
  EXPECT_EQ(scan->viewCount.size(), scan->mesh.vertexCount());

  // The same file with everything automatic lands in the same place.
  auto automatic = importScan(path, ImportOptions{});
  ASSERT_TRUE(automatic) << automatic.error().toString();
  EXPECT_LT(maxDeviation(*automatic), 0.02);
}

TEST(ScanImport, MillimetreYUpFacingPlusXIsTurnedToFacePlusZ) {
  // Rotate the person to face +X (about Y by +90 degrees) in millimetres.
  const auto path = writeMapped(
      "yup_mm.obj", [](const Vec3& p) { return Vec3(1000 * p.z(), 1000 * p.y(), -1000 * p.x()); });
  ImportOptions o;
  o.units = "mm";
  o.facing = "+x";
  auto scan = importScan(path, o);
  ASSERT_TRUE(scan) << scan.error().toString();
  EXPECT_LT(maxDeviation(*scan), 0.02);
}

TEST(ScanImport, LyingDownTinyEmptyAndBadOptionsAreRefused) {
  const auto lying = writeMapped("lying.obj", [](const Vec3& p) { return Vec3(p.y(), p.z(), p.x()); });
  auto r = importScan(lying, ImportOptions{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("lying"), std::string::npos) << r.error().message();
  EXPECT_NE(r.error().message().find("lying.obj"), std::string::npos) << r.error().message();

  const auto lyingZ = writeMapped("lying_z.obj", [](const Vec3& p) { return Vec3(p.x(), p.z(), p.y()); });
  ImportOptions yUp;
  yUp.up = "y";
  auto rz = importScan(lyingZ, yUp);
  ASSERT_FALSE(rz);
  EXPECT_NE(rz.error().message().find("lying"), std::string::npos) << rz.error().message();

  const auto tiny = writeMapped("tiny.obj", [](const Vec3& p) { return Vec3(0.05 * p); });
  ImportOptions metres;
  metres.units = "m";
  auto t = importScan(tiny, metres);
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message().find("too small"), std::string::npos) << t.error().message();
  auto tAuto = importScan(tiny, ImportOptions{});
  ASSERT_FALSE(tAuto);
  EXPECT_NE(tAuto.error().message().find("tiny.obj"), std::string::npos) << tAuto.error().message();

  const auto dir = station::testing::makeTempDir("scan_import_bad");
  ASSERT_TRUE(writeFileAtomic(dir / "empty.obj", "# nothing\nv 0 0 0\n"));
  auto e = importScan(dir / "empty.obj", ImportOptions{});
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message().find("empty.obj"), std::string::npos) << e.error().message();

  ImportOptions badUp;
  badUp.up = "w";
  auto b = importScan(lying, badUp);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message().find("scan_import.up"), std::string::npos);
}

TEST(ScanImport, ManyPiecesAreRefused) {
  // 30 separate copies of a small box scattered around: not one person.
  Mesh pieces;
  for (int i = 0; i < 30; ++i) {
    Mesh box;
    const Vec3 o(0.3 * (i % 5), 0.3 * (i / 5), 0);
    for (int c = 0; c < 8; ++c)
      box.positions.push_back(o + 0.1 * Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1));
    box.triangles = {Tri(0, 2, 1), Tri(1, 2, 3), Tri(4, 5, 6), Tri(5, 7, 6), Tri(0, 1, 4), Tri(1, 5, 4),
                     Tri(2, 6, 3), Tri(3, 6, 7), Tri(0, 4, 2), Tri(2, 4, 6), Tri(1, 3, 5), Tri(3, 7, 5)};
    appendMesh(pieces, box);
  }
  const auto path = station::testing::makeTempDir("scan_import_pieces") / "pieces.stl";
  ASSERT_TRUE(writeObj(path.parent_path() / "pieces.obj", pieces));
  auto r = importScan(path.parent_path() / "pieces.obj", ImportOptions{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("pieces"), std::string::npos) << r.error().message();
}

TEST(ScanImport, ConfigSchemaHasTheKeys) {
  const ConfigSchema s = importConfigSchema();
  for (const char* k : {"scan_import.path", "scan_import.units", "scan_import.up", "scan_import.facing"}) {
    EXPECT_NE(s.find(k), nullptr) << k;
  }
  auto c = Config::parse("scan_import:\n  units: cm\n  up: z\n  facing: -y\n", "t.yaml", s);
  ASSERT_TRUE(c) << c.error().toString();
  auto o = importOptionsFromConfig(*c);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->units, "cm");
  EXPECT_EQ(o->up, "z");
  EXPECT_EQ(o->facing, "-y");
}

}  // namespace
}  // namespace station::acquisition
