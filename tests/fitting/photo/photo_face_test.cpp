// The head fit of photo-cloning (head_fit.h) on the simulated booth's built-in visitor: it turns no
// triangle over, warns about nothing and brings the head nearer the truth than the rough fit's head; bad
// input (face views missing, empty or unusable) keeps the stage working. Plus the smooth field it uses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "fitting/hanim/hanim.h"
#include "fitting/photo/head_fit.h"
#include "fitting/photo/photo_clone.h"
#include "fitting/photo/smooth_field.h"
#include "sim/booth.h"
#include "tests/fitting/photo/booth_views.h"

namespace station::photo {
namespace {

std::shared_ptr<sim::SimBooth> faceBooth() {
  static std::shared_ptr<sim::SimBooth> b = [] {
    sim::SimOptions o;
    o.body.source = sim::BodySource::kBuiltin;
    o.rig.preset = sim::RigPreset::kNone;
    o.rig.extraHeads.push_back(sim::makeHead("probe", {0, 1, 2}, {0, 1, 0}, 64, 48, 58, 0.4, 3.0));
    auto r = sim::SimBooth::create(o);
    return r ? *r : nullptr;
  }();
  return b;
}

PhotoOptions noTexture(bool fitFace) {
  PhotoOptions o;
  o.texture = false;
  o.fitFace = fitFace;
  return o;
}

// Mean distance of the skull segment's vertices to the true surface, metres.
double headToTruth(const Mesh& mesh) {
  const body::GenericBody& g = body::buildGenericBody();
  std::vector<Eigen::Vector3f> pts;
  for (std::uint32_t v : g.segments[*hanim::segmentIndex("skull")].vertices)
    pts.push_back(mesh.positions[v].cast<float>());
  std::vector<ClosestPoint> cps(pts.size());
  faceBooth()->caster().closestPoints(pts, 1.0f, cps);
  double sum = 0;
  for (const ClosestPoint& c : cps)
    sum += c.found() ? c.distance : 1.0;
  return sum / static_cast<double>(cps.size());
}

double viewIoU(const Mesh& mesh, const PhotoCloneResult& r, const std::vector<PhotoView>& views,
               const std::string& view) {
  for (const ViewSilhouette& s : r.silhouettes)
    for (const PhotoView& v : views)
      if (s.view == view && canonicalViewName(v.name) == view)
        return maskIoU(meshSilhouette(mesh, v.camera), s.mask);
  return 0.0;
}

bool warnsAboutTheHead(const PhotoCloneResult& r) {
  for (const std::string& w : r.warnings)
    if (w.find("head fit") != std::string::npos) return true;
  return false;
}

// Measured on this booth: skull to truth 8.4 -> 4.7 mm, face_side IoU 0.813 -> 0.898, face_front IoU
// 0.858 -> 0.916; no triangle turned, every pass kept whole.
TEST(PhotoFace, HeadFitImprovesTheHeadAndTurnsNothing) {
  ASSERT_TRUE(faceBooth());
  const auto views = testing::viewsOf(*faceBooth());
  const body::GenericBody& g = body::buildGenericBody();
  auto without = photoClone(g, views, noTexture(false));
  auto with = photoClone(g, views, noTexture(true));
  ASSERT_TRUE(without) << without.error().message();
  ASSERT_TRUE(with) << with.error().message();
  auto m0 = avatar::captureMesh(g, without->body);
  auto m1 = avatar::captureMesh(g, with->body);
  ASSERT_TRUE(m0 && m1);
  const std::vector<std::uint8_t> turned = turnedTriangles(g.skin.triangles, m0->positions, m1->positions);
  EXPECT_EQ(std::count(turned.begin(), turned.end(), 1), 0);
  for (std::size_t t = 0; t < turned.size(); ++t)
    if (turned[t]) std::printf("turned %zu segment %d\n", t, g.triangleSegment[t]);
  EXPECT_FALSE(warnsAboutTheHead(*with));
  const double d0 = headToTruth(*m0), d1 = headToTruth(*m1);
  const double s0 = viewIoU(*m0, *without, views, "face_side"), s1 = viewIoU(*m1, *with, views, "face_side");
  const double f0 = viewIoU(*m0, *without, views, "face_front"),
               f1 = viewIoU(*m1, *with, views, "face_front");
  std::printf("skull to truth %.1f -> %.1f mm, face_side IoU %.3f -> %.3f, face_front IoU %.3f -> %.3f\n",
              1000 * d0, 1000 * d1, s0, s1, f0, f1);
  EXPECT_LT(d1, 0.75 * d0);
  EXPECT_GT(s1, s0 + 0.04);
  EXPECT_GT(f1, f0 + 0.01);
  // The neck stays joined: the c4 base ring (shared with the trunk) did not move.
  for (std::uint32_t v : g.segments[*hanim::segmentIndex("c4")].contours.front())
    EXPECT_LT((m1->positions[v] - m0->positions[v]).norm(), 1e-9);
}

// An operator's face_side point drives the head fit: the nose tip placed 20 px (7.5 mm) farther forward
// brings the avatar's nose forward.
TEST(PhotoFace, OperatorProfilePointDrivesTheFit) {
  ASSERT_TRUE(faceBooth());
  const auto views = testing::viewsOf(*faceBooth());
  const body::GenericBody& g = body::buildGenericBody();
  auto auto0 = photoClone(g, views, noTexture(true));
  ASSERT_TRUE(auto0) << auto0.error().message();
  const ViewFeatures* side = auto0->features.find("face_side");
  ASSERT_NE(side, nullptr);
  const FeaturePoint* nose = side->find("nose_tip");
  ASSERT_NE(nose, nullptr);
  Features edited;
  FeaturePoint moved = *nose;
  moved.pixel.x() -= 20;  // the face_side camera stands at the visitor's left: forward (+z) is image left
  moved.source = FeatureSource::kOperator;
  edited.view("face_side").set(moved);
  auto op = photoClone(g, views, noTexture(true), &edited);
  ASSERT_TRUE(op) << op.error().message();
  const FeaturePoint* kept = op->features.find("face_side")->find("nose_tip");
  ASSERT_NE(kept, nullptr);
  EXPECT_EQ(kept->source, FeatureSource::kOperator);
  auto front = [&](const PhotoCloneResult& r) {
    auto m = avatar::captureMesh(g, r.body);
    double z = -1e9;
    for (std::uint32_t v : g.segments[*hanim::segmentIndex("skull")].vertices)
      z = std::max(z, m->positions[v].z());
    return z;
  };
  const double z0 = front(*auto0), z1 = front(*op);
  std::printf("nose tip z %.1f -> %.1f mm\n", 1000 * z0, 1000 * z1);
  EXPECT_GT(z1, z0 + 0.004);  // measured +8.5 mm
}

TEST(PhotoFace, MissingOrEmptyFaceViewsKeepTheStageWorking) {
  ASSERT_TRUE(faceBooth());
  const body::GenericBody& g = body::buildGenericBody();
  // No face views: the head is fitted to the body views.
  std::vector<PhotoView> bodyOnly;
  for (PhotoView& v : testing::viewsOf(*faceBooth()))
    if (v.name.rfind("face_", 0) != 0) bodyOnly.push_back(std::move(v));
  auto r = photoClone(g, bodyOnly, noTexture(true));
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_FALSE(warnsAboutTheHead(*r));
  // Face photos showing the empty booth: a warning naming the view, no crash, the stage succeeds.
  auto views = testing::viewsOf(*faceBooth());
  for (PhotoView& v : views)
    if (v.name == "face_side") v.image = v.plate;
  auto e = photoClone(g, views, noTexture(true));
  ASSERT_TRUE(e) << e.error().message();
  bool named = false;
  for (const std::string& w : e->warnings)
    named = named || w.find("face_side") != std::string::npos;
  EXPECT_TRUE(named);
  // fitHead itself with no usable view (null or empty masks) leaves the shape alone.
  std::vector<Vec3> capture = g.skin.positions;
  const ImageGray8 empty;
  const HeadFitReport none =
      fitHead(g, HeadViews{HeadView{}, HeadView{nullptr, &empty}, {}, {}}, 1.5, HeadFitOptions{}, capture);
  EXPECT_FALSE(none.applied);
  EXPECT_EQ(capture, g.skin.positions);
}

TEST(PhotoFace, SmoothFieldReproducesAffineAndInterpolates) {
  const std::vector<Vec3> c = {{0, 0, 0},   {0.1, 0, 0},        {0, 0.1, 0},
                               {0, 0, 0.1}, {0.05, 0.07, 0.02}, {0.2, 0.1, 0.1}};
  auto affine = [](const Vec3& p) { return 0.01 + 0.3 * p.x() - 0.2 * p.y() + 0.1 * p.z(); };
  std::vector<double> values, zero(c.size(), 0.0);
  for (const Vec3& p : c)
    values.push_back(affine(p));
  auto f = SmoothField::fit(c, values, zero);
  ASSERT_TRUE(f) << f.error().message();
  for (const Vec3& p : {Vec3(0.3, -0.1, 0.05), Vec3(-0.2, 0.4, 0.3)})
    EXPECT_NEAR((*f)(p), affine(p), 1e-9);
  values[4] += 0.01;  // a bump: matched exactly at its centre, smaller away from it
  auto g = SmoothField::fit(c, values, zero);
  ASSERT_TRUE(g);
  EXPECT_NEAR((*g)(c[4]), values[4], 1e-9);
  EXPECT_LT(std::abs((*g)(Vec3(0.05, 0.07, 0.08)) - affine(Vec3(0.05, 0.07, 0.08))), 0.01);
  EXPECT_FALSE(SmoothField::fit(c, std::vector<double>(2, 0.0), zero));
}

}  // namespace
}  // namespace station::photo
