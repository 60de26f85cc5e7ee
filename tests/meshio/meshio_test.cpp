// Mesh I/O: every reader on small hand-written files, writer round trips, bad input, and real data.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/fs.h"
#include "core/meshio/mesh_io.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// Expects a parse error whose message contains every given fragment.
void expectError(const Result<Mesh>& result, std::initializer_list<std::string> fragments) {
  ASSERT_FALSE(result.has_value()) << "expected an error";
  EXPECT_TRUE(result.error().code() == ErrorCode::kParse ||
              result.error().code() == ErrorCode::kInvalidArgument)
      << result.error().message();
  for (const std::string& f : fragments)
    EXPECT_THAT(result.error().message(), HasSubstr(f));
}

void expectNear(const Vec3& actual, const Vec3& expected, double tolerance = 1e-9) {
  EXPECT_NEAR(actual.x(), expected.x(), tolerance);
  EXPECT_NEAR(actual.y(), expected.y(), tolerance);
  EXPECT_NEAR(actual.z(), expected.z(), tolerance);
}

// A little-endian or big-endian byte writer for building binary files in tests.
class Bytes {
 public:
  explicit Bytes(bool bigEndian = false) : big_(bigEndian) {}
  Bytes& text(const std::string& s) {
    data_ += s;
    return *this;
  }
  template <class T>
  Bytes& put(T value) {
    char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    if (big_ == (std::endian::native == std::endian::little)) std::reverse(b, b + sizeof(T));
    data_.append(b, sizeof(T));
    return *this;
  }
  const std::string& str() const { return data_; }
  std::size_t size() const { return data_.size(); }

 private:
  bool big_;
  std::string data_;
};

// A unit cube centred at the origin as quads (OBJ indices, 1-based).
const char* kObjCube = R"(# cube
v -0.5 -0.5 -0.5
v 0.5 -0.5 -0.5
v 0.5 0.5 -0.5
v -0.5 0.5 -0.5
v -0.5 -0.5 0.5
v 0.5 -0.5 0.5
v 0.5 0.5 0.5
v -0.5 0.5 0.5
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 3 4 8 7
f 2 3 7 6
f 1 5 8 4
)";

Mesh makeTetra() {
  Mesh mesh;
  mesh.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  mesh.triangles = {Tri(0, 2, 1), Tri(0, 1, 3), Tri(0, 3, 2), Tri(1, 2, 3)};
  return mesh;
}

Mesh makeAttributedTetra() {
  Mesh mesh = makeTetra();
  mesh.positions[1] = Vec3(1.25, -0.5, 0.0625);
  mesh.normals = {Vec3f(0, 0, 1), Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(0.6f, 0.8f, 0)};
  mesh.colours = {Rgb8(255, 0, 0), Rgb8(0, 255, 0), Rgb8(0, 0, 255), Rgb8(10, 20, 30)};
  mesh.uvs = {Vec2f(0, 0), Vec2f(1, 0), Vec2f(0, 1), Vec2f(0.5f, 0.25f)};
  mesh.groupNames = {"base", "sides"};
  mesh.triangleGroup = {0, 1, 1, 1};
  return mesh;
}

// ---------------------------------------------------------------- format detection

TEST(MeshFormat, FromExtension) {
  EXPECT_EQ(*meshFormatFromPath("a/b/scan.PLY"), MeshFormat::kPly);
  EXPECT_EQ(*meshFormatFromPath("body.obj"), MeshFormat::kObj);
  EXPECT_EQ(*meshFormatFromPath("part.stl"), MeshFormat::kStl);
  EXPECT_EQ(*meshFormatFromPath("avatar.wrl"), MeshFormat::kVrml);
  EXPECT_EQ(*meshFormatFromPath("avatar.wrz"), MeshFormat::kVrml);
  EXPECT_EQ(*meshFormatFromPath("avatar.wrl.gz"), MeshFormat::kVrml);
  EXPECT_EQ(*meshFormatFromPath("avatar.x3d"), MeshFormat::kX3d);
  EXPECT_EQ(*meshFormatFromPath("avatar.x3dz"), MeshFormat::kX3d);
  auto bad = meshFormatFromPath("notes.txt");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code(), ErrorCode::kInvalidArgument);
  EXPECT_THAT(bad.error().message(), HasSubstr("notes.txt"));
}

// ---------------------------------------------------------------- OBJ

TEST(ReadObj, CubeQuadsAreTriangulated) {
  auto mesh = readObj(kObjCube, "cube.obj");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertexCount(), 8u);
  EXPECT_EQ(mesh->triangleCount(), 12u);
  EXPECT_NEAR(signedVolume(*mesh), 1.0, 1e-12);
  EXPECT_TRUE(analyseEdges(*mesh).closed());
  EXPECT_FALSE(mesh->hasGroups());
}

TEST(ReadObj, NegativeIndicesAreRelative) {
  auto mesh = readObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 1 1 0\nf -3 -1 -2\n", "rel.obj");
  ASSERT_TRUE(mesh) << mesh.error().message();
  ASSERT_EQ(mesh->triangleCount(), 2u);
  EXPECT_EQ(mesh->triangles[0], Tri(0, 1, 2));
  EXPECT_EQ(mesh->triangles[1], Tri(1, 3, 2));
}

TEST(ReadObj, GroupsAndObjectsBecomeTriangleGroups) {
  const char* text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
      "f 1 2 3\n"
      "g left arm\nf 1 2 4\nf 1 3 4\n"
      "o head\nf 2 3 4\n"
      "g left arm\nf 3 2 1\n";
  auto mesh = readObj(text, "groups.obj");
  ASSERT_TRUE(mesh) << mesh.error().message();
  ASSERT_TRUE(mesh->hasGroups());
  ASSERT_EQ(mesh->triangleCount(), 5u);
  auto nameOf = [&](std::size_t t) { return mesh->groupNames[mesh->triangleGroup[t]]; };
  EXPECT_EQ(nameOf(0), "default");
  EXPECT_EQ(nameOf(1), "left arm");
  EXPECT_EQ(nameOf(2), "left arm");
  EXPECT_EQ(nameOf(3), "head");
  EXPECT_EQ(nameOf(4), "left arm");
  EXPECT_EQ(mesh->groupNames.size(), 3u);
}

