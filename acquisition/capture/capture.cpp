#include "acquisition/capture/capture.h"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <variant>

#include "core/log.h"

namespace station::acquisition {

namespace fs = std::filesystem;

ConfigSchema capturePlanSchema() {
  ConfigSchema s;
  s.addInt("capture.frames_per_head", 2, 1, 1000, "frames", "range frames stored per head");
  s.addInt("capture.photos_per_camera", 1, 1, 100, "photos", "photos stored per camera");
  s.addInt("capture.plate_frames", 1, 0, 100, "frames",
           "empty-booth frames per camera, taken before the photos (0 = none; photo-cloning needs one)");
  s.addInt("capture.timeout_ms", 2000, 1, 600000, "ms", "timeout of one read");
  s.addInt("capture.retries", 3, 0, 1000, "errors",
           "transient errors (timeout, corrupt frame, disconnect) tolerated per device before it is failed");
  s.addInt("capture.retry_backoff_ms", 50, 0, 60000, "ms",
           "wait before re-opening a disconnected device (doubled at each attempt)");
  s.addInt("capture.min_range_heads", 1, 0, 1000, "heads",
           "fewer working range heads fails the capture (0 = a photo-only booth)");
  s.addBool("capture.require_all_cameras", false,
            "a camera that stays dead fails the capture (false: warned, and fitting uses the other views)");
  return s;
}

CapturePlan capturePlanFromConfig(const Config& config) {
  CapturePlan p;
  p.framesPerHead = static_cast<int>(config.getInt("capture.frames_per_head"));
  p.photosPerCamera = static_cast<int>(config.getInt("capture.photos_per_camera"));
  p.plateFrames = static_cast<int>(config.getInt("capture.plate_frames"));
  p.timeoutMs = static_cast<int>(config.getInt("capture.timeout_ms"));
  p.retries = static_cast<int>(config.getInt("capture.retries"));
  p.retryBackoffMs = static_cast<int>(config.getInt("capture.retry_backoff_ms"));
  p.minRangeHeads = static_cast<int>(config.getInt("capture.min_range_heads"));
  p.requireAllCameras = config.getBool("capture.require_all_cameras");
  return p;
}

namespace {

// What the device threads hand to the writer: a frame to store, or a device's final record.
struct FrameItem {
  fs::path path;
  std::variant<DepthImage, ImageRgb8> pixels;
};
struct DeviceDone {
  RawDevice device;
};
using Item = std::variant<FrameItem, DeviceDone>;

// A bounded multi-producer queue to the single writer.
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {}
  void push(Item item) {
    std::unique_lock lock(mutex_);
    notFull_.wait(lock, [&] { return items_.size() < capacity_; });
    items_.push_back(std::move(item));
    notEmpty_.notify_one();
  }
  // Blocks for the next item; nullopt once closed and drained.
  std::optional<Item> pop() {
    std::unique_lock lock(mutex_);
    notEmpty_.wait(lock, [&] { return !items_.empty() || closed_; });
    if (items_.empty()) return std::nullopt;
    Item item = std::move(items_.front());
    items_.pop_front();
    notFull_.notify_one();
    return item;
  }
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    notEmpty_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable notFull_, notEmpty_;
  std::deque<Item> items_;
  bool closed_ = false;
};

std::string frameFile(bool plate, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "%s_%04d.png", plate ? "plate" : "frame", index);
  return name;
}

// Everything one device thread needs.
struct DeviceJob {
  std::string id;
  bool range = true;
  RangeSource* rangeSource = nullptr;
  PhotoSource* photoSource = nullptr;
  RangeMode rangeMode;
  PhotoMode photoMode;
};

class Capturer {
 public:
  Capturer(const CapturePlan& plan, fs::path rawDir, const CaptureEventSink& events,
           const std::atomic<bool>* cancel)
      : plan_(plan), rawDir_(std::move(rawDir)), events_(events), cancel_(cancel), queue_(16) {}

  void emit(const CaptureEvent& e) {
    if (!events_) return;
    std::lock_guard lock(eventMutex_);
    events_(e);
  }
  bool cancelled() const { return cancel_ && cancel_->load(); }

