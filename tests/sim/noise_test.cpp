// Seeded degradation: each effect on a synthetic render, and bit-identical frames for a seed.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/noise.h"

namespace station::sim {
namespace {

// A synthetic render: a plane at `depth` over the left `coverage` of the image, facing the camera.
DepthRender planeRender(int w, int h, float depth, double coverage = 1.0, float cosine = 1.0f) {
  DepthRender r;
  r.depthMetres = Image<float>(w, h, 1, 0.0f);
  r.rangeMetres = Image<float>(w, h, 1, 0.0f);
  r.triangle = Image<std::uint32_t>(w, h, 1, Hit::kNoHit);
  r.cosIncidence = Image<float>(w, h, 1, 0.0f);
  r.barycentric = Image<float>(w, h, 2, 0.0f);
  r.backFace = Image<std::uint8_t>(w, h, 1, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < static_cast<int>(coverage * w); ++x) {
      r.depthMetres.at(x, y) = depth;
      r.rangeMetres.at(x, y) = depth;
      r.triangle.at(x, y) = 0;
      r.cosIncidence.at(x, y) = cosine;
      ++r.hitCount;
    }
  }
  return r;
}

SurfaceInfo plainSurface(int w, int h, std::uint8_t luminance = 200, std::uint8_t hair = 0) {
  return {Image<std::uint8_t>(w, h, 1, hair), Image<std::uint8_t>(w, h, 1, luminance)};
}

double stddevMm(const DepthImage& d, double meanMm) {
  double sum = 0;
  std::size_t n = 0;
  for (std::uint16_t v : d.pixels()) {
    if (!v) continue;
    sum += (v - meanMm) * (v - meanMm);
    ++n;
  }
  return n ? std::sqrt(sum / n) : 0;
}

TEST(NoisePresets, AllNamedPresetsExistAndValidate) {
  for (const char* name : {"ideal", "structured-light", "tof", "harsh"}) {
    auto p = noisePreset(name);
    ASSERT_TRUE(p) << name;
    EXPECT_TRUE(validateNoise(*p)) << name;
  }
  auto bad = noisePreset("lidar");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("sim.noise.preset"), std::string::npos);
  EXPECT_NE(bad.error().message().find("lidar"), std::string::npos);
}

TEST(Degrade, IdealIsQuantisedToMillimetresAndRangeGated) {
  const DepthRender r = planeRender(20, 10, 1.23449f, 0.5);
  const NoiseOptions ideal = *noisePreset("ideal");
  DegradedFrame f = degrade(r, plainSurface(20, 10), ideal, 0.4, 3.0, 1);
  EXPECT_EQ(f.depth.at(0, 0), 1234);
  EXPECT_EQ(f.depth.at(15, 0), 0);
  EXPECT_EQ(f.depth, f.ideal);
  for (std::uint8_t m : f.holeMask.pixels())
    EXPECT_EQ(m, 0);
  DegradedFrame gated = degrade(r, plainSurface(20, 10), ideal, 0.4, 1.0, 1);
  EXPECT_EQ(gated.depth.at(0, 0), 0);
  EXPECT_EQ(gated.ideal.at(0, 0), 0);
}

TEST(Degrade, AxialNoiseGrowsWithTheSquareOfDepth) {
  NoiseOptions o;
  o.axialSigmaPerMetre2 = 0.004;
  const DegradedFrame near = degrade(planeRender(200, 100, 1.0f), plainSurface(200, 100), o, 0.1, 10, 3);
  const DegradedFrame far = degrade(planeRender(200, 100, 2.0f), plainSurface(200, 100), o, 0.1, 10, 3);
  const double sNear = stddevMm(near.depth, 1000);
  const double sFar = stddevMm(far.depth, 2000);
  EXPECT_NEAR(sNear, 4.0, 0.4);
  EXPECT_NEAR(sFar, 16.0, 1.2);
}

TEST(Degrade, SameSeedSameFrameOtherSeedOtherFrame) {
  const DepthRender r = planeRender(64, 48, 1.5f, 0.6);
  const NoiseOptions o = *noisePreset("harsh");
  const DegradedFrame a = degrade(r, plainSurface(64, 48), o, 0.4, 3.0, frameSeed(7, 2, 0));
  const DegradedFrame b = degrade(r, plainSurface(64, 48), o, 0.4, 3.0, frameSeed(7, 2, 0));
  const DegradedFrame c = degrade(r, plainSurface(64, 48), o, 0.4, 3.0, frameSeed(7, 2, 1));
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.holeMask, b.holeMask);
  EXPECT_NE(a.depth, c.depth);
  EXPECT_NE(frameSeed(7, 2, 0), frameSeed(7, 3, 0));
  EXPECT_NE(frameSeed(7, 2, 0), frameSeed(8, 2, 0));
}

