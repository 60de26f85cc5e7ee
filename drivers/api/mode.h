#pragma once
// Modes a source can be asked for, and the answer of validate(): Valid, Adjusted or Invalid.

#include <string>
#include <utility>

namespace station {

// What a range head is asked to deliver.
struct RangeMode {
  int width = 640;         // pixels, > 0
  int height = 480;        // pixels, > 0
  double fps = 30.0;       // frames per second, > 0
  double minRangeM = 0.2;  // nearest distance reported, metres, >= 0
  double maxRangeM = 5.0;  // farthest distance reported, metres, > minRangeM
  bool operator==(const RangeMode&) const = default;
};

// What a camera is asked to deliver.
struct PhotoMode {
  int width = 1920;   // pixels, > 0
  int height = 1080;  // pixels, > 0
  bool operator==(const PhotoMode&) const = default;
};

// "640x480 @30 fps, 0.2-5 m" / "1920x1080", for logs and messages.
std::string toString(const RangeMode& mode);
std::string toString(const PhotoMode& mode);

// The verdict of validate().
enum class ModeVerdict {
  kValid,     // supported as asked
  kAdjusted,  // edited in place to the nearest supported mode (reason says what changed)
  kInvalid,   // cannot be supported (reason says why)
};

// validate()'s answer: the verdict and, unless Valid, a one-line reason.
struct ModeCheck {
  ModeVerdict verdict = ModeVerdict::kValid;
  std::string reason;  // what was adjusted, or why the mode is invalid; empty when Valid

  static ModeCheck valid() { return {}; }
  static ModeCheck adjusted(std::string why) { return {ModeVerdict::kAdjusted, std::move(why)}; }
  static ModeCheck invalid(std::string why) { return {ModeVerdict::kInvalid, std::move(why)}; }
};

// Short stable name ("valid", "adjusted", "invalid").
const char* modeVerdictName(ModeVerdict verdict);

}  // namespace station
