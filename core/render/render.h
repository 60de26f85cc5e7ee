#pragma once
// Renderer: depth, triangle id and incidence per pixel, and shaded RGB photos of one mesh, by ray casting
// through a CameraModel (distortion included). Used by the simulated booth and for preview PNGs.

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/raycast/ray_caster.h"
#include "core/result.h"

namespace station {

// What renderDepth returns per pixel; pixels without a hit have depth 0 and triangle Hit::kNoHit.
struct DepthRender {
  Image<float> depthMetres;       // distance along the camera +Z axis, metres; 0 = no hit
  Image<float> rangeMetres;       // distance along the ray from the camera centre, metres; 0 = no hit
  Image<std::uint32_t> triangle;  // index of the hit triangle, Hit::kNoHit for none
  Image<float> cosIncidence;      // |cos| of the angle between the ray and the geometric normal, [0, 1]
  Image<float> barycentric;       // 2 channels (u, v) of the hit in its triangle
  Image<std::uint8_t> backFace;   // 1 where the ray hit the back (inside) of a triangle
  std::size_t hitCount = 0;       // pixels with a hit
};

// Options of renderDepth.
struct DepthRenderOptions {
  double minRangeMetres = 0.0;  // rays start this far from the camera centre, metres, >= 0
  double maxRangeMetres = 1e9;  // rays end this far from the camera centre, metres, > minRangeMetres
};

// Renders depth, triangle id, barycentrics and incidence of every pixel (ray through the pixel centre).
// Deterministic: the result does not depend on the number of threads.
Result<DepthRender> renderDepth(const Mesh& mesh, const RayCaster& caster, const CameraModel& camera,
                                const DepthRenderOptions& options = {});

// Options of renderRgb: material colours, lights and background.
struct RenderOptions {
  Rgb8 backdrop = Rgb8(235, 235, 235);  // colour where no triangle is hit (when there is no plate)
  const Image<std::uint8_t>* backgroundPlate =
      nullptr;                                   // optional RGB plate of camera size, used as background
  Rgb8 defaultColour = Rgb8(180, 180, 180);      // albedo when the mesh has no vertex colours
  const Image<std::uint8_t>* texture = nullptr;  // optional RGB texture sampled with the mesh UVs (v up)
  double ambient = 0.35;                         // ambient light, fraction of the albedo, [0, 1]
  double diffuse = 0.75;                         // key light strength (Lambert), [0, 2]
  Eigen::Vector3d lightDirection = Eigen::Vector3d(0.3, 0.6, 0.75);  // towards the key light, world frame
  bool headlight = true;            // add a weak light from the camera (fill), so back views are not flat
  double headlightStrength = 0.25;  // strength of the camera fill light, [0, 1]
  bool smoothNormals = true;        // interpolate vertex normals (computed if absent) instead of facets
};

// Renders a shaded RGB photo (3 channels) of the mesh with per-vertex colours interpolated barycentrically.
// Errors: camera invalid, plate or texture of the wrong size/channel count.
Result<Image<std::uint8_t>> renderRgb(const Mesh& mesh, const RayCaster& caster, const CameraModel& camera,
                                      const RenderOptions& options = {});

// Shades a depth render already made (same camera) into RGB: lets a caller reuse one ray pass.
Result<Image<std::uint8_t>> shadeRgb(const Mesh& mesh, const DepthRender& render, const CameraModel& camera,
                                     const RenderOptions& options = {});

// Options of renderPreview.
struct PreviewOptions {
  int tileWidth = 400;   // pixels per view, > 0
  int tileHeight = 600;  // pixels per view, > 0
  std::vector<double> viewAnglesDeg = {0, 90,
                                       180};  // camera azimuths about +Y: 0 = in front (+Z), 90 = at +X
  double fovDeg = 30.0;                       // vertical field of view of each view, degrees, (0, 170)
  RenderOptions render;                       // shading
};

// A turntable-style strip of views (front, side, back by default) of any mesh, framed on its bounding box.
Result<Image<std::uint8_t>> renderPreview(const Mesh& mesh, const RayCaster& caster,
                                          const PreviewOptions& options = {});

// False-colour image of a depth frame in millimetres (0 = no return, drawn black): near red, far blue.
// minMm/maxMm 0 = from the frame's own valid range.
Image<std::uint8_t> depthFalseColour(const Image<std::uint16_t>& depthMm, int minMm = 0, int maxMm = 0);

}  // namespace station