TEST(ReadObj, TextureAndNormalFormsFirstCornerWins) {
  const char* text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
      "vt 0 0\nvt 1 0\nvt 0 1\nvt 0.5 0.5\n"
      "vn 0 0 1\nvn 0 0 -1\n"
      "f 1/1/1 2/2/1 3/3/1\n"
      "f 2/4/2 4/4/2 3/4/2\n"  // vertex 2 and 3 already have uv / normal from the first face
      "f 1//1 2//1 4//1\n"
      "f 1/1 3/3 4/2\n"
      "f 1 2 3\n";
  auto mesh = readObj(text, "forms.obj");
  ASSERT_TRUE(mesh) << mesh.error().message();
  ASSERT_TRUE(mesh->hasUvs());
  ASSERT_TRUE(mesh->hasNormals());
  EXPECT_EQ(mesh->uvs[1], Vec2f(1, 0));
  EXPECT_EQ(mesh->uvs[2], Vec2f(0, 1));
  EXPECT_EQ(mesh->uvs[3], Vec2f(0.5f, 0.5f));
  EXPECT_EQ(mesh->normals[3], Vec3f(0, 0, -1));
  EXPECT_EQ(mesh->normals[0], Vec3f(0, 0, 1));
  EXPECT_EQ(mesh->triangleCount(), 5u);
}

TEST(ReadObj, VertexColoursExtension) {
  auto mesh = readObj("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n", "colour.obj");
  ASSERT_TRUE(mesh) << mesh.error().message();
  ASSERT_TRUE(mesh->hasColours());
  EXPECT_EQ(mesh->colours[0], Rgb8(255, 0, 0));
  EXPECT_EQ(mesh->colours[2], Rgb8(0, 0, 255));
}

TEST(ReadObj, CrLfAndCommentsAndOtherStatements) {
  auto mesh =
      readObj("mtllib a.mtl\r\nv 0 0 0 # origin\r\nv 1 0 0\r\nv 0 1 0\r\nusemtl skin\r\ns 1\r\nf 1 2 3\r\n",
              "crlf.obj");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->triangleCount(), 1u);
}

TEST(ReadObjBad, IndexOutOfRangeNamesLine) {
  expectError(readObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "body.obj"),
              {"body.obj:4:", "face refers to vertex 9 but only 3 vertices are defined before it"});
}

TEST(ReadObjBad, NegativeIndexBeforeFirstVertex) {
  expectError(readObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -7\n", "body.obj"),
              {"body.obj:4: face refers to vertex -7 but only 3 vertices are defined before it"});
}

TEST(ReadObjBad, ZeroIndex) {
  expectError(readObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "z.obj"), {"z.obj:4:"});
}

TEST(ReadObjBad, TextureIndexOutOfRange) {
  expectError(readObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n", "t.obj"),
              {"t.obj:5:", "texture coordinate 2"});
}

TEST(ReadObjBad, NotFiniteCoordinate) {
  expectError(readObj("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "n.obj"), {"n.obj:2:", "not finite"});
  expectError(readObj("v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", "i.obj"), {"i.obj:2:", "not finite"});
  expectError(readObj("v 0 0 0\nv 1 1e999 0\nv 0 1 0\nf 1 2 3\n", "o.obj"), {"o.obj:2:", "not finite"});
}

TEST(ReadObjBad, BadNumberAndShortLines) {
  expectError(readObj("v 0 0 zero\n", "b.obj"), {"b.obj:1:", "bad number 'zero'"});
  expectError(readObj("v 0 0\n", "s.obj"), {"s.obj:1:", "3 coordinates"});
  expectError(readObj("v 0 0 0\nv 1 0 0\nf 1 2\n", "f.obj"), {"f.obj:3:", "2 corners"});
  expectError(readObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/x 2 3\n", "c.obj"), {"c.obj:4:", "bad texture index"});
  expectError(readObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n", "c.obj"),
              {"c.obj:4:", "bad face corner"});
}

TEST(ReadObjBad, EmptyAndNoFaces) {
  expectError(readObj("", "empty.obj"), {"empty.obj", "contains no triangles"});
  expectError(readObj("v 0 0 0\nv 1 0 0\n", "points.obj"), {"points.obj", "contains no triangles"});
}

TEST(ReadObjBad, Limits) {
  MeshReadLimits limits;
  limits.maxVertices = 2;
  expectError(readObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "l.obj", limits),
              {"l.obj:3:", "more than 2 vertices"});
  limits = {};
  limits.maxPolygonVertices = 3;
  expectError(readObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n", "p.obj", limits),
              {"p.obj:5:", "limit 3"});
  limits = {};
  limits.maxTriangles = 1;
  expectError(readObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n", "t.obj", limits),
              {"t.obj:5:", "triangles"});
}

// ---------------------------------------------------------------- PLY

TEST(ReadPly, AsciiCubeWithColoursNormalsAndQuads) {
  const char* text =
      "ply\nformat ascii 1.0\ncomment hand-written cube\n"
      "element vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
      "element face 6\nproperty list uchar int vertex_indices\nproperty int flags\nend_header\n"
      "-0.5 -0.5 -0.5 0 0 -1 255 0 0 255\n0.5 -0.5 -0.5 0 0 -1 0 255 0 255\n0.5 0.5 -0.5 0 0 -1 0 0 255 255\n"
      "-0.5 0.5 -0.5 0 0 -1 1 2 3 255\n-0.5 -0.5 0.5 0 0 1 4 5 6 255\n0.5 -0.5 0.5 0 0 1 7 8 9 255\n"
      "0.5 0.5 0.5 0 0 1 10 11 12 255\n-0.5 0.5 0.5 0 0 1 13 14 15 255\n"
      "4 0 3 2 1 7\n4 4 5 6 7 7\n4 0 1 5 4 7\n4 2 3 7 6 7\n4 1 2 6 5 7\n4 0 4 7 3 7\n";
  auto mesh = readPly(text, "cube.ply");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertexCount(), 8u);
  EXPECT_EQ(mesh->triangleCount(), 12u);
  EXPECT_NEAR(signedVolume(*mesh), 1.0, 1e-6);
  ASSERT_TRUE(mesh->hasColours());
  ASSERT_TRUE(mesh->hasNormals());
  EXPECT_EQ(mesh->colours[1], Rgb8(0, 255, 0));
  EXPECT_EQ(mesh->colours[7], Rgb8(13, 14, 15));
  EXPECT_EQ(mesh->normals[4], Vec3f(0, 0, 1));
}

TEST(ReadPly, AsciiTextureCoordinatesUV) {
  const char* text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
      "property float u\nproperty float v\nelement face 1\nproperty list uchar uint "
      "vertex_index\nend_header\n"
      "0 0 0 0 0\n1 0 0 1 0\n0 1 0 0.25 1\n3 0 1 2\n";
  auto mesh = readPly(text, "uv.ply");
  ASSERT_TRUE(mesh) << mesh.error().message();
  ASSERT_TRUE(mesh->hasUvs());
  EXPECT_EQ(mesh->uvs[2], Vec2f(0.25f, 1.0f));
}

// A big-endian file built byte by byte: float colours, an extra list property on the vertex, a short
// face count type, int indices, an extra face property and an extra element after the faces.
TEST(ReadPly, BigEndianBuiltByteByByte) {
  Bytes b(true);
  b.text(
      "ply\nformat binary_big_endian 1.0\n"
      "element vertex 4\nproperty double x\nproperty float y\nproperty float z\n"
      "property float red\nproperty float green\nproperty float blue\nproperty list uchar short extra\n"
      "property float s\nproperty float t\n"
      "element face 1\nproperty uchar tag\nproperty list ushort int vertex_indices\nproperty double quality\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n");
  const double xs[4] = {0, 1, 1, 0};
  const float ys[4] = {0, 0, 1, 1};
  for (int i = 0; i < 4; ++i) {
    b.put(xs[i]).put(ys[i]).put(2.5f);
    b.put(1.0f).put(0.5f).put(0.0f);
    b.put(std::uint8_t(i));  // a list of i shorts
    for (int k = 0; k < i; ++k)
      b.put(std::int16_t(-k));
    b.put(0.25f * i).put(1.0f - 0.25f * i);
  }
  b.put(std::uint8_t(9)).put(std::uint16_t(4));
  for (std::int32_t index : {0, 1, 2, 3})
    b.put(index);
  b.put(0.75);
  b.put(std::int32_t(0)).put(std::int32_t(1));
  auto mesh = readPly(b.str(), "be.ply");
  ASSERT_TRUE(mesh) << mesh.error().message();
  ASSERT_EQ(mesh->vertexCount(), 4u);
  ASSERT_EQ(mesh->triangleCount(), 2u);
  expectNear(mesh->positions[2], Vec3(1, 1, 2.5));
  EXPECT_EQ(mesh->triangles[0], Tri(0, 1, 2));
  EXPECT_EQ(mesh->triangles[1], Tri(0, 2, 3));
  ASSERT_TRUE(mesh->hasColours());
  EXPECT_EQ(mesh->colours[3], Rgb8(255, 128, 0));
  ASSERT_TRUE(mesh->hasUvs());
  EXPECT_EQ(mesh->uvs[3], Vec2f(0.75f, 0.25f));
}

TEST(ReadPly, BinaryLittleEndianFromEncoder) {
  std::string bytes = encodePly(makeTetra());
  auto mesh = readPly(bytes, "tetra.ply");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->triangles, makeTetra().triangles);
}

