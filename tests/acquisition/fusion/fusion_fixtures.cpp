#include "tests/acquisition/fusion/fusion_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/raycast/ray_caster.h"
#include "core/render/render.h"

namespace station::acquisition::testing {

Mesh makeSphere(const Vec3& centre, double radius, int rings, int segments) {
  Mesh m;
  m.positions.push_back(centre + Vec3(0, radius, 0));
  for (int r = 1; r < rings; ++r) {
    const double theta = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      m.positions.push_back(centre + radius * Vec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                                                   std::sin(theta) * std::sin(phi)));
    }
  }
  m.positions.push_back(centre - Vec3(0, radius, 0));
  const auto ring = [&](int r, int s) {
    return static_cast<std::uint32_t>(1 + (r - 1) * segments + (s % segments));
  };
  const std::uint32_t bottom = static_cast<std::uint32_t>(m.positions.size() - 1);
  for (int s = 0; s < segments; ++s)
    m.triangles.push_back(Tri(0, ring(1, s + 1), ring(1, s)));
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      m.triangles.push_back(Tri(ring(r, s), ring(r, s + 1), ring(r + 1, s)));
      m.triangles.push_back(Tri(ring(r, s + 1), ring(r + 1, s + 1), ring(r + 1, s)));
    }
  }
  for (int s = 0; s < segments; ++s)
    m.triangles.push_back(Tri(bottom, ring(rings - 1, s), ring(rings - 1, s + 1)));
  return m;
}

std::unique_ptr<RenderedViews> renderViews(const Mesh& mesh, const std::vector<Vec3>& eyes,
                                           const Vec3& target) {
  auto out = std::make_unique<RenderedViews>();
  auto caster = RayCaster::build(mesh);
  EXPECT_TRUE(caster) << caster.error().toString();
  if (!caster) return out;
  out->images.reserve(eyes.size());
  for (std::size_t i = 0; i < eyes.size(); ++i) {
    CameraModel cam = CameraModel::fromFov(320, 240, 58.0);
    const Vec3 dir = (target - eyes[i]).normalized();
    cam.lookAt(eyes[i], target, std::abs(dir.y()) > 0.99 ? Vec3::UnitZ() : Vec3::UnitY());
    auto render = renderDepth(mesh, *caster, cam);
    EXPECT_TRUE(render) << render.error().toString();
    DepthImage depth(cam.width, cam.height, 1, 0);
    if (render) {
      for (int y = 0; y < cam.height; ++y) {
        for (int x = 0; x < cam.width; ++x) {
          const float d = render->depthMetres.at(x, y);
          depth.at(x, y) = d > 0 ? static_cast<std::uint16_t>(std::lround(d * 1000.0)) : 0;
        }
      }
    }
    out->images.push_back(std::move(depth));
    DepthView v;
    v.deviceId = "cam" + std::to_string(i);
    v.calibration.camera = cam;
    v.calibration.depthScaleMetres = 0.001;
    out->views.push_back(v);
  }
  for (std::size_t i = 0; i < eyes.size(); ++i)
    out->views[i].depth = &out->images[i];
  return out;
}

std::vector<Vec3> ringEyes(const Vec3& target, double radius, int count) {
  std::vector<Vec3> eyes;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * M_PI * i / count;
    eyes.push_back(target + radius * Vec3(std::sin(a), 0, std::cos(a)));
  }
  return eyes;
}

SphereError sphereError(const Mesh& mesh, const Vec3& centre, double radius) {
  SphereError e;
  for (const Vec3& p : mesh.positions) {
    const double d = std::abs((p - centre).norm() - radius);
    e.mean += d;
    e.max = std::max(e.max, d);
  }
  if (!mesh.positions.empty()) e.mean /= static_cast<double>(mesh.positions.size());
  return e;
}

}  // namespace station::acquisition::testing
