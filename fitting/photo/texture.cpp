// Texture baking: rasterise every triangle's corner UVs into the atlas, colour texels from visible views.
#include "fitting/photo/texture.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "core/raycast/ray_caster.h"

namespace station::photo {
namespace {

Eigen::Vector3f sampleBilinear(const ImageRgb8& img, const Eigen::Vector2d& p) {
  const double x = std::clamp(p.x() - 0.5, 0.0, img.width() - 1.001);
  const double y = std::clamp(p.y() - 0.5, 0.0, img.height() - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  Eigen::Vector3f out;
  for (int c = 0; c < 3; ++c) {
    const float a = img.at(x0, y0, c), b = img.at(x0 + 1, y0, c);
    const float d = img.at(x0, y0 + 1, c), e = img.at(x0 + 1, y0 + 1, c);
    out[c] = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * d + fx * e);
  }
  return out;
}

}  // namespace

Result<ImageRgb8> bakeTexture(const body::GenericBody& generic, const Mesh& capture,
                              const std::vector<TextureView>& views, int size, double minViewCosine) {
  if (size < 16)
    return Error(ErrorCode::kInvalidArgument, "texture: fitting.photo.texture_size must be >= 16");
  if (generic.cornerUvs.size() != capture.triangles.size() * 3)
    return Error(ErrorCode::kInvalidArgument, "texture: the mesh is not the generic body's topology");
  STATION_ASSIGN_OR_RETURN(RayCaster caster, RayCaster::build(capture, RayCasterOptions{false, false}));
  const std::vector<Vec3f> normals = capture.hasNormals() ? capture.normals : computeVertexNormals(capture);
  const std::size_t texels = static_cast<std::size_t>(size) * size;
  std::vector<Eigen::Vector4f> acc(texels, Eigen::Vector4f::Zero());  // rgb * w, w
  std::vector<std::uint8_t> inside(texels, 0);
  // Triangles are independent except where their texels touch at shared UV edges; a texel is owned by the
  // first triangle that claims it in each chunk, and chunks only write texels they rasterise (races on the
  // same texel write equal-meaning values, so rows are split by triangle chunks and merged after).
  const std::size_t T = capture.triangles.size();
  std::vector<std::vector<std::pair<std::uint32_t, Eigen::Vector4f>>> chunkOut;
  const std::size_t chunks = 64;
  chunkOut.resize(chunks);
  parallelFor(chunks, 1, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t chunk = c0; chunk < c1; ++chunk) {
      auto& out = chunkOut[chunk];
      for (std::size_t t = chunk * T / chunks; t < (chunk + 1) * T / chunks; ++t) {
        const Tri& tri = capture.triangles[t];
        Eigen::Vector2d uv[3];
        for (int k = 0; k < 3; ++k) {
          const Vec2f& c = generic.cornerUvs[3 * t + k];
          uv[k] = Eigen::Vector2d(c.x() * size, (1.0 - c.y()) * size);
        }
        const double area =
            (uv[1] - uv[0]).x() * (uv[2] - uv[0]).y() - (uv[1] - uv[0]).y() * (uv[2] - uv[0]).x();
        if (std::abs(area) < 1e-12) continue;
        const int xa = std::max(0, static_cast<int>(std::floor(std::min({uv[0].x(), uv[1].x(), uv[2].x()}))));
        const int xb =
            std::min(size - 1, static_cast<int>(std::ceil(std::max({uv[0].x(), uv[1].x(), uv[2].x()}))));
        const int ya = std::max(0, static_cast<int>(std::floor(std::min({uv[0].y(), uv[1].y(), uv[2].y()}))));
        const int yb =
            std::min(size - 1, static_cast<int>(std::ceil(std::max({uv[0].y(), uv[1].y(), uv[2].y()}))));
        for (int y = ya; y <= yb; ++y) {
          for (int x = xa; x <= xb; ++x) {
            const Eigen::Vector2d p(x + 0.5, y + 0.5);
            auto edge = [&](int i, int j) {
              return ((uv[j] - uv[i]).x() * (p - uv[i]).y() - (uv[j] - uv[i]).y() * (p - uv[i]).x()) / area;
            };
            const double b0 = edge(1, 2), b1 = edge(2, 0), b2 = edge(0, 1);
            const double eps = -0.02;
            if (b0 < eps || b1 < eps || b2 < eps) continue;
            const Vec3 P = b0 * capture.positions[tri[0]] + b1 * capture.positions[tri[1]] +
                           b2 * capture.positions[tri[2]];
            Vec3 N = (b0 * normals[tri[0]] + b1 * normals[tri[1]] + b2 * normals[tri[2]]).cast<double>();
            if (N.norm() < 1e-9) N = triangleNormal(capture, t);
            N.normalize();
            Eigen::Vector4f sum = Eigen::Vector4f::Zero();
            for (const TextureView& view : views) {
              const Vec3 toCam = view.camera->centreWorld() - P;
              const double dist = toCam.norm();
              const double cosv = N.dot(toCam) / dist;
              if (cosv < minViewCosine) continue;
              auto px = view.camera->project(P);
              if (!px || px->x() < 1 || px->y() < 1 || px->x() > view.image->width() - 1 ||
                  px->y() > view.image->height() - 1)
                continue;
              if (view.mask) {
                const int u = static_cast<int>(px->x()), v = static_cast<int>(px->y());
                // Two pixels inside the silhouette, so the backdrop never colours the body.
                bool within = true;
                for (int dy = -2; dy <= 2 && within; dy += 2)
                  for (int dx = -2; dx <= 2 && within; dx += 2)
                    within = view.mask->contains(u + dx, v + dy) && view.mask->at(u + dx, v + dy);
                if (!within) continue;
              }
              Ray ray;
              ray.origin = (P + 1e-3 * N).cast<float>();
              ray.direction = (toCam / dist).cast<float>();
              ray.tNear = 1e-4f;
              ray.tFar = static_cast<float>(dist - 0.01);
              if (caster.occluded(ray)) continue;
              const double resolution = view.camera->fx / dist / 1000.0;  // pixels per mm
              const float w = static_cast<float>(cosv * cosv * resolution * resolution);
              const Eigen::Vector3f rgb = sampleBilinear(*view.image, *px);
              sum.head<3>() += w * rgb;
              sum[3] += w;
            }
            out.emplace_back(static_cast<std::uint32_t>(y * size + x), sum);
          }
        }
      }
    }
  });
  for (const auto& out : chunkOut) {
    for (const auto& [i, v] : out) {
      inside[i] = 1;
      acc[i] += v;
    }
  }
  // Fill unseen texels inside the islands from their neighbours, then grow a gutter of 4 texels.
  std::vector<Eigen::Vector3f> colour(texels, Eigen::Vector3f::Zero());
  std::vector<std::uint8_t> have(texels, 0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t seen = 0;
  for (std::size_t i = 0; i < texels; ++i) {
    if (acc[i][3] > 0) {
      colour[i] = acc[i].head<3>() / acc[i][3];
      have[i] = 1;
      mean += colour[i].cast<double>();
      ++seen;
    }
  }
  if (seen) mean /= static_cast<double>(seen);
  // One growth step: every texel not yet coloured (only inside the islands when `onlyInside`) that has a
  // coloured neighbour takes their mean colour, all from the colours before the step. The first step of a
  // phase looks at every texel; after it only the neighbours of the texels the previous step coloured can
  // change (any other uncoloured texel had no coloured neighbour then and still has none), so only those are
  // looked at (the full scan of 262k texels per step was 16-29 ms of the bake).
  std::vector<std::uint32_t> last;  // texels coloured by the previous step of the phase
  std::vector<std::uint8_t> queued(texels, 0);
  auto grow = [&](bool onlyInside, bool first) {
    std::vector<std::uint32_t> candidates;
    auto uncoloured = [&](std::size_t i) { return !have[i] && (!onlyInside || inside[i]); };
    if (first) {
      for (std::size_t i = 0; i < texels; ++i)
        if (uncoloured(i)) candidates.push_back(static_cast<std::uint32_t>(i));
    } else {
      for (const std::uint32_t i : last) {
        const int x = static_cast<int>(i % size), y = static_cast<int>(i / size);
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= size || yy >= size) continue;
            const std::size_t j = static_cast<std::size_t>(yy) * size + xx;
            if (!uncoloured(j) || queued[j]) continue;
            queued[j] = 1;
            candidates.push_back(static_cast<std::uint32_t>(j));
          }
        }
      }
      for (const std::uint32_t j : candidates)
        queued[j] = 0;
    }
    std::vector<std::uint32_t> add;
    std::vector<Eigen::Vector3f> addColour;
    for (const std::uint32_t i : candidates) {
      const int x = static_cast<int>(i % size), y = static_cast<int>(i / size);
      Eigen::Vector3f s = Eigen::Vector3f::Zero();
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= size || yy >= size) continue;
          const std::size_t j = static_cast<std::size_t>(yy) * size + xx;
          if (have[j]) {
            s += colour[j];
            ++n;
          }
        }
      }
      if (n) {
        add.push_back(i);
        addColour.push_back(s / n);
      }
    }
    for (std::size_t k = 0; k < add.size(); ++k) {
      colour[add[k]] = addColour[k];
      have[add[k]] = 1;
    }
    last = std::move(add);
    return last.size();
  };
  for (int it = 0; it < 48; ++it)
    if (grow(true, it == 0) == 0) break;
  for (std::size_t i = 0; i < texels; ++i) {
    if (inside[i] && !have[i]) {
      colour[i] = mean.cast<float>();
      have[i] = 1;
    }
  }
  for (int it = 0; it < 4; ++it)
    grow(false, it == 0);
  ImageRgb8 atlas(size, size, 3, 0);
  for (std::size_t i = 0; i < texels; ++i) {
    const Eigen::Vector3f c = have[i] ? colour[i] : mean.cast<float>();
    for (int k = 0; k < 3; ++k)
      atlas.data()[i * 3 + k] = static_cast<std::uint8_t>(std::clamp(std::lround(c[k]), 0L, 255L));
  }
  return atlas;
}

}  // namespace station::photo