TEST(ReadPlyBad, IndexOutOfRangeNamesByteOffset) {
  Bytes b;
  b.text(
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n");
  const std::size_t body = b.size();
  for (int i = 0; i < 9; ++i)
    b.put(float(i));
  b.put(std::uint8_t(3)).put(0).put(1).put(2);
  b.put(std::uint8_t(3)).put(0).put(90210).put(2);
  const std::size_t offset = body + 36 + 13 + 1 + 4;
  expectError(readPly(b.str(), "scan.ply"),
              {"scan.ply: byte " + std::to_string(offset) +
               ": face 1 has vertex index 90210 but there are only 3 vertices"});
}

TEST(ReadPlyBad, NegativeIndexAscii) {
  const char* text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n";
  expectError(readPly(text, "neg.ply"), {"neg.ply:13:", "face 0 has vertex index -1"});
}

TEST(ReadPlyBad, DeclaredCountLargerThanFile) {
  Bytes b;
  b.text(
      "ply\nformat binary_little_endian 1.0\nelement vertex 40000000\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n");
  b.put(1.0f).put(2.0f).put(3.0f);
  expectError(readPly(b.str(), "huge.ply"),
              {"huge.ply:3:", "declares 40000000 vertex elements", "only 12 bytes follow"});
  const char* ascii =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 99999999999\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 "
      "0 1 2\n";
  expectError(readPly(ascii, "huge2.ply"), {"huge2.ply:7:", "99999999999"});
}

TEST(ReadPlyBad, DeclaredCountAboveLimits) {
  MeshReadLimits limits;
  limits.maxVertices = 2;
  const char* text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expectError(readPly(text, "lim.ply", limits), {"lim.ply:3:", "declares 3 vertices (limit 2)"});
}

TEST(ReadPlyBad, TruncatedBinary) {
  std::string bytes = encodePly(makeTetra());
  bytes.resize(bytes.size() - 5);
  expectError(readPly(bytes, "cut.ply"),
              {"cut.ply: byte " + std::to_string(bytes.size()), "file ends inside face 3"});
}

TEST(ReadPlyBad, TruncatedAscii) {
  const char* text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n";
  expectError(readPly(text, "cut.ply"), {"cut.ply:", "file ends inside face 0"});
}

TEST(ReadPlyBad, NotFiniteBinaryVertex) {
  Bytes b;
  b.text(
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n");
  const std::size_t body = b.size();
  b.put(0.f).put(0.f).put(0.f).put(1.f).put(std::nanf("")).put(0.f).put(0.f).put(1.f).put(0.f);
  b.put(std::uint8_t(3)).put(0).put(1).put(2);
  expectError(readPly(b.str(), "nan.ply"),
              {"nan.ply: byte " + std::to_string(body + 12), "vertex 1", "not finite"});
}

TEST(ReadPlyBad, HeaderProblems) {
  expectError(readPly("", "e.ply"), {"e.ply:", "end_header"});
  expectError(readPly("obj\n", "x.ply"), {"x.ply:1:", "not a PLY"});
  expectError(readPly("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", "h.ply"),
              {"h.ply:", "end_header"});
  expectError(readPly("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "t.ply"),
              {"t.ply:4:", "unknown property type"});
  expectError(
      readPly("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n", "xyz.ply"),
      {"xyz.ply:3:", "lacks x, y or z"});
  expectError(readPly("ply\nformat ascii 1.0\nelement vertex -4\nend_header\n", "n.ply"),
              {"n.ply:3:", "bad element count"});
  expectError(
      readPly(
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
          "end_header\n0 0 0\n1 0 0\n0 1 0\n",
          "pts.ply"),
      {"pts.ply", "contains no triangles"});
}

TEST(ReadPlyBad, PolygonWithTooFewCorners) {
  const char* text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n";
  expectError(readPly(text, "two.ply"), {"two.ply:13:", "face 0 has 2 vertices"});
}

// ---------------------------------------------------------------- STL

std::string asciiStlCube() {
  auto p = [](int i) { return Vec3((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5); };
  // Six faces as two triangles each, outward winding.
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {1, 3, 7, 5}, {0, 4, 6, 2}};
  std::string out = "solid cube made by hand\n";
  for (const auto& f : faces) {
    for (const auto& tri : {std::array<int, 3>{f[0], f[1], f[2]}, std::array<int, 3>{f[0], f[2], f[3]}}) {
      out += "  facet normal 0 0 0\n    outer loop\n";
      for (int k : tri) {
        Vec3 v = p(k);
        out += "      vertex " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " +
               std::to_string(v.z()) + "\n";
      }
      out += "    endloop\n  endfacet\n";
    }
  }
  out += "endsolid cube made by hand\n";
  return out;
}

std::string binaryStl(const Mesh& mesh, const std::string& header) {
  Bytes b;
  std::string h = header;
  h.resize(80, ' ');
  b.text(h).put(static_cast<std::uint32_t>(mesh.triangles.size()));
  for (const Tri& t : mesh.triangles) {
    b.put(0.f).put(0.f).put(0.f);
    for (int k = 0; k < 3; ++k) {
      const Vec3& v = mesh.positions[t[k]];
      b.put(float(v.x())).put(float(v.y())).put(float(v.z()));
    }
    b.put(std::uint16_t(0));
  }
  return b.str();
}

TEST(ReadStl, AsciiCubeIsMergedIntoIndexedMesh) {
  auto mesh = readStl(asciiStlCube(), "cube.stl");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertexCount(), 8u);
  EXPECT_EQ(mesh->triangleCount(), 12u);
  EXPECT_NEAR(signedVolume(*mesh), 1.0, 1e-6);
  EXPECT_TRUE(analyseEdges(*mesh).closed());
}

TEST(ReadStl, BinaryDetectedBySizeEvenWithSolidHeader) {
  auto mesh = readStl(binaryStl(makeTetra(), "solid this header lies, the file is binary"), "tetra.stl");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertexCount(), 4u);
  EXPECT_EQ(mesh->triangleCount(), 4u);
  EXPECT_TRUE(analyseEdges(*mesh).closed());
  EXPECT_NEAR(signedVolume(*mesh), signedVolume(makeTetra()), 1e-7);
}

TEST(ReadStl, SignedZeroMerged) {
  Mesh mesh = makeTetra();
  std::string bytes = binaryStl(mesh, "negative zero");
  // Make the first triangle's first vertex -0.0 (x) instead of 0.0.
  float minusZero = -0.0f;
  std::memcpy(bytes.data() + 84 + 12, &minusZero, 4);
  auto read = readStl(bytes, "z.stl");
  ASSERT_TRUE(read) << read.error().message();
  EXPECT_EQ(read->vertexCount(), 4u);
}

TEST(ReadStlBad, BinarySizeMismatch) {
  std::string bytes = binaryStl(makeTetra(), "binary");
  bytes.resize(bytes.size() - 7);
  expectError(readStl(bytes, "cut.stl"), {"cut.stl: byte 80:", "declares 4 triangles", "has 277 bytes"});
}

TEST(ReadStlBad, BinaryNotFinite) {
  std::string bytes = binaryStl(makeTetra(), "binary");
  float inf = INFINITY;
  std::memcpy(bytes.data() + 84 + 50 + 12 + 12 + 4, &inf, 4);
  expectError(readStl(bytes, "inf.stl"),
              {"inf.stl: byte " + std::to_string(84 + 50 + 24), "triangle 1", "not finite"});
}

TEST(ReadStlBad, AsciiProblems) {
  std::string cube = asciiStlCube();
  expectError(readStl(cube.substr(0, cube.size() / 2), "half.stl"), {"half.stl:"});
  expectError(readStl("solid x\n facet normal 0 0 0\n outer loop\n vertex 0 0 0\n vertex 1 0 nan\n", "n.stl"),
              {"n.stl:5:", "not finite"});
  expectError(
      readStl("solid x\n facet normal 0 0 0\n outer loop\n vertex 0 0 0\n vertex 1 0 0\n endloop\n endfacet\n"
              "endsolid x\n",
              "two.stl"),
      {"two.stl:6:", "2 vertices"});
  expectError(readStl("solid empty\nendsolid empty\n", "empty.stl"), {"empty.stl", "contains no triangles"});
  expectError(readStl("hello", "short.stl"), {"short.stl: byte 5"});
}

// ---------------------------------------------------------------- VRML97

TEST(ReadVrml, CubeFile) {
  auto data = readFile(testing::repoTestData() / "meshio" / "cube.wrl");
  ASSERT_TRUE(data) << data.error().message();
  auto mesh = readVrml(*data, "cube.wrl");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertexCount(), 8u);
  EXPECT_EQ(mesh->triangleCount(), 12u);
  EXPECT_NEAR(signedVolume(*mesh), 1.0, 1e-12);
  auto box = boundingBox(*mesh);
  expectNear(box.min(), Vec3(-0.5, 0.5, -0.5));
  ASSERT_TRUE(mesh->hasGroups());
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[0]], "CubeShape");
}

