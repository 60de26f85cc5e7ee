#include "core/render/render.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/parallel.h"

namespace station {
namespace {

constexpr std::size_t kRowGrain = 8;
constexpr std::size_t kBandPixels = 32768;  // rays per batch call of renderDepth

Status checkCamera(const CameraModel& camera) {
  if (Status s = camera.validate(); !s) return s.error().withContext("render");
  return ok();
}

Eigen::Vector3d vertexColour(const Mesh& mesh, std::uint32_t vertex, const RenderOptions& options) {
  if (mesh.hasColours()) return mesh.colours[vertex].cast<double>();
  return options.defaultColour.cast<double>();
}

Eigen::Vector3d sampleTexture(const Image<std::uint8_t>& texture, const Vec2f& uv) {
  // Bilinear, wrapping; v points up in UV space and down in the image.
  const double u = uv.x() - std::floor(uv.x());
  const double v = uv.y() - std::floor(uv.y());
  const double fx = u * texture.width() - 0.5;
  const double fy = (1.0 - v) * texture.height() - 0.5;
  const int x0 = static_cast<int>(std::floor(fx));
  const int y0 = static_cast<int>(std::floor(fy));
  const double ax = fx - x0;
  const double ay = fy - y0;
  auto px = [&](int x, int y) {
    x = ((x % texture.width()) + texture.width()) % texture.width();
    y = std::clamp(y, 0, texture.height() - 1);
    return Eigen::Vector3d(texture.at(x, y, 0), texture.at(x, y, 1), texture.at(x, y, 2));
  };
  return (1 - ay) * ((1 - ax) * px(x0, y0) + ax * px(x0 + 1, y0)) +
         ay * ((1 - ax) * px(x0, y0 + 1) + ax * px(x0 + 1, y0 + 1));
}

}  // namespace

Result<DepthRender> renderDepth(const Mesh& mesh, const RayCaster& caster, const CameraModel& camera,
                                const DepthRenderOptions& options) {
  STATION_TRY(checkCamera(camera));
  if (!(options.minRangeMetres >= 0.0) || !(options.maxRangeMetres > options.minRangeMetres)) {
    return Error(ErrorCode::kInvalidArgument, "renderDepth: range must satisfy 0 <= min < max, got [" +
                                                  std::to_string(options.minRangeMetres) + ", " +
                                                  std::to_string(options.maxRangeMetres) + "] m");
  }
  if (caster.triangleCount() != mesh.triangleCount()) {
    return Error(ErrorCode::kInvalidArgument, "renderDepth: the ray caster was built on another mesh (" +
                                                  std::to_string(caster.triangleCount()) +
                                                  " triangles, mesh has " +
                                                  std::to_string(mesh.triangleCount()) + ")");
  }
  const int w = camera.width;
  const int h = camera.height;
  DepthRender out;
  out.depthMetres = Image<float>(w, h, 1, 0.0f);
  out.rangeMetres = Image<float>(w, h, 1, 0.0f);
  out.triangle = Image<std::uint32_t>(w, h, 1, Hit::kNoHit);
  out.cosIncidence = Image<float>(w, h, 1, 0.0f);
  out.barycentric = Image<float>(w, h, 2, 0.0f);
  out.backFace = Image<std::uint8_t>(w, h, 1, 0);

  const Eigen::Vector3f origin = camera.centreWorld().cast<float>();
  const Eigen::Matrix3d rotation = camera.worldFromCamera.linear();
  // Bands of rows through the caster's parallel batch call: small reused buffers, because fresh
  // whole-image ray and hit arrays cost more in page faults than the ray casting itself.
  const int bandRows = std::max(1, std::min(h, static_cast<int>(kBandPixels / std::max(w, 1))));
  const std::size_t bandCount = static_cast<std::size_t>(bandRows) * static_cast<std::size_t>(w);
  std::vector<Ray> rays(bandCount);
  std::vector<float> axial(bandCount);
  std::vector<Hit> hits(bandCount);
  for (int y0 = 0; y0 < h; y0 += bandRows) {
    const int rows = std::min(bandRows, h - y0);
    const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(w);
    for (int r = 0; r < rows; ++r) {
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(r) * w + x;
        const Eigen::Vector3d dirCamera = camera.rayCamera(Eigen::Vector2d(x + 0.5, y0 + r + 0.5));
        axial[i] = static_cast<float>(dirCamera.z());
        rays[i].origin = origin;
        rays[i].direction = (rotation * dirCamera).cast<float>();
        rays[i].tNear = static_cast<float>(options.minRangeMetres);
        rays[i].tFar = static_cast<float>(options.maxRangeMetres);
      }
    }
    // Each pixel's result depends only on its own ray, so the image is the same for any thread count.
    caster.closestHits(std::span<const Ray>(rays.data(), n), std::span<Hit>(hits.data(), n));
    for (int r = 0; r < rows; ++r) {
      const int yi = y0 + r;
      for (int x = 0; x < w; ++x) {
        const std::size_t i = static_cast<std::size_t>(r) * w + x;
        const Hit& hit = hits[i];
        if (!hit.hit() || !(hit.t > 0.0f)) continue;
        const float depth = hit.t * axial[i];
        if (!(depth > 0.0f)) continue;
        out.depthMetres.at(x, yi) = depth;
        out.rangeMetres.at(x, yi) = hit.t;
        out.triangle.at(x, yi) = hit.triangle;
        const float cosine = hit.normal.dot(rays[i].direction.normalized());
        out.cosIncidence.at(x, yi) = std::min(1.0f, std::abs(cosine));
        out.backFace.at(x, yi) = cosine > 0.0f ? 1 : 0;
        out.barycentric.at(x, yi, 0) = hit.u;
        out.barycentric.at(x, yi, 1) = hit.v;
        ++out.hitCount;
      }
    }
  }
  return out;
}

