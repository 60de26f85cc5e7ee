#include "sim/booth.h"

#include <algorithm>

#include "core/log.h"

namespace station::sim {
namespace {

// A square floor plate at y = 0 around the booth, facing up.
Mesh makeFloor(double halfSize, const Rgb8& colour) {
  Mesh m;
  m.positions = {Vec3(-halfSize, 0, -halfSize), Vec3(halfSize, 0, -halfSize), Vec3(halfSize, 0, halfSize),
                 Vec3(-halfSize, 0, halfSize)};
  m.triangles = {Tri(0, 2, 1), Tri(0, 3, 2)};
  m.colours.assign(4, colour);
  m.normals.assign(4, Vec3f::UnitY());
  return m;
}

}  // namespace

Result<std::shared_ptr<SimBooth>> SimBooth::create(const SimOptions& options) {
  STATION_TRY(validateNoise(options.noise));
  STATION_ASSIGN_OR_RETURN(SimBody body, loadBody(options.body));
  return create(std::move(body), options);
}

Result<std::shared_ptr<SimBooth>> SimBooth::create(SimBody body, const SimOptions& options) {
  STATION_TRY(validateNoise(options.noise));
  if (body.mesh.empty()) return Error(ErrorCode::kInvalidArgument, "sim.body: the body mesh is empty");
  std::shared_ptr<SimBooth> booth(new SimBooth());
  booth->options_ = options;
  booth->body_ = std::move(body);
  if (booth->body_.materials.size() != booth->body_.mesh.vertexCount()) {
    assignMaterialsByShape(booth->body_.mesh, options.body.hair, booth->body_.materials);
  }
  colourByMaterial(booth->body_.mesh, booth->body_.materials, true);
  STATION_ASSIGN_OR_RETURN(booth->rig_, makeRig(options.rig));
  STATION_TRY(checkRigSeesBody(booth->rig_, booth->body_.mesh));
  STATION_ASSIGN_OR_RETURN(RayCaster caster, RayCaster::build(booth->body_.mesh));
  booth->caster_.emplace(std::move(caster));
  booth->floor_ = makeFloor(6.0, options.floorColour);
  booth->scene_ = booth->body_.mesh;
  if (!booth->scene_.hasNormals()) booth->scene_.normals = computeVertexNormals(booth->scene_);
  booth->scene_.uvs.clear();
  booth->scene_.triangleGroup.clear();
  booth->scene_.groupNames.clear();
  appendMesh(booth->scene_, booth->floor_);
  STATION_ASSIGN_OR_RETURN(RayCaster sceneCaster, RayCaster::build(booth->scene_));
  booth->sceneCaster_.emplace(std::move(sceneCaster));
  STATION_ASSIGN_OR_RETURN(RayCaster floorCaster, RayCaster::build(booth->floor_));
  booth->floorCaster_.emplace(std::move(floorCaster));
  booth->ideal_.resize(booth->rig_.heads.size());
  booth->photos_.resize(booth->rig_.photos.size());
  logger("sim")->info("booth: {} range heads, {} photo cameras, noise '{}', seed {}",
                      booth->rig_.heads.size(), booth->rig_.photos.size(), options.noisePreset, options.seed);
  return booth;
}

std::optional<std::size_t> SimBooth::headIndex(const std::string& name) const {
  for (std::size_t i = 0; i < rig_.heads.size(); ++i) {
    if (rig_.heads[i].name == name) return i;
  }
  return std::nullopt;
}

std::optional<std::size_t> SimBooth::photoIndex(const std::string& name) const {
  for (std::size_t i = 0; i < rig_.photos.size(); ++i) {
    if (rig_.photos[i].name == name) return i;
  }
  return std::nullopt;
}

Result<std::shared_ptr<const DepthRender>> SimBooth::idealRender(std::size_t head) const {
  if (head >= rig_.heads.size()) {
    return Error(ErrorCode::kNotFound, "sim: no range head " + std::to_string(head));
  }
  {
    std::lock_guard lock(mutex_);
    if (ideal_[head]) return ideal_[head];
  }
  const RangeHead& h = rig_.heads[head];
  DepthRenderOptions ro;
  ro.minRangeMetres = 0.0;
  ro.maxRangeMetres = 1e3;
  STATION_ASSIGN_OR_RETURN(DepthRender render, renderDepth(body_.mesh, *caster_, h.camera, ro));
  auto shared = std::make_shared<const DepthRender>(std::move(render));
  std::lock_guard lock(mutex_);
  if (!ideal_[head]) ideal_[head] = shared;
  return ideal_[head];
}

SurfaceInfo SimBooth::surfaceOf(const DepthRender& render) const {
  const int w = render.triangle.width();
  const int h = render.triangle.height();
  SurfaceInfo s;
  s.hair = Image<std::uint8_t>(w, h, 1, 0);
  s.luminance = Image<std::uint8_t>(w, h, 1, 255);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint32_t t = render.triangle.at(x, y);
      if (t == Hit::kNoHit) continue;
      const Tri& tri = body_.mesh.triangles[t];
      const float u = render.barycentric.at(x, y, 0);
      const float v = render.barycentric.at(x, y, 1);
      // The corner with the largest barycentric weight owns the pixel's material.
      const int corner = (1 - u - v >= u && 1 - u - v >= v) ? 0 : (u >= v ? 1 : 2);
      s.hair.at(x, y) = body_.materials[tri[corner]] == Material::kHair ? 1 : 0;
      Eigen::Vector3d albedo = Eigen::Vector3d::Zero();
      const float wts[3] = {1 - u - v, u, v};
      for (int k = 0; k < 3; ++k)
        albedo += wts[k] * body_.mesh.colours[tri[k]].cast<double>();
      s.luminance.at(x, y) = static_cast<std::uint8_t>(
          std::clamp(0.299 * albedo.x() + 0.587 * albedo.y() + 0.114 * albedo.z(), 0.0, 255.0));
    }
  }
  return s;
}