TEST(ReadVrml, GzipWrz) {
  const auto path = testing::repoTestData() / "meshio" / "cube.wrz";
  auto mesh = readMesh(path);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->triangleCount(), 12u);
  auto bytes = readFile(path);
  ASSERT_TRUE(bytes);
  auto fromMemory = readVrml(*bytes, "cube.wrz");
  ASSERT_TRUE(fromMemory) << fromMemory.error().message();
  EXPECT_EQ(fromMemory->positions, mesh->positions);
}

TEST(ReadVrml, NestedTransformsAreApplied) {
  const char* text = R"(#VRML V2.0 utf8
Transform {
  translation 1 0 0
  children Transform {
    rotation 0 0 1 1.5707963267948966
    scale 2 2 2
    children [
      Shape { geometry IndexedFaceSet { coord Coordinate { point [ 1 0 0, 0 1 0, 0 0 1 ] } coordIndex [ 0 1 2 ] } }
    ]
  }
}
Transform {
  center 1 0 0
  rotation 0 1 0 3.141592653589793
  children [ Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 0 1 0, 0 0 1 ] } coordIndex [ 0 1 2 -1 ] } } ]
}
Transform {
  scale 2 1 1
  scaleOrientation 0 0 1 0.7853981633974483
  children [ Shape { geometry IndexedFaceSet { coord Coordinate { point [ 1 0 0, 0 1 0, 0 0 1 ] } coordIndex [ 0 1 2 -1 ] } } ]
}
)";
  auto mesh = readVrml(text, "nested.wrl");
  ASSERT_TRUE(mesh) << mesh.error().message();
  ASSERT_EQ(mesh->vertexCount(), 9u);
  // Scaled by 2, turned 90 degrees about z, moved by +x.
  expectNear(mesh->positions[0], Vec3(1, 2, 0));
  expectNear(mesh->positions[1], Vec3(-1, 0, 0));
  expectNear(mesh->positions[2], Vec3(1, 0, 2));
  // Half a turn about y through the centre (1, 0, 0).
  expectNear(mesh->positions[3], Vec3(2, 0, 0));
  expectNear(mesh->positions[5], Vec3(2, 0, -1));
  // Scale 2 along the axis at 45 degrees: (1,0,0) -> (1.5, 0.5, 0).
  expectNear(mesh->positions[6], Vec3(1.5, 0.5, 0));
  expectNear(mesh->positions[7], Vec3(0.5, 1.5, 0));
}

