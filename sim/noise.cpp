#include "sim/noise.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace station::sim {
namespace {

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Uniform [0, 1) from the engine's bits, independent of the standard library's distribution code.
double uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Standard normal by Box-Muller on our own uniforms, so frames are the same with any standard library.
double gaussian(std::mt19937_64& rng) {
  const double u1 = std::max(uniform(rng), 1e-300);
  const double u2 = uniform(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

int poisson(std::mt19937_64& rng, double mean) {
  if (mean <= 0) return 0;
  const double limit = std::exp(-mean);
  int k = 0;
  double p = uniform(rng);
  while (p > limit && k < 1000) {
    ++k;
    p *= uniform(rng);
  }
  return k;
}

std::uint16_t toMillimetres(double metres, double step) {
  const double q = std::round(metres / step) * step;
  return static_cast<std::uint16_t>(std::clamp(std::lround(q * 1000.0), 0L, 65535L));
}

}  // namespace

Result<NoiseOptions> noisePreset(const std::string& name) {
  NoiseOptions o;
  if (name == "ideal") return o;
  if (name == "structured-light") {
    // Kinect-v1-like: sigma 0.5 mm + 2.5 mm/m^2 (about 4.7 mm at 1.3 m), loses black hair and grazing
    // surfaces.
    o.axialSigmaBaseMetres = 0.0005;
    o.axialSigmaPerMetre2 = 0.0025;
    o.lateralJitterPx = 0.35;
    o.grazingStartDeg = 62;
    o.grazingFullDeg = 78;
    o.blobsPerFrame = 1.5;
    o.blobRadiusMinPx = 3;
    o.blobRadiusMaxPx = 10;
    o.hairDropout = 0.9;
    o.darkDropout = 0.4;
    o.darkLuminance = 45;
    o.flyingPixelProbability = 0.15;
    o.edgeJumpMetres = 0.05;
    o.flyingMaxMetres = 0.15;
    return o;
  }
  if (name == "tof") {
    // Kinect-v2-like time of flight: flatter noise curve, strong flying pixels at edges, weaker on dark hair.
    o.axialSigmaBaseMetres = 0.001;
    o.axialSigmaPerMetre2 = 0.0008;
    o.lateralJitterPx = 0.1;
    o.grazingStartDeg = 70;
    o.grazingFullDeg = 84;
    o.blobsPerFrame = 0.5;
    o.blobRadiusMinPx = 2;
    o.blobRadiusMaxPx = 6;
    o.hairDropout = 0.6;
    o.darkDropout = 0.3;
    o.darkLuminance = 40;
    o.flyingPixelProbability = 0.6;
    o.edgeJumpMetres = 0.03;
    o.flyingMaxMetres = 0.3;
    return o;
  }
  if (name == "harsh") {
    // Worst case for fusion and fitting tests: everything at once, stronger.
    o.axialSigmaBaseMetres = 0.002;
    o.axialSigmaPerMetre2 = 0.005;
    o.lateralJitterPx = 0.8;
    o.grazingStartDeg = 55;
    o.grazingFullDeg = 70;
    o.blobsPerFrame = 4;
    o.blobRadiusMinPx = 4;
    o.blobRadiusMaxPx = 18;
    o.hairDropout = 0.98;
    o.darkDropout = 0.75;
    o.darkLuminance = 60;
    o.flyingPixelProbability = 0.5;
    o.edgeJumpMetres = 0.04;
    o.flyingMaxMetres = 0.3;
    return o;
  }
  return Error(ErrorCode::kInvalidArgument, "sim.noise.preset: unknown preset '" + name +
                                                "'; allowed: ideal, structured-light, tof, harsh");
}

Status validateNoise(const NoiseOptions& o) {
  auto bad = [](const std::string& key, const std::string& why) {
    return Error(ErrorCode::kInvalidArgument, "sim.noise." + key + ": " + why);
  };
  if (!(o.axialSigmaBaseMetres >= 0) || !(o.axialSigmaPerMetre2 >= 0))
    return bad("axial_sigma_*", "must be >= 0");
  if (!(o.lateralJitterPx >= 0 && o.lateralJitterPx <= 10))
    return bad("lateral_jitter_px", "must be in [0, 10]");
  if (!(o.quantizationMetres >= 0.001 && o.quantizationMetres <= 0.1)) {
    return bad("quantization_m", "must be in [0.001, 0.1] (frames are whole millimetres)");
  }
  if (!(o.grazingStartDeg >= 0 && o.grazingFullDeg >= o.grazingStartDeg && o.grazingFullDeg <= 90)) {
    return bad("grazing_*_deg", "need 0 <= start <= full <= 90");
  }
  if (!(o.blobsPerFrame >= 0 && o.blobRadiusMinPx >= 0 && o.blobRadiusMaxPx >= o.blobRadiusMinPx)) {
    return bad("blob_*", "need blobs >= 0 and 0 <= radius min <= max");
  }
  for (double p : {o.hairDropout, o.darkDropout, o.flyingPixelProbability}) {
    if (!(p >= 0 && p <= 1)) return bad("*_dropout / flying_pixels", "probabilities must be in [0, 1]");
  }
  return ok();
}

std::uint64_t frameSeed(std::uint64_t seed, std::uint64_t device, std::uint64_t frame) {
  return splitmix(splitmix(splitmix(seed) ^ device) ^ (frame * 0x2545F4914F6CDD1Dull));
}

DegradedFrame degrade(const DepthRender& render, const SurfaceInfo& surface, const NoiseOptions& o,
                      double minRange, double maxRange, std::uint64_t seed) {
  const int w = render.depthMetres.width();
  const int h = render.depthMetres.height();
  std::mt19937_64 rng(seed);
  DegradedFrame out;
  out.ideal = DepthImage(w, h, 1, 0);
  out.depth = DepthImage(w, h, 1, 0);
  out.holeMask = Image<std::uint8_t>(w, h, 1, 0);
  auto inRange = [&](double d) { return d > 0 && d >= minRange && d <= maxRange; };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double d = render.depthMetres.at(x, y);
      if (inRange(d)) out.ideal.at(x, y) = toMillimetres(d, 0.001);
    }
  }
  // Metres per pixel after lateral jitter, then dropout and axial noise; one pass in raster order keeps the
  // random sequence (and so the frame) fixed for a seed.
  Image<float> depth(w, h, 1, 0.0f);
  const double cosStart = std::cos(o.grazingStartDeg * std::numbers::pi / 180.0);
  const double cosFull = std::cos(o.grazingFullDeg * std::numbers::pi / 180.0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int sx = x, sy = y;
      if (o.lateralJitterPx > 0) {
        sx = std::clamp(static_cast<int>(std::lround(x + o.lateralJitterPx * gaussian(rng))), 0, w - 1);
        sy = std::clamp(static_cast<int>(std::lround(y + o.lateralJitterPx * gaussian(rng))), 0, h - 1);
      }
      const double d = render.depthMetres.at(sx, sy);
      if (!(d > 0)) continue;
      const double c = render.cosIncidence.at(sx, sy);
      if (c < cosStart) {
        // Linear ramp of the dropout probability from the start angle to the full angle.
        const double p =
            cosStart > cosFull ? std::clamp((cosStart - c) / (cosStart - cosFull), 0.0, 1.0) : 1.0;
        if (uniform(rng) < p) continue;
      }
      if (surface.hair.at(sx, sy) && uniform(rng) < o.hairDropout) continue;
      if (surface.luminance.at(sx, sy) < o.darkLuminance && uniform(rng) < o.darkDropout) continue;
      const double sigma = o.axialSigmaBaseMetres + o.axialSigmaPerMetre2 * d * d;
      depth.at(x, y) = static_cast<float>(d + sigma * gaussian(rng));
    }
  }
  if (o.flyingPixelProbability > 0) {
    // Flying pixels: at a depth edge a pixel mixes the near and far surface (or, next to nothing, lands
    // behind).
    Image<float> flown = depth;
    const int dx[4] = {1, -1, 0, 0};
    const int dy[4] = {0, 0, 1, -1};
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const float d = depth.at(x, y);
        float nearNeighbour = 0, farNeighbour = 0;
        bool emptyNeighbour = false;
        for (int k = 0; k < 4; ++k) {
          const int nx = x + dx[k], ny = y + dy[k];
          if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
          const float n = depth.at(nx, ny);
          if (n <= 0) {
            emptyNeighbour = true;
            continue;
          }
          if (d > 0 && std::abs(n - d) > o.edgeJumpMetres) farNeighbour = std::max(farNeighbour, n);
          if (d <= 0) nearNeighbour = nearNeighbour > 0 ? std::min(nearNeighbour, n) : n;
        }
        if (d > 0 && (farNeighbour > 0 || emptyNeighbour)) {
          if (uniform(rng) >= o.flyingPixelProbability) continue;
          const double f = uniform(rng);
          flown.at(x, y) = farNeighbour > std::max(d, 0.0f) ? static_cast<float>(d + f * (farNeighbour - d))
                                                            : static_cast<float>(d + f * o.flyingMaxMetres);
        } else if (d <= 0 && nearNeighbour > 0) {
          if (uniform(rng) >= 0.5 * o.flyingPixelProbability) continue;
          flown.at(x, y) = static_cast<float>(nearNeighbour + (0.2 + 0.8 * uniform(rng)) * o.flyingMaxMetres);
        }
      }
    }
    depth = std::move(flown);
  }
  const int blobs = poisson(rng, o.blobsPerFrame);
  for (int b = 0; b < blobs; ++b) {
    const double cx = uniform(rng) * w;
    const double cy = uniform(rng) * h;
    const double r = o.blobRadiusMinPx + uniform(rng) * (o.blobRadiusMaxPx - o.blobRadiusMinPx);
    for (int y = std::max(0, static_cast<int>(cy - r)); y <= std::min(h - 1, static_cast<int>(cy + r)); ++y) {
      for (int x = std::max(0, static_cast<int>(cx - r)); x <= std::min(w - 1, static_cast<int>(cx + r));
           ++x) {
        if ((x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy) <= r * r) depth.at(x, y) = 0;
      }
    }
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double d = depth.at(x, y);
      if (inRange(d)) out.depth.at(x, y) = toMillimetres(d, o.quantizationMetres);
      if (out.ideal.at(x, y) != 0 && out.depth.at(x, y) == 0) out.holeMask.at(x, y) = 255;
    }
  }
  return out;
}

}  // namespace station::sim
