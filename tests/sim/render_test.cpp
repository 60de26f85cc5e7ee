// Renderer: depth along the camera axis, triangle ids, incidence, shading, previews, false colour.
#include <gtest/gtest.h>

#include <cmath>

#include "core/render/render.h"

namespace station {
namespace {

// An axis-aligned square in the plane z = zPlane, facing +Z, with red/green/blue/white corners.
Mesh square(double halfSize, double zPlane) {
  Mesh m;
  m.positions = {Vec3(-halfSize, -halfSize, zPlane), Vec3(halfSize, -halfSize, zPlane),
                 Vec3(halfSize, halfSize, zPlane), Vec3(-halfSize, halfSize, zPlane)};
  m.triangles = {Tri(0, 1, 2), Tri(0, 2, 3)};
  m.colours = {Rgb8(255, 0, 0), Rgb8(0, 255, 0), Rgb8(0, 0, 255), Rgb8(255, 255, 255)};
  return m;
}

CameraModel cameraAt(double z, int w = 64, int h = 48) {
  CameraModel c = CameraModel::fromFov(w, h, 60.0);
  c.lookAt(Eigen::Vector3d(0, 0, z), Eigen::Vector3d::Zero());
  return c;
}

TEST(RenderDepth, DepthIsAlongTheCameraAxisNotTheRay) {
  const Mesh m = square(5.0, 0.0);
  auto caster = RayCaster::build(m);
  ASSERT_TRUE(caster) << caster.error().toString();
  const CameraModel c = cameraAt(2.0);
  auto r = renderDepth(m, *caster, c);
  ASSERT_TRUE(r) << r.error().toString();
  EXPECT_EQ(r->hitCount, static_cast<std::size_t>(64 * 48));
  // A plane perpendicular to the axis has the same depth everywhere; the ray length grows off-centre.
  EXPECT_NEAR(r->depthMetres.at(0, 0), 2.0, 1e-5);
  EXPECT_NEAR(r->depthMetres.at(32, 24), 2.0, 1e-5);
  EXPECT_GT(r->rangeMetres.at(0, 0), 2.1);
  EXPECT_NEAR(r->cosIncidence.at(32, 24), 1.0, 1e-3);
  EXPECT_LT(r->cosIncidence.at(0, 0), 0.9);
  EXPECT_NE(r->triangle.at(0, 0), Hit::kNoHit);
  EXPECT_EQ(r->backFace.at(10, 10), 0);
}

TEST(RenderDepth, RangeLimitsCutHits) {
  const Mesh m = square(5.0, 0.0);
  auto caster = RayCaster::build(m);
  ASSERT_TRUE(caster);
  DepthRenderOptions o;
  o.maxRangeMetres = 1.5;
  auto r = renderDepth(m, *caster, cameraAt(2.0), o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->hitCount, 0u);
  o.maxRangeMetres = 0.5;
  o.minRangeMetres = 1.0;
  EXPECT_FALSE(renderDepth(m, *caster, cameraAt(2.0), o));
}

TEST(RenderDepth, RejectsACasterOfAnotherMesh) {
  const Mesh m = square(1.0, 0.0);
  Mesh other = m;
  other.triangles.pop_back();
  auto caster = RayCaster::build(other);
  ASSERT_TRUE(caster);
  EXPECT_FALSE(renderDepth(m, *caster, cameraAt(2.0)));
}

TEST(RenderRgb, InterpolatesVertexColoursAndUsesBackdrop) {
  const Mesh m = square(0.5, 0.0);
  auto caster = RayCaster::build(m);
  ASSERT_TRUE(caster);
  RenderOptions o;
  o.ambient = 1.0;
  o.diffuse = 0.0;
  o.headlight = false;
  o.backdrop = Rgb8(10, 20, 30);
  auto img = renderRgb(m, *caster, cameraAt(2.0, 200, 200), o);
  ASSERT_TRUE(img) << img.error().toString();
  ASSERT_EQ(img->channels(), 3);
  // Corner pixels miss the square: backdrop.
  EXPECT_EQ(img->at(0, 0, 0), 10);
  EXPECT_EQ(img->at(0, 0, 2), 30);
  // Near the bottom-left corner of the square (world -x, -y -> image left, bottom) it is red.
  // The camera looks down -Z from +Z, so world +X is image right and world +Y image up.
  int x = 0, y = 0;
  for (int i = 0; i < 200; ++i) {
    if (img->at(i, 100, 0) != 10) {
      x = i;
      break;
    }
  }
  ASSERT_GT(x, 0);
  for (int j = 199; j >= 0; --j) {
    if (img->at(100, j, 0) != 10 || img->at(100, j, 1) != 20) {
      y = j;
      break;
    }
  }
  EXPECT_GT(img->at(x + 1, y - 1, 0), 200);  // red corner: R high
  EXPECT_LT(img->at(x + 1, y - 1, 1), 60);   // G low
}

TEST(RenderRgb, LambertDarkensTiltedLight) {
  const Mesh m = square(5.0, 0.0);
  auto caster = RayCaster::build(m);
  ASSERT_TRUE(caster);
  Mesh grey = m;
  grey.colours.assign(4, Rgb8(200, 200, 200));
  RenderOptions o;
  o.headlight = false;
  o.ambient = 0.2;
  o.diffuse = 0.8;
  o.lightDirection = Eigen::Vector3d(0, 0, 1);
  auto frontLit = renderRgb(grey, *caster, cameraAt(2.0), o);
  o.lightDirection = Eigen::Vector3d(1, 0, 1);
  auto obliqueLit = renderRgb(grey, *caster, cameraAt(2.0), o);
  ASSERT_TRUE(frontLit && obliqueLit);
  EXPECT_EQ(frontLit->at(32, 24, 0), 200);
  EXPECT_NEAR(obliqueLit->at(32, 24, 0), std::lround(200 * (0.2 + 0.8 * std::sqrt(0.5))), 1);
}

TEST(RenderRgb, BackgroundPlateMustMatchCamera) {
  const Mesh m = square(0.5, 0.0);
  auto caster = RayCaster::build(m);
  ASSERT_TRUE(caster);
  Image<std::uint8_t> plate(10, 10, 3, 7);
  RenderOptions o;
  o.backgroundPlate = &plate;
  EXPECT_FALSE(renderRgb(m, *caster, cameraAt(2.0), o));
  Image<std::uint8_t> good(64, 48, 3, 7);
  o.backgroundPlate = &good;
  auto img = renderRgb(m, *caster, cameraAt(2.0), o);
  ASSERT_TRUE(img);
  EXPECT_EQ(img->at(0, 0, 1), 7);
}

TEST(RenderRgb, SameImageForAnyCall) {
  const Mesh m = square(0.5, 0.0);
  auto caster = RayCaster::build(m);
  ASSERT_TRUE(caster);
  auto a = renderRgb(m, *caster, cameraAt(2.0, 320, 240));
  auto b = renderRgb(m, *caster, cameraAt(2.0, 320, 240));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(*a, *b);
}

TEST(RenderPreview, StripHasOneTilePerViewAndShowsTheMesh) {
  const Mesh m = square(0.5, 0.0);
  auto caster = RayCaster::build(m);
  ASSERT_TRUE(caster);
  PreviewOptions o;
  o.tileWidth = 80;
  o.tileHeight = 100;
  o.viewAnglesDeg = {0, 45, 180};
  auto strip = renderPreview(m, *caster, o);
  ASSERT_TRUE(strip) << strip.error().toString();
  EXPECT_EQ(strip->width(), 240);
  EXPECT_EQ(strip->height(), 100);
  // The centre of each tile sees the square (not the backdrop).
  for (int t = 0; t < 3; ++t) {
    const int x = 80 * t + 40;
    const bool backdrop =
        strip->at(x, 50, 0) == 235 && strip->at(x, 50, 1) == 235 && strip->at(x, 50, 2) == 235;
    EXPECT_FALSE(backdrop) << "tile " << t;
  }
  o.viewAnglesDeg.clear();
  EXPECT_FALSE(renderPreview(m, *caster, o));
}

TEST(DepthFalseColour, NearIsRedFarIsBlueEmptyIsBlack) {
  DepthImage d(3, 1, 1, 0);
  d.at(0, 0) = 1000;
  d.at(1, 0) = 2000;
  auto img = depthFalseColour(d);
  EXPECT_EQ(img.at(0, 0, 0), 255);
  EXPECT_EQ(img.at(0, 0, 2), 0);
  EXPECT_EQ(img.at(1, 0, 2), 255);
  EXPECT_EQ(img.at(1, 0, 0), 0);
  EXPECT_EQ(img.at(2, 0, 0), 0);
  EXPECT_EQ(img.at(2, 0, 1), 0);
}

}  // namespace
}  // namespace station
