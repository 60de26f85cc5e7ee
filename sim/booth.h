#pragma once
// SimBooth: one reference body in one rig; renders ideal and degraded range frames, photos and empty-booth
// plates, deterministically from a seed. Thread-safe: ideal renders are cached under a lock.

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/raycast/ray_caster.h"
#include "core/render/render.h"
#include "sim/body.h"
#include "sim/noise.h"
#include "sim/rig.h"

namespace station::sim {

// Everything that defines a simulated capture; mirrors the `sim` config section.
struct SimOptions {
  BodyOptions body;                              // the visitor
  RigOptions rig;                                // the devices
  std::string noisePreset = "structured-light";  // name of the preset `noise` started from
  NoiseOptions noise;                            // degradation of range frames
  std::uint64_t seed = 1;                  // seed of every random choice; same seed = bit-identical frames
  RenderOptions photoLighting;             // lighting of the photos (backdrop and plate are set by the booth)
  Rgb8 floorColour = Rgb8(150, 150, 155);  // booth floor in photos and plates
};

class SimBooth {
 public:
  // Loads the body, builds the rig and the ray casters, checks every device sees the body.
  static Result<std::shared_ptr<SimBooth>> create(const SimOptions& options);
  // A booth from a body already made (tests); same checks.
  static Result<std::shared_ptr<SimBooth>> create(SimBody body, const SimOptions& options);

  const SimBody& body() const { return body_; }
  const Rig& rig() const { return rig_; }
  const SimOptions& options() const { return options_; }
  const RayCaster& caster() const { return *caster_; }
  // Index of a range head or photo camera by name; nullopt when absent.
  std::optional<std::size_t> headIndex(const std::string& name) const;
  std::optional<std::size_t> photoIndex(const std::string& name) const;

  // The ideal render of a head (cached).
  Result<std::shared_ptr<const DepthRender>> idealRender(std::size_t head) const;
  // Per-pixel surface facts (hair, albedo luminance) of a render of this body.
  SurfaceInfo surfaceOf(const DepthRender& render) const;
  // Frame `frame` of head `head`: ideal, degraded and hole mask; the noise seed is frameSeed(seed, head,
  // frame).
  Result<DegradedFrame> rangeFrame(std::size_t head, std::uint64_t frame) const;
  // Same, gated to another range (a source configured with a different mode), metres.
  Result<DegradedFrame> rangeFrame(std::size_t head, std::uint64_t frame, double minRange,
                                   double maxRange) const;
  // The photo of camera `photo` (cached): body on the booth floor in front of the backdrop, Lambert lit.
  Result<std::shared_ptr<const ImageRgb8>> photo(std::size_t photo) const;
  // The empty booth seen by camera `photo` (floor and backdrop, no visitor).
  Result<ImageRgb8> backgroundPlate(std::size_t photo) const;

 private:
  SimBooth() = default;
  SimOptions options_;
  SimBody body_;
  Rig rig_;
  Mesh floor_;
  Mesh scene_;  // body + floor, for photos
  std::optional<RayCaster> caster_;
  std::optional<RayCaster> sceneCaster_;
  std::optional<RayCaster> floorCaster_;
  mutable std::mutex mutex_;
  mutable std::vector<std::shared_ptr<const DepthRender>> ideal_;
  mutable std::vector<std::shared_ptr<const ImageRgb8>> photos_;
};

}  // namespace station::sim