TEST(ReadVrml, DefUseOfCoordinateAndShape) {
  const char* text = R"(#VRML V2.0 utf8
DEF Left Transform { children [
  DEF Tri Shape { geometry DEF Faces IndexedFaceSet {
    coord DEF Points Coordinate { point [ 0 0 0, 1 0 0, 0 1 0, 1 1 0 ] }
    coordIndex [ 0 1 2 -1, 1 3 2 -1 ] } }
] }
Transform { translation 0 0 5 children [ USE Tri ] }
Transform { translation 0 0 10 children [ Shape { geometry IndexedFaceSet { coord USE Points coordIndex [ 0 1 3 ] } } ] }
DEF Extra Transform { translation 0 0 20 children Shape { geometry USE Faces } }
)";
  auto mesh = readVrml(text, "defuse.wrl");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertexCount(), 16u);
  EXPECT_EQ(mesh->triangleCount(), 7u);
  expectNear(mesh->positions[5], Vec3(1, 0, 5));
  expectNear(mesh->positions[11], Vec3(1, 1, 10));
  expectNear(mesh->positions[15], Vec3(1, 1, 20));
  ASSERT_TRUE(mesh->hasGroups());
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[0]], "Tri");
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[2]], "Tri");
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[4]], "default");
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[6]], "Extra");
}

// The H-Anim 1.1 pattern: PROTO declarations, Humanoid / Joint / Segment instances, ROUTEs, a Script.
TEST(ReadVrml, HanimProtoInstancesAndSkippedStatements) {
  const char* text = R"(#VRML V2.0 utf8
PROTO Joint [
  exposedField SFVec3f center 0 0 0
  exposedField MFNode children []
  exposedField SFRotation rotation 0 0 1 0
  field SFString name ""
] { Transform { center IS center rotation IS rotation children IS children } }
PROTO Segment [ exposedField MFNode children [] field SFString name "" ] { Group { children IS children } }
EXTERNPROTO Site [ exposedField SFVec3f translation ] [ "urn:inet:h-anim.org:library:Site" "site.wrl#Site" ]
PROTO Humanoid [ field MFNode humanoidBody [] field MFNode joints [] field SFVec3f translation 0 0 0 ] {
  Transform { translation IS translation children IS humanoidBody } }
DEF Humanoid Humanoid {
  translation 0 1 0
  humanoidBody [
    DEF hanim_HumanoidRoot Joint {
      name "HumanoidRoot"
      center 0 1 0
      children [
        DEF hanim_sacrum Segment {
          name "sacrum"
          children [ Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 -1 ] } } ]
        }
        DEF hanim_l_hip Joint {
          name "l_hip"
          rotation 0 1 0 0
          children [
            DEF hanim_l_thigh Segment { children [ Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 -1 0, 1 -1 0, 0 -2 0 ] } coordIndex [ 0 1 2 ] } } ] }
          ]
        }
      ]
    }
  ]
  joints [ USE hanim_HumanoidRoot USE hanim_l_hip ]
}
DEF Clock TimeSensor { cycleInterval 2 loop TRUE }
DEF Mover Script {
  eventIn SFFloat set_fraction
  eventOut SFRotation value_changed
  field SFNode target USE Clock
  url "javascript: function set_fraction(f) { value_changed = new SFRotation(0,1,0,f); }"
}
ROUTE Clock.fraction_changed TO Mover.set_fraction
ROUTE Mover.value_changed TO hanim_l_hip.set_rotation
Switch { whichChoice -1 choice [ Shape { geometry IndexedFaceSet { coord Coordinate { point [ 9 9 9, 8 9 9, 9 8 9 ] } coordIndex [ 0 1 2 ] } } ] }
)";
  auto mesh = readVrml(text, "hanim.wrl");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->triangleCount(), 2u);  // joints [USE ...] must not duplicate, the Switch shows nothing
  ASSERT_TRUE(mesh->hasGroups());
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[0]], "hanim_sacrum");
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[1]], "hanim_l_thigh");
  expectNear(mesh->positions[2], Vec3(0, 2, 0));  // humanoid translation applies
}