Result<Image<std::uint8_t>> shadeRgb(const Mesh& mesh, const DepthRender& render, const CameraModel& camera,
                                     const RenderOptions& options) {
  STATION_TRY(checkCamera(camera));
  const int w = camera.width;
  const int h = camera.height;
  if (render.triangle.width() != w || render.triangle.height() != h) {
    return Error(ErrorCode::kInvalidArgument, "shadeRgb: the depth render is " +
                                                  std::to_string(render.triangle.width()) + "x" +
                                                  std::to_string(render.triangle.height()) + ", the camera " +
                                                  std::to_string(w) + "x" + std::to_string(h));
  }
  const Image<std::uint8_t>* plate = options.backgroundPlate;
  if (plate && (plate->width() != w || plate->height() != h || plate->channels() != 3)) {
    return Error(ErrorCode::kInvalidArgument,
                 "renderRgb: the background plate must be an RGB image of the camera size " +
                     std::to_string(w) + "x" + std::to_string(h) + ", got " + std::to_string(plate->width()) +
                     "x" + std::to_string(plate->height()) + "x" + std::to_string(plate->channels()));
  }
  const Image<std::uint8_t>* texture = options.texture;
  if (texture && (texture->empty() || texture->channels() != 3 || !mesh.hasUvs())) {
    return Error(ErrorCode::kInvalidArgument,
                 "renderRgb: a texture needs an RGB image and a mesh with one UV per vertex");
  }
  std::vector<Vec3f> computedNormals;
  const std::vector<Vec3f>* normals = nullptr;
  if (options.smoothNormals) {
    if (mesh.hasNormals()) {
      normals = &mesh.normals;
    } else {
      computedNormals = computeVertexNormals(mesh);
      for (Vec3f& n : computedNormals) {
        const float len = n.norm();
        if (len > 0) n /= len;
      }
      normals = &computedNormals;
    }
  }
  const Eigen::Vector3d key = options.lightDirection.normalized();
  const Eigen::Vector3d eye = camera.centreWorld();
  Image<std::uint8_t> image(w, h, 3, 0);
  parallelFor(static_cast<std::size_t>(h), kRowGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t yy = begin; yy < end; ++yy) {
      const int y = static_cast<int>(yy);
      for (int x = 0; x < w; ++x) {
        const std::uint32_t tri = render.triangle.at(x, y);
        if (tri == Hit::kNoHit) {
          for (int c = 0; c < 3; ++c)
            image.at(x, y, c) = plate ? plate->at(x, y, c) : options.backdrop[c];
          continue;
        }
        const Tri& t = mesh.triangles[tri];
        const double u = render.barycentric.at(x, y, 0);
        const double v = render.barycentric.at(x, y, 1);
        const double w0 = 1.0 - u - v;
        Eigen::Vector3d albedo;
        if (texture) {
          const Vec2f uv = static_cast<float>(w0) * mesh.uvs[t[0]] + static_cast<float>(u) * mesh.uvs[t[1]] +
                           static_cast<float>(v) * mesh.uvs[t[2]];
          albedo = sampleTexture(*texture, uv);
        } else {
          albedo = w0 * vertexColour(mesh, t[0], options) + u * vertexColour(mesh, t[1], options) +
                   v * vertexColour(mesh, t[2], options);
        }
        const Eigen::Vector3d p =
            w0 * mesh.positions[t[0]] + u * mesh.positions[t[1]] + v * mesh.positions[t[2]];
        const Eigen::Vector3d view = (eye - p).normalized();
        Eigen::Vector3d n = triangleNormal(mesh, tri);
        if (normals) {
          const Eigen::Vector3d s =
              (w0 * (*normals)[t[0]] + u * (*normals)[t[1]] + v * (*normals)[t[2]]).cast<double>();
          if (s.squaredNorm() > 1e-12) n = s.normalized();
        }
        // Shade the side the camera sees (open meshes and back faces are lit like their front).
        if (n.dot(view) < 0) n = -n;
        double light = options.ambient + options.diffuse * std::max(0.0, n.dot(key));
        if (options.headlight) light += options.headlightStrength * std::max(0.0, n.dot(view));
        for (int c = 0; c < 3; ++c) {
          image.at(x, y, c) = static_cast<std::uint8_t>(std::clamp(std::lround(albedo[c] * light), 0L, 255L));
        }
      }
    }
  });
  return image;
}

