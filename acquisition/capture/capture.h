#pragma once
// Capture: runs the capture plan over every configured device at once (one thread per device, a bounded
// queue to one writer thread that stores frames losslessly under raw/), with retries of transient errors,
// progress events, and a per-device outcome. Modes of every device are validated before anything starts,
// and every problem is reported at once.

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "acquisition/store/raw_store.h"
#include "core/config.h"
#include "core/result.h"
#include "drivers/api/registry.h"

namespace station::acquisition {

// The capture plan (config section `capture`, except `devices`).
struct CapturePlan {
  int framesPerHead = 2;    // range frames stored per head
  int photosPerCamera = 1;  // photos stored per camera
  int plateFrames = 1;      // empty-booth frames per camera taken before the photos (0 = none)
  int timeoutMs = 2000;     // one read's timeout
  int retries = 3;          // transient errors (timeout, corrupt frame, disconnect) tolerated per device
  int retryBackoffMs = 50;  // wait before re-opening a disconnected device, doubled each time
  int minRangeHeads = 1;    // fewer working range heads than this fails the capture (0 = photo-only)
  bool requireAllCameras = false;  // a dead camera fails the capture (else: warned, fitting decides)
};

// Keys of the capture plan: capture.frames_per_head, capture.photos_per_camera, ... with docs.
ConfigSchema capturePlanSchema();
// The plan from a validated config.
CapturePlan capturePlanFromConfig(const Config& config);

// A progress event: which stage and device, how far.
struct CaptureEvent {
  std::string device;   // device id
  int done = 0;         // frames stored so far for this device
  int expected = 0;     // frames the plan asks for
  std::string message;  // what happened ("retry: timeout", "failed: ...", "done"), "" for progress
};
using CaptureEventSink = std::function<void(const CaptureEvent&)>;

// How the capture went.
struct CaptureOutcome {
  std::vector<RawDevice> devices;     // every device, in source order (ranges, then cameras)
  std::vector<std::string> warnings;  // failed devices the plan tolerated, adjusted modes, retries
  int workingRangeHeads = 0;
  int workingCameras = 0;
};

// Validates the mode of every source (modes from its capture.devices block in `config`; all problems at
// once), then captures. Devices whose id is in `skip`
// are already stored (resume) and are not captured again. Frames go to rawDir/<id>/. Stops early when
// `cancel` becomes true (error kCancelled; what was stored stays). A failed device is recorded in its
// device.json; the capture fails (naming every dead device) when the plan cannot go on without it.
Result<CaptureOutcome> runCapture(const Config& config, DeviceSources& sources, const CapturePlan& plan,
                                  const std::filesystem::path& rawDir, const std::vector<std::string>& skip,
                                  const CaptureEventSink& events, const std::atomic<bool>* cancel = nullptr);

}  // namespace station::acquisition