TEST(ReadVrml, ColoursAndTextureCoordinates) {
  const char* text = R"(#VRML V2.0 utf8
Shape { geometry IndexedFaceSet {
  coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0 ] }
  coordIndex [ 0 1 2 3 -1 ]
  color Color { color [ 1 0 0, 0 1 0, 0 0 1 ] }
  colorIndex [ 2 1 0 0 -1 ]
  texCoord TextureCoordinate { point [ 0 0, 1 0, 1 1, 0 1 ] }
} }
Transform { translation 5 0 0 children Shape { geometry IndexedFaceSet {
  coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }
  coordIndex [ 0 1 2 ]
  colorPerVertex FALSE
  color Color { color [ 0.5 0.5 0.5 ] }
} } }
)";
  auto mesh = readVrml(text, "colours.wrl");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->triangleCount(), 3u);
  ASSERT_TRUE(mesh->hasColours());
  EXPECT_EQ(mesh->colours[0], Rgb8(0, 0, 255));
  EXPECT_EQ(mesh->colours[1], Rgb8(0, 255, 0));
  EXPECT_EQ(mesh->colours[3], Rgb8(255, 0, 0));
  EXPECT_EQ(mesh->colours[5], Rgb8(128, 128, 128));
  ASSERT_TRUE(mesh->hasUvs());
  EXPECT_EQ(mesh->uvs[2], Vec2f(1, 1));
  EXPECT_EQ(mesh->uvs[5], Vec2f(0, 0));  // the second shape has none
}

TEST(ReadVrml, CcwFalseAndLod) {
  const char* text = R"(#VRML V2.0 utf8
LOD { level [
  Shape { geometry IndexedFaceSet { ccw FALSE coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } }
  Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } }
] }
)";
  auto mesh = readVrml(text, "lod.wrl");
  ASSERT_TRUE(mesh) << mesh.error().message();
  ASSERT_EQ(mesh->triangleCount(), 1u);
  EXPECT_EQ(mesh->triangles[0], Tri(0, 2, 1));
}

TEST(ReadVrmlBad, IndexOutOfRangeNamesLine) {
  const char* text =
      "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\n coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] "
      "}\n"
      " coordIndex [ 0 1 7 -1 ]\n} }\n";
  expectError(readVrml(text, "bad.wrl"), {"bad.wrl:4:", "coordIndex refers to point 7", "only 3"});
}

TEST(ReadVrmlBad, SyntaxErrors) {
  expectError(readVrml("#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\n", "open.wrl"),
              {"open.wrl:", "never closed"});
  expectError(readVrml("#VRML V2.0 utf8\nTransform { children [ USE Nothing ] }\n", "use.wrl"),
              {"use.wrl:2:", "USE of undefined name 'Nothing'"});
  expectError(
      readVrml(
          "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 x0 ] } } }\n",
          "num.wrl"),
      {"num.wrl:2:", "bad number 'x0'"});
  expectError(readVrml("#VRML V2.0 utf8\nWorldInfo { title \"unterminated }\n", "str.wrl"),
              {"str.wrl:2:", "not terminated"});
  expectError(readVrml("Shape {}", "nohdr.wrl"), {"nohdr.wrl:1:", "not a VRML97 file"});
  expectError(readVrml("#VRML V1.0 ascii\n", "v1.wrl"), {"v1.wrl:1:", "VRML 1.0"});
  expectError(readVrml("#VRML V2.0 utf8\nWorldInfo { title \"nothing here\" }\n", "empty.wrl"),
              {"empty.wrl", "contains no triangles"});
}

TEST(ReadVrmlBad, NotFinitePoint) {
  const char* text =
      "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {\n coord Coordinate { point [ 0 0 0, 1 nan 0, 0 1 0 "
      "] }\n"
      " coordIndex [ 0 1 2 -1 ]\n} }\n";
  expectError(readVrml(text, "nan.wrl"), {"nan.wrl:3:", "not finite"});
}

TEST(ReadVrmlBad, DeepNestingIsRefused) {
  std::string text = "#VRML V2.0 utf8\n";
  for (int i = 0; i < 5000; ++i)
    text += "Group { children [\n";
  expectError(readVrml(text, "deep.wrl"), {"deep.wrl:", "nested deeper than 256"});
}

TEST(ReadVrmlBad, ExponentialUseIsBounded) {
  std::string text =
      "#VRML V2.0 utf8\nDEF G0 Group { children [ Shape { geometry IndexedFaceSet { coord Coordinate { point "
      "[ 0 0 0 1 0 0 "
      "0 1 0 ] } coordIndex [ 0 1 2 ] } } ] }\n";
  for (int i = 1; i < 60; ++i) {
    text += "DEF G" + std::to_string(i) + " Group { children [ USE G" + std::to_string(i - 1) + " USE G" +
            std::to_string(i - 1) + " ] }\n";
  }
  MeshReadLimits limits;
  limits.maxTriangles = 1000;
  expectError(readVrml(text, "bomb.wrl", limits), {"bomb.wrl:"});
}

// ---------------------------------------------------------------- X3D

TEST(ReadX3d, IndexedFaceSetAndTriangleSetWithTransformsAndDefUse) {
  const char* text = R"(<?xml version="1.0" encoding="UTF-8"?>
<X3D profile='Immersive' version='4.0'>
  <head><meta name='title' content='test'/></head>
  <Scene>
    <Transform DEF='Body' translation='0 1 0'>
      <Shape DEF='Quad'>
        <Appearance><Material diffuseColor='1 0 0'/></Appearance>
        <IndexedFaceSet coordIndex='0 1 2 3 -1'>
          <Coordinate DEF='QuadPoints' point='0 0 0, 1 0 0, 1 1 0, 0 1 0'/>
        </IndexedFaceSet>
      </Shape>
      <Transform rotation='0 0 1 1.5707963267948966' scale='2 2 2'>
        <Shape>
          <IndexedTriangleSet index='0 1 2 0 2 3' ccw='true'>
            <Coordinate USE='QuadPoints'/>
            <Color color='1 0 0 0 1 0 0 0 1 1 1 1'/>
          </IndexedTriangleSet>
        </Shape>
      </Transform>
    </Transform>
    <Transform translation='0 0 3'><Shape USE='Quad'/></Transform>
    <ROUTE fromNode='a' fromField='b' toNode='c' toField='d'/>
  </Scene>
</X3D>
)";
  auto mesh = readX3d(text, "scene.x3d");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertexCount(), 12u);
  EXPECT_EQ(mesh->triangleCount(), 6u);
  expectNear(mesh->positions[1], Vec3(1, 1, 0));
  expectNear(mesh->positions[5], Vec3(0, 3, 0));   // (1,0,0) scaled 2, turned 90 degrees, moved up 1
  expectNear(mesh->positions[10], Vec3(1, 1, 3));  // the USE'd Shape outside Body: no +1 in y
  ASSERT_TRUE(mesh->hasGroups());
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[0]], "Quad");
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[2]], "Body");
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[4]], "Quad");
  ASSERT_TRUE(mesh->hasColours());
  EXPECT_EQ(mesh->colours[5], Rgb8(0, 255, 0));
  EXPECT_EQ(mesh->colours[0], Rgb8(255, 255, 255));
}