Result<Image<std::uint8_t>> renderRgb(const Mesh& mesh, const RayCaster& caster, const CameraModel& camera,
                                      const RenderOptions& options) {
  STATION_ASSIGN_OR_RETURN(DepthRender depth, renderDepth(mesh, caster, camera));
  return shadeRgb(mesh, depth, camera, options);
}

Result<Image<std::uint8_t>> renderPreview(const Mesh& mesh, const RayCaster& caster,
                                          const PreviewOptions& options) {
  if (options.tileWidth <= 0 || options.tileHeight <= 0 || options.viewAnglesDeg.empty() ||
      !(options.fovDeg > 0 && options.fovDeg < 170)) {
    return Error(ErrorCode::kInvalidArgument,
                 "renderPreview: tiles must be positive, at least one view angle, and 0 < fov < 170 degrees");
  }
  if (mesh.empty()) return Error(ErrorCode::kInvalidArgument, "renderPreview: the mesh is empty");
  const Eigen::AlignedBox3d box = boundingBox(mesh);
  const Eigen::Vector3d centre = box.center();
  const double radius = 0.5 * box.sizes().norm();
  const double vfov = options.fovDeg * std::numbers::pi / 180.0;
  const double aspect = static_cast<double>(options.tileWidth) / options.tileHeight;
  const double hfov = 2.0 * std::atan(std::tan(0.5 * vfov) * aspect);
  // Far enough that the bounding sphere fits the narrower field of view.
  const double distance = radius / std::sin(0.5 * std::min(vfov, hfov)) * 1.02;
  const int tiles = static_cast<int>(options.viewAnglesDeg.size());
  Image<std::uint8_t> strip(options.tileWidth * tiles, options.tileHeight, 3, 0);
  for (int i = 0; i < tiles; ++i) {
    const double a = options.viewAnglesDeg[i] * std::numbers::pi / 180.0;
    CameraModel camera =
        CameraModel::fromFov(options.tileWidth, options.tileHeight, hfov * 180.0 / std::numbers::pi);
    camera.lookAt(centre + distance * Eigen::Vector3d(std::sin(a), 0.0, std::cos(a)), centre);
    RenderOptions render = options.render;
    STATION_ASSIGN_OR_RETURN(Image<std::uint8_t> tile, renderRgb(mesh, caster, camera, render));
    for (int y = 0; y < options.tileHeight; ++y) {
      std::copy(tile.row(y), tile.row(y) + 3 * options.tileWidth, strip.row(y) + 3 * options.tileWidth * i);
    }
  }
  return strip;
}

Image<std::uint8_t> depthFalseColour(const Image<std::uint16_t>& depthMm, int minMm, int maxMm) {
  Image<std::uint8_t> out(depthMm.width(), depthMm.height(), 3, 0);
  if (minMm <= 0 || maxMm <= minMm) {
    int lo = 65535, hi = 0;
    for (std::uint16_t d : depthMm.pixels()) {
      if (d == 0) continue;
      lo = std::min<int>(lo, d);
      hi = std::max<int>(hi, d);
    }
    if (hi < lo) return out;
    minMm = lo;
    maxMm = std::max(hi, lo + 1);
  }
  for (int y = 0; y < depthMm.height(); ++y) {
    for (int x = 0; x < depthMm.width(); ++x) {
      const std::uint16_t d = depthMm.at(x, y);
      if (d == 0) continue;
      // A four-segment ramp red -> yellow -> green -> cyan -> blue over [minMm, maxMm].
      const double s = std::clamp((static_cast<double>(d) - minMm) / (maxMm - minMm), 0.0, 1.0) * 4.0;
      const int seg = std::min(3, static_cast<int>(s));
      const double f = s - seg;
      double r = 0, g = 0, b = 0;
      switch (seg) {
        case 0:
          r = 1;
          g = f;
          break;
        case 1:
          r = 1 - f;
          g = 1;
          break;
        case 2:
          g = 1;
          b = f;
          break;
        default:
          g = 1 - f;
          b = 1;
          break;
      }
      out.at(x, y, 0) = static_cast<std::uint8_t>(std::lround(255 * r));
      out.at(x, y, 1) = static_cast<std::uint8_t>(std::lround(255 * g));
      out.at(x, y, 2) = static_cast<std::uint8_t>(std::lround(255 * b));
    }
  }
  return out;
}

}  // namespace station