  // Reads the plan's frames from one source; pushes them and finally the device record.
  template <class SourceT, class ModeT>
  void runDevice(SourceT& source, const ModeT& mode, int plates, int frames) {
    RawDevice record;
    record.info = source.info();
    const int expected = plates + frames;
    int stored = 0;
    int backoff = plan_.retryBackoffMs;
    auto giveUp = [&](const std::string& why) {
      record.failed = true;
      record.error = why;
      emit({record.info.id, stored, expected, "failed: " + why});
    };
    auto transient = [&](const std::string& what) {
      ++record.retries;
      emit({record.info.id, stored, expected, "retry " + std::to_string(record.retries) + ": " + what});
      return record.retries <= plan_.retries;
    };
    auto open = [&]() -> Status {
      STATION_ASSIGN_OR_RETURN(record.calibration, source.configure(mode));
      return source.start();
    };
    Status opened = open();
    while (!opened && !cancelled()) {
      if (!transient("open: " + opened.error().toString())) break;
      (void)source.stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(backoff));
      backoff *= 2;
      opened = open();
    }
    if (!opened) {
      giveUp(opened.error().toString());
    } else {
      while (stored < expected && !cancelled()) {
        auto frame = source.read(plan_.timeoutMs);
        if (frame) {
          if (frame->status == FrameStatus::kCorrupt) {
            record.warnings.push_back("dropped corrupt frame " + std::to_string(frame->sequence));
            if (!transient("corrupt frame")) {
              giveUp("too many corrupt frames (" + std::to_string(record.retries) + ")");
              break;
            }
            continue;
          }
          const bool plate = stored < plates;
          const int index = plate ? stored : stored - plates;
          RawFrameEntry entry{frameFile(plate, index), frame->sequence, frame->sensorTimeNs,
                              frame->hostTimeNs,       frame->status,   plate};
          FrameItem item;
          item.path = rawDir_ / record.info.id / entry.file;
          if constexpr (std::is_same_v<SourceT, RangeSource>)
            item.pixels = std::move(frame->depth);
          else
            item.pixels = std::move(frame->rgb);
          queue_.push(std::move(item));
          record.frames.push_back(std::move(entry));
          ++stored;
          emit({record.info.id, stored, expected, ""});
          continue;
        }
        const Error& e = frame.error();
        if (e.code() == ErrorCode::kEndOfStream) {
          giveUp("the device ended its stream after " + std::to_string(stored) + " of " +
                 std::to_string(expected) + " frames");
          break;
        }
        if (!transient(e.toString())) {
          giveUp(e.toString() + " (after " + std::to_string(plan_.retries) + " retries)");
          break;
        }
        if (e.code() != ErrorCode::kTimeout) {
          // Disconnected or failed: re-open the device, keeping every frame already read.
          (void)source.stop();
          std::this_thread::sleep_for(std::chrono::milliseconds(backoff));
          backoff *= 2;
          if (Status again = open(); !again) {
            if (!transient("re-open: " + again.error().toString())) {
              giveUp(again.error().toString());
              break;
            }
          }
        }
      }
    }
    (void)source.stop();
    if (cancelled() && !record.failed && stored < expected) return;  // unfinished: redone on resume
    if (!record.failed) emit({record.info.id, stored, expected, "done"});
    queue_.push(DeviceDone{std::move(record)});
  }

  // The writer: stores frames, then each device's record after its frames.
  void writer() {
    while (auto item = queue_.pop()) {
      if (auto* f = std::get_if<FrameItem>(&*item)) {
        Status s = std::holds_alternative<DepthImage>(f->pixels)
                       ? writePng16(f->path, std::get<DepthImage>(f->pixels))
                       : writePng(f->path, std::get<ImageRgb8>(f->pixels));
        if (!s) recordWriteError(s.error().toString());
      } else {
        DeviceDone& done = std::get<DeviceDone>(*item);
        if (Status s = writeRawDevice(rawDir_, done.device); !s) recordWriteError(s.error().toString());
        std::lock_guard lock(resultMutex_);
        finished_[done.device.info.id] = std::move(done.device);
      }
    }
  }

  void recordWriteError(const std::string& message) {
    std::lock_guard lock(resultMutex_);
    if (writeError_.empty()) writeError_ = message;
  }

  BoundedQueue& queue() { return queue_; }
  std::map<std::string, RawDevice>& finished() { return finished_; }
  const std::string& writeError() const { return writeError_; }

 private:
  const CapturePlan& plan_;
  fs::path rawDir_;
  const CaptureEventSink& events_;
  const std::atomic<bool>* cancel_;
  BoundedQueue queue_;
  std::mutex eventMutex_, resultMutex_;
  std::map<std::string, RawDevice> finished_;
  std::string writeError_;
};

// The device block of `id` in capture.devices, or nullopt.
std::optional<Config> deviceBlock(const Config& config, const std::string& id) {
  for (std::size_t i = 0; i < config.size("capture.devices"); ++i) {
    Config item = config.item("capture.devices", i);
    if (item.getString("id") == id) return item;
  }
  return std::nullopt;
}

}  // namespace

