#pragma once
// BVH motion files: the Bvh data structure, the reader, and forward kinematics in file units.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace station::animation {

// One BVH channel: a translation or a rotation (degrees) about one axis of the parent-relative frame.
enum class BvhChannel : std::uint8_t {
  kXposition,
  kYposition,
  kZposition,
  kXrotation,
  kYrotation,
  kZrotation
};

// The BVH spelling of a channel ("Xrotation", ...).
const char* bvhChannelName(BvhChannel channel);

// One ROOT or JOINT of the hierarchy.
struct BvhJoint {
  std::string name;                  // as in the file
  int parent = -1;                   // index into Bvh::joints, -1 for the root
  Eigen::Vector3d offset{0, 0, 0};   // position relative to the parent joint in the rest pose, file units
  std::vector<BvhChannel> channels;  // in file order; rotations compose in this order
  std::size_t firstChannel = 0;      // index of this joint's first value within a frame
  std::vector<Eigen::Vector3d> endSites;  // End Site offsets relative to this joint, file units
  std::size_t line = 0;                   // 1-based line of the ROOT/JOINT keyword (for messages)
};

// A parsed BVH file. Joints are in file (depth-first) order, so a parent always precedes its children.
struct Bvh {
  std::string name;              // file name or label used in messages
  std::vector<BvhJoint> joints;  // the skeleton, joints[0] is the root
  std::size_t channelCount = 0;  // values per frame
  std::size_t frameCount = 0;    // number of frames
  double frameTimeSeconds = 0;   // seconds per frame, > 0
  std::vector<double> values;    // frameCount * channelCount values, frame-major; degrees and file units

  // Frames per second (1 / frameTimeSeconds).
  double fps() const { return 1.0 / frameTimeSeconds; }
  // The channelCount values of one frame (frame < frameCount).
  std::span<const double> frame(std::size_t index) const {
    return {values.data() + index * channelCount, channelCount};
  }
  // Index of the joint with this exact name, or nullopt.
  std::optional<std::size_t> findJoint(std::string_view jointName) const;
};

// Limits that keep a malformed or hostile file from allocating without bound.
struct BvhLimits {
  std::size_t maxJoints = 4096;         // joints (ROOT + JOINT) per file
  std::size_t maxFrames = 10'000'000;   // frames declared by "Frames:"
  std::size_t maxValues = 400'000'000;  // frames * channels
};

// Parses BVH text. `name` labels messages ("walk.bvh:12: ..."). Errors (kParse) give the line and what is
// wrong: unbalanced braces, duplicate names, a ROOT/JOINT without CHANNELS, an unknown channel, missing or
// extra values in a frame line, a frame count that disagrees with the data, NaN/Inf, absurd counts.
Result<Bvh> readBvh(std::string_view text, const std::string& name, const BvhLimits& limits = {});
// Reads and parses a BVH file (plain or gzip).
Result<Bvh> loadBvh(const std::filesystem::path& path, const BvhLimits& limits = {});

// Local transform of one joint for the given channel values of a frame (empty span = rest pose):
// translation = offset + position channels, rotation = R(first) * R(second) * ... in channel order.
Eigen::Isometry3d bvhLocalTransform(const BvhJoint& joint, std::span<const double> frameValues);

// The same as rotation and translation parts (no allocation; used in per-frame loops).
void bvhLocalRotationTranslation(const BvhJoint& joint, std::span<const double> frameValues,
                                 Eigen::Matrix3d& rotation, Eigen::Vector3d& translation);

// Global rotations and positions of every joint for one frame (nullopt = rest pose), into reused arrays.
void bvhForwardKinematics(const Bvh& bvh, std::optional<std::size_t> frame,
                          std::vector<Eigen::Matrix3d>& rotations, std::vector<Eigen::Vector3d>& positions);

// Global (file frame) transforms of every joint for one frame; frame = nullopt gives the rest pose
// (all channels zero). Result[i] maps joint i's local frame to the file frame, in file units.
std::vector<Eigen::Isometry3d> bvhGlobalTransforms(const Bvh& bvh, std::optional<std::size_t> frame);

}  // namespace station::animation