Result<DegradedFrame> SimBooth::rangeFrame(std::size_t head, std::uint64_t frame) const {
  if (head >= rig_.heads.size())
    return Error(ErrorCode::kNotFound, "sim: no range head " + std::to_string(head));
  return rangeFrame(head, frame, rig_.heads[head].minRangeMetres, rig_.heads[head].maxRangeMetres);
}

Result<DegradedFrame> SimBooth::rangeFrame(std::size_t head, std::uint64_t frame, double minRange,
                                           double maxRange) const {
  STATION_ASSIGN_OR_RETURN(auto render, idealRender(head));
  return degrade(*render, surfaceOf(*render), options_.noise, minRange, maxRange,
                 frameSeed(options_.seed, head, frame));
}

Result<std::shared_ptr<const ImageRgb8>> SimBooth::photo(std::size_t photo) const {
  if (photo >= rig_.photos.size())
    return Error(ErrorCode::kNotFound, "sim: no photo camera " + std::to_string(photo));
  {
    std::lock_guard lock(mutex_);
    if (photos_[photo]) return photos_[photo];
  }
  const CameraModel& camera = rig_.photos[photo].camera;
  RenderOptions ro = options_.photoLighting;
  ro.backdrop = rig_.backdrop;
  ro.backgroundPlate = nullptr;
  const Image<std::uint8_t>* texture = body_.texture.empty() ? nullptr : &body_.texture;
  Result<ImageRgb8> image = [&]() -> Result<ImageRgb8> {
    if (texture) {
      // A textured body is shaded alone (the floor has no UVs) and composited over the plate.
      STATION_ASSIGN_OR_RETURN(ImageRgb8 plate, backgroundPlate(photo));
      RenderOptions bodyOptions = ro;
      bodyOptions.texture = texture;
      bodyOptions.backgroundPlate = &plate;
      return renderRgb(body_.mesh, *caster_, camera, bodyOptions);
    }
    return renderRgb(scene_, *sceneCaster_, camera, ro);
  }();
  if (!image) return image.error();
  auto shared = std::make_shared<const ImageRgb8>(std::move(*image));
  std::lock_guard lock(mutex_);
  if (!photos_[photo]) photos_[photo] = shared;
  return photos_[photo];
}

Result<ImageRgb8> SimBooth::backgroundPlate(std::size_t photo) const {
  if (photo >= rig_.photos.size())
    return Error(ErrorCode::kNotFound, "sim: no photo camera " + std::to_string(photo));
  RenderOptions ro = options_.photoLighting;
  ro.backdrop = rig_.backdrop;
  return renderRgb(floor_, *floorCaster_, rig_.photos[photo].camera, ro);
}

}  // namespace station::sim