TEST(Degrade, GrazingIncidenceDropsOut) {
  NoiseOptions o;
  o.grazingStartDeg = 60;
  o.grazingFullDeg = 75;
  // 80 degrees from the normal: all gone; 30 degrees: all kept.
  const DegradedFrame grazing =
      degrade(planeRender(40, 30, 1.0f, 1.0, static_cast<float>(std::cos(80 * M_PI / 180))),
              plainSurface(40, 30), o, 0.1, 5, 1);
  const DegradedFrame facing =
      degrade(planeRender(40, 30, 1.0f, 1.0, static_cast<float>(std::cos(30 * M_PI / 180))),
              plainSurface(40, 30), o, 0.1, 5, 1);
  std::size_t lost = 0, kept = 0;
  for (std::uint16_t v : grazing.depth.pixels())
    lost += v == 0;
  for (std::uint16_t v : facing.depth.pixels())
    kept += v != 0;
  EXPECT_EQ(lost, 40u * 30u);
  EXPECT_EQ(kept, 40u * 30u);
  for (std::uint8_t m : grazing.holeMask.pixels())
    EXPECT_EQ(m, 255);
}

TEST(Degrade, HairAndDarkSurfacesDropOut) {
  NoiseOptions o;
  o.hairDropout = 1.0;
  o.darkDropout = 0.5;
  o.darkLuminance = 50;
  const DepthRender r = planeRender(100, 100, 1.0f);
  const DegradedFrame hair = degrade(r, plainSurface(100, 100, 200, 1), o, 0.1, 5, 1);
  const DegradedFrame dark = degrade(r, plainSurface(100, 100, 20, 0), o, 0.1, 5, 1);
  const DegradedFrame light = degrade(r, plainSurface(100, 100, 200, 0), o, 0.1, 5, 1);
  auto valid = [](const DegradedFrame& f) {
    std::size_t n = 0;
    for (std::uint16_t v : f.depth.pixels())
      n += v != 0;
    return n;
  };
  EXPECT_EQ(valid(hair), 0u);
  EXPECT_NEAR(static_cast<double>(valid(dark)), 5000.0, 300.0);
  EXPECT_EQ(valid(light), 10000u);
}

TEST(Degrade, BlobsMakeHoles) {
  NoiseOptions o;
  o.blobsPerFrame = 5;
  o.blobRadiusMinPx = 5;
  o.blobRadiusMaxPx = 5;
  const DegradedFrame f = degrade(planeRender(200, 200, 1.0f), plainSurface(200, 200), o, 0.1, 5, 11);
  std::size_t holes = 0;
  for (std::uint8_t m : f.holeMask.pixels())
    holes += m != 0;
  EXPECT_GT(holes, 60u);  // at least one blob of ~78 px (Poisson mean 5: P(0 blobs) < 1%)
  EXPECT_LT(holes, 20u * 80u);
}

TEST(Degrade, FlyingPixelsAppearOnlyAtDepthEdges) {
  NoiseOptions o;
  o.flyingPixelProbability = 1.0;
  o.edgeJumpMetres = 0.05;
  o.flyingMaxMetres = 0.2;
  const DepthRender r = planeRender(40, 20, 1.0f, 0.5);  // edge between x = 19 and 20
  const DegradedFrame f = degrade(r, plainSurface(40, 20), o, 0.1, 5, 5);
  int interiorChanged = 0, edgeChanged = 0;
  for (int y = 1; y < 19; ++y) {
    for (int x = 0; x < 40; ++x) {
      const bool changed = f.depth.at(x, y) != f.ideal.at(x, y);
      if (x == 19 || x == 20)
        edgeChanged += changed;
      else if (x < 18 || x > 21)
        interiorChanged += changed;
    }
  }
  EXPECT_EQ(interiorChanged, 0);
  EXPECT_GT(edgeChanged, 10);
}

TEST(Degrade, LateralJitterMovesTheEdge) {
  NoiseOptions o;
  o.lateralJitterPx = 1.0;
  const DepthRender r = planeRender(100, 50, 1.0f, 0.5);
  const DegradedFrame f = degrade(r, plainSurface(100, 50), o, 0.1, 5, 5);
  int moved = 0;
  for (int y = 0; y < 50; ++y) {
    for (int x = 45; x < 55; ++x)
      moved += (f.depth.at(x, y) != 0) != (f.ideal.at(x, y) != 0);
  }
  EXPECT_GT(moved, 20);
  EXPECT_EQ(f.depth.at(10, 10), 1000);  // far from the edge nothing changes
}

TEST(NoiseValidation, NamesTheKey) {
  NoiseOptions o;
  o.hairDropout = 1.5;
  Status s = validateNoise(o);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message().find("sim.noise."), std::string::npos);
}

}  // namespace
}  // namespace station::sim