TEST(ReadX3d, HanimHumanoidSkinUsesSkinCoord) {
  const char* text = R"(<X3D version='4.0'><Scene>
  <HAnimHumanoid DEF='hanim_Test' name='Test' scale='0.5 0.5 0.5' version='2.0'>
    <HAnimJoint DEF='hanim_humanoid_root' name='humanoid_root' center='0 1 0' containerField='skeleton'>
      <HAnimSegment DEF='hanim_sacrum' name='sacrum'>
        <Transform translation='0 2 0'>
          <Shape><IndexedFaceSet coordIndex='0 1 2'><Coordinate point='0 0 0 1 0 0 0 1 0'/></IndexedFaceSet></Shape>
        </Transform>
      </HAnimSegment>
      <HAnimJoint DEF='hanim_l_hip' name='l_hip' center='0.1 0.9 0' skinCoordIndex='0 1' skinCoordWeight='1 1'/>
    </HAnimJoint>
    <HAnimJoint USE='hanim_humanoid_root' containerField='joints'/>
    <HAnimJoint USE='hanim_l_hip' containerField='joints'/>
    <HAnimSegment USE='hanim_sacrum' containerField='segments'/>
    <Coordinate DEF='TestSkinCoord' containerField='skinCoord' point='0 0 0, 2 0 0, 2 4 0, 0 4 0'/>
    <Shape DEF='TestSkin' containerField='skin'>
      <IndexedFaceSet coordIndex='0 1 2 3 -1'><Coordinate USE='TestSkinCoord'/></IndexedFaceSet>
    </Shape>
  </HAnimHumanoid>
</Scene></X3D>)";
  auto mesh = readX3d(text, "humanoid.x3d");
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->triangleCount(), 3u);  // one segment triangle (not repeated by segments USE) + skin quad
  ASSERT_TRUE(mesh->hasGroups());
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[0]], "hanim_sacrum");
  EXPECT_EQ(mesh->groupNames[mesh->triangleGroup[2]], "TestSkin");
  expectNear(mesh->positions[1], Vec3(0.5, 1, 0));  // segment geometry under the humanoid's scale
  expectNear(mesh->positions[5], Vec3(1, 2, 0));    // skin point (2,4,0) scaled by 0.5
}

TEST(ReadX3dBad, MalformedXmlNamesLine) {
  expectError(readX3d("<X3D>\n<Scene>\n<Shape>\n</Scene>\n", "broken.x3d"), {"broken.x3d:", "XML error"});
  expectError(readX3d("<html><body/></html>", "page.x3d"), {"page.x3d:1:", "not an X3D file"});
  expectError(readX3d("<X3D><head/></X3D>", "noscene.x3d"), {"noscene.x3d:", "no Scene"});
  expectError(readX3d("", "empty.x3d"), {"empty.x3d"});
}

TEST(ReadX3dBad, BadNumbersAndIndices) {
  expectError(readX3d("<X3D><Scene>\n<Shape>\n<IndexedFaceSet coordIndex='0 1 two'>"
                      "<Coordinate point='0 0 0 1 0 0 0 1 0'/></IndexedFaceSet></Shape></Scene></X3D>",
                      "num.x3d"),
              {"num.x3d:3:", "bad number 'two'"});
  expectError(readX3d("<X3D><Scene>\n<Shape>\n<IndexedTriangleSet index='0 1 5'>"
                      "<Coordinate point='0 0 0 1 0 0 0 1 0'/></IndexedTriangleSet></Shape></Scene></X3D>",
                      "idx.x3d"),
              {"idx.x3d:3:", "index refers to point 5"});
  expectError(readX3d("<X3D><Scene><Shape><IndexedFaceSet coordIndex='0 1 2'>"
                      "<Coordinate point='0 0 0 1 0'/></IndexedFaceSet></Shape></Scene></X3D>",
                      "pts.x3d"),
              {"pts.x3d:1:", "not a multiple of 3"});
  expectError(readX3d("<X3D><Scene><Transform><Shape USE='nope'/></Transform></Scene></X3D>", "use.x3d"),
              {"use.x3d:1:", "USE of undefined name 'nope'"});
  expectError(readX3d("<X3D><Scene><Group/></Scene></X3D>", "none.x3d"),
              {"none.x3d", "contains no triangles"});
}

TEST(ReadX3dBad, DeepNestingIsRefused) {
  std::string text = "<X3D><Scene>";
  for (int i = 0; i < 3000; ++i)
    text += "<Group>";
  for (int i = 0; i < 3000; ++i)
    text += "</Group>";
  text += "</Scene></X3D>";
  expectError(readX3d(text, "deep.x3d"), {"deep.x3d:", "nested deeper than 256"});
}

// ---------------------------------------------------------------- writers and round trips

void expectSameMesh(const Mesh& a, const Mesh& b, double tolerance) {
  ASSERT_EQ(a.vertexCount(), b.vertexCount());
  ASSERT_EQ(a.triangles, b.triangles);
  for (std::size_t i = 0; i < a.vertexCount(); ++i)
    expectNear(a.positions[i], b.positions[i], tolerance);
}

TEST(RoundTrip, BinaryPlyKeepsAttributes) {
  const Mesh mesh = makeAttributedTetra();
  const auto dir = testing::makeTempDir("meshio");
  const auto path = dir / "tetra.ply";
  ASSERT_TRUE(writePly(path, mesh));
  auto read = readMesh(path);
  ASSERT_TRUE(read) << read.error().message();
  expectSameMesh(mesh, *read, 1e-7);
  EXPECT_EQ(read->normals, mesh.normals);
  EXPECT_EQ(read->colours, mesh.colours);
  EXPECT_EQ(read->uvs, mesh.uvs);
}