Result<CaptureOutcome> runCapture(const Config& config, DeviceSources& sources, const CapturePlan& plan,
                                  const fs::path& rawDir, const std::vector<std::string>& skip,
                                  const CaptureEventSink& events, const std::atomic<bool>* cancel) {
  const std::set<std::string> done(skip.begin(), skip.end());
  std::vector<DeviceJob> jobs;
  std::vector<std::string> problems;
  std::vector<std::string> warnings;
  auto check = [&](auto& source, auto mode, const std::string& path) {
    const ModeCheck verdict = source.validate(mode);
    if (verdict.verdict == ModeVerdict::kInvalid)
      problems.push_back(path + ": mode not supported by " + source.info().id + ": " + verdict.reason);
    else if (verdict.verdict == ModeVerdict::kAdjusted)
      warnings.push_back(source.info().id + ": mode adjusted: " + verdict.reason);
    return mode;
  };
  for (auto& source : sources.ranges) {
    const auto block = deviceBlock(config, source->info().id);
    DeviceJob job{source->info().id, true, source.get(), nullptr, {}, {}};
    job.rangeMode = check(*source, block ? rangeModeFromConfig(*block) : RangeMode{},
                          "capture.devices[id=" + job.id + "]");
    if (!done.count(job.id)) jobs.push_back(job);
  }
  for (auto& source : sources.photos) {
    const auto block = deviceBlock(config, source->info().id);
    DeviceJob job{source->info().id, false, nullptr, source.get(), {}, {}};
    job.photoMode = check(*source, block ? photoModeFromConfig(*block) : PhotoMode{},
                          "capture.devices[id=" + job.id + "]");
    if (!done.count(job.id)) jobs.push_back(job);
  }
  if (!problems.empty()) {
    std::string message = "cannot capture: " + std::to_string(problems.size()) + " device mode problem(s):";
    for (const std::string& p : problems)
      message += "\n  " + p;
    return Error(ErrorCode::kInvalidArgument, message +
                                                  "\n(fix the modes in the config; `station devices` lists "
                                                  "what each device supports)");
  }
  if (plan.minRangeHeads > static_cast<int>(sources.ranges.size())) {
    return Error(ErrorCode::kInvalidArgument,
                 "capture.min_range_heads is " + std::to_string(plan.minRangeHeads) + " but only " +
                     std::to_string(sources.ranges.size()) + " range heads are configured");
  }

  Capturer capturer(plan, rawDir, events, cancel);
  std::thread writer([&] { capturer.writer(); });
  std::vector<std::thread> threads;
  threads.reserve(jobs.size());
  for (const DeviceJob& job : jobs) {
    threads.emplace_back([&capturer, &plan, job] {
      if (job.range)
        capturer.runDevice(*job.rangeSource, job.rangeMode, 0, plan.framesPerHead);
      else
        capturer.runDevice(*job.photoSource, job.photoMode, plan.plateFrames, plan.photosPerCamera);
    });
  }
  for (std::thread& t : threads)
    t.join();
  capturer.queue().close();
  writer.join();

  if (!capturer.writeError().empty())
    return Error(ErrorCode::kIo, "capture could not store a frame: " + capturer.writeError() +
                                     " (free disk space, then `station resume`)");
  if (cancel && cancel->load())
    return Error(ErrorCode::kCancelled, "capture cancelled; stored frames are kept");

  // Outcome over every device (already stored ones are read back).
  CaptureOutcome outcome;
  outcome.warnings = warnings;
  std::vector<std::string> deadRanges, deadCameras;
  auto collect = [&](const std::string& id, bool range) -> Status {
    RawDevice device;
    if (auto it = capturer.finished().find(id); it != capturer.finished().end()) {
      device = it->second;
    } else {
      STATION_ASSIGN_OR_RETURN(device, readRawDevice(rawDir / id / "device.json"));
    }
    // A failed device names its retries in its failure; only one that came through "recovered".
    if (device.failed) {
      const std::string retried =
          device.retries > 0 ? " after " + std::to_string(device.retries) + " retries" : "";
      (range ? deadRanges : deadCameras).push_back(id + retried + " (" + device.error + ")");
    } else {
      (range ? outcome.workingRangeHeads : outcome.workingCameras)++;
      if (device.retries > 0)
        outcome.warnings.push_back(id + ": recovered from " + std::to_string(device.retries) +
                                   " transient error(s)");
    }
    outcome.devices.push_back(std::move(device));
    return {};
  };
  for (auto& s : sources.ranges)
    STATION_TRY(collect(s->info().id, true));
  for (auto& s : sources.photos)
    STATION_TRY(collect(s->info().id, false));
  for (const std::string& d : deadRanges)
    outcome.warnings.push_back("range head failed: " + d);
  for (const std::string& d : deadCameras)
    outcome.warnings.push_back("camera failed: " + d);

  std::string fatal;
  if (outcome.workingRangeHeads < plan.minRangeHeads) {
    fatal = "only " + std::to_string(outcome.workingRangeHeads) + " range head(s) worked, the plan needs " +
            std::to_string(plan.minRangeHeads) + " (capture.min_range_heads)";
  } else if (plan.requireAllCameras && !deadCameras.empty()) {
    fatal = "a camera failed and capture.require_all_cameras is true";
  }
  if (!fatal.empty()) {
    for (const std::string& d : deadRanges)
      fatal += "\n  range head " + d;
    for (const std::string& d : deadCameras)
      fatal += "\n  camera " + d;
    return Error(ErrorCode::kDisconnected,
                 "capture failed: " + fatal +
                     "\n(check the devices' cables and power, then `station resume`: "
                     "devices already captured are kept)");
  }
  return outcome;
}

}  // namespace station::acquisition