TEST(RoundTrip, AsciiPlyAndDoublePositions) {
  const Mesh mesh = makeAttributedTetra();
  PlyWriteOptions options;
  options.binary = false;
  auto read = readPly(encodePly(mesh, options), "ascii.ply");
  ASSERT_TRUE(read) << read.error().message();
  expectSameMesh(mesh, *read, 1e-7);
  EXPECT_EQ(read->colours, mesh.colours);
  EXPECT_EQ(read->uvs, mesh.uvs);

  Mesh precise = makeTetra();
  precise.positions[1] = Vec3(1.0 / 3.0, 1e-12, -123456.789012345);
  options.doublePositions = true;
  options.normals = false;
  for (bool binary : {true, false}) {
    options.binary = binary;
    auto exact = readPly(encodePly(precise, options), "double.ply");
    ASSERT_TRUE(exact) << exact.error().message();
    EXPECT_EQ(exact->positions, precise.positions);
  }
}

TEST(RoundTrip, PlyOptionsDropAttributes) {
  PlyWriteOptions options;
  options.normals = false;
  options.colours = false;
  options.uvs = false;
  auto read = readPly(encodePly(makeAttributedTetra(), options), "plain.ply");
  ASSERT_TRUE(read) << read.error().message();
  EXPECT_FALSE(read->hasNormals());
  EXPECT_FALSE(read->hasColours());
  EXPECT_FALSE(read->hasUvs());
}

TEST(RoundTrip, ObjKeepsGroupsNormalsUvsExactly) {
  const Mesh mesh = makeAttributedTetra();
  const auto dir = testing::makeTempDir("meshio");
  const auto path = dir / "tetra.obj";
  ASSERT_TRUE(writeObj(path, mesh));
  auto read = readMesh(path);
  ASSERT_TRUE(read) << read.error().message();
  EXPECT_EQ(read->positions, mesh.positions);
  EXPECT_EQ(read->triangles, mesh.triangles);
  EXPECT_EQ(read->normals, mesh.normals);
  EXPECT_EQ(read->uvs, mesh.uvs);
  EXPECT_EQ(read->colours, mesh.colours);
  EXPECT_EQ(read->groupNames, mesh.groupNames);
  EXPECT_EQ(read->triangleGroup, mesh.triangleGroup);
}

TEST(RoundTrip, ObjPlainMesh) {
  auto read = readObj(encodeObj(makeTetra()), "plain.obj");
  ASSERT_TRUE(read) << read.error().message();
  EXPECT_EQ(read->positions, makeTetra().positions);
  EXPECT_FALSE(read->hasGroups());
  EXPECT_FALSE(read->hasNormals());
}

TEST(Writers, RefuseEmptyMesh) {
  const auto dir = testing::makeTempDir("meshio");
  EXPECT_FALSE(writePly(dir / "e.ply", Mesh{}));
  EXPECT_FALSE(writeObj(dir / "e.obj", Mesh{}));
}

TEST(ReadMesh, MissingFileAndUnknownExtension) {
  auto missing = readMesh("/nonexistent/dir/scan.ply");
  ASSERT_FALSE(missing);
  auto unknown = readMesh("scan.xyz");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code(), ErrorCode::kInvalidArgument);
}

// ---------------------------------------------------------------- fuzz regressions

// Inputs the fuzzers once crashed or hung on; each must now return an error or a mesh, nothing else.
TEST(FuzzRegression, SeedCorpusAndCrashersDoNotCrash) {
  const auto root = testing::repoTestData() / "fuzz";
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec)) GTEST_SKIP() << "no fuzz corpus";
  MeshReadLimits limits;
  limits.maxVertices = 1'000'000;
  limits.maxTriangles = 2'000'000;
  std::size_t files = 0;
  for (const auto& [dirName, format] :
       {std::pair{"obj", MeshFormat::kObj}, std::pair{"ply", MeshFormat::kPly},
        std::pair{"stl", MeshFormat::kStl}, std::pair{"vrml", MeshFormat::kVrml},
        std::pair{"x3d", MeshFormat::kX3d}}) {
    const auto dir = root / dirName;
    if (!std::filesystem::is_directory(dir, ec)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      auto data = readFile(entry.path());
      ASSERT_TRUE(data) << data.error().message();
      auto mesh = readMeshFromMemory(*data, format, entry.path().filename().string(), limits);
      if (!mesh) {
        EXPECT_THAT(mesh.error().message(), HasSubstr(entry.path().filename().string()));
      }
      ++files;
    }
  }
  EXPECT_GT(files, 0u);
}

// ---------------------------------------------------------------- real data

TEST(RealData, MakehumanBaseBodyOnly) {
  STATION_REQUIRE_SHARED(path, "bodies/makehuman/base_body_only.obj");
  auto mesh = readMesh(path);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertexCount(), 13380u);
  EXPECT_EQ(mesh->triangleCount(), 26756u);
  const auto box = boundingBox(*mesh);
  EXPECT_NEAR(box.sizes().y(), 16.7, 0.3);  // MakeHuman units are decimetres
  EXPECT_TRUE(mesh->hasUvs());
}

TEST(RealData, MakehumanBaseWithGroups) {
  STATION_REQUIRE_SHARED(path, "bodies/makehuman/base.obj");
  auto mesh = readMesh(path);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_EQ(mesh->vertexCount(), 19158u);
  ASSERT_TRUE(mesh->hasGroups());
  EXPECT_GT(mesh->groupNames.size(), 10u);
  EXPECT_NE(std::find(mesh->groupNames.begin(), mesh->groupNames.end(), "body"), mesh->groupNames.end());
}

// Web3D H-Anim examples: each must read and be about the size of a person (metres).
class HanimX3d : public ::testing::TestWithParam<const char*> {};

TEST_P(HanimX3d, ReadsWithPlausibleHumanSize) {
  STATION_REQUIRE_SHARED(path, std::string("hanim/") + GetParam());
  auto mesh = readMesh(path);
  ASSERT_TRUE(mesh) << mesh.error().message();
  EXPECT_GT(mesh->triangleCount(), 300u);
  const auto box = boundingBox(*mesh);
  EXPECT_GT(box.sizes().y(), 1.2) << GetParam();
  EXPECT_LT(box.sizes().y(), 2.2) << GetParam();
  EXPECT_LT(box.sizes().x(), 2.0) << GetParam();
  EXPECT_GT(box.min().y(), -0.3) << GetParam();
  EXPECT_LT(box.min().y(), 0.3) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Web3d, HanimX3d,
                         ::testing::Values("JinLOA4.x3d", "Jin_LOA4-V2SingleMesh.x3d", "JoeHAnimKick1a.x3d"));

}  // namespace
}  // namespace station
