// The capture stage: every configured device through the registry, the capture plan, raw frames and
// calibration on disk, and (simulated booths) the ground truth.
#include <map>
#include <mutex>

#include "acquisition/capture/capture.h"
#include "core/fs.h"
#include "drivers/record/recording_source.h"
#include "sim/truth.h"
#include "station/devices.h"
#include "station/pipeline.h"

namespace station {

namespace fs = std::filesystem;
using nlohmann::json;

Result<json> runCaptureStage(const StageContext& context) {
  const Config& config = context.config.config;
  STATION_ASSIGN_OR_RETURN(std::unique_ptr<StationDrivers> drivers, makeStationDrivers(context.config));
  // A scanner's file alone (scan_import.path, no device): nothing to capture; the fit stage renders views of
  // the scan for photo-cloning.
  const bool scanFileOnly = !config.getString("scan_import.path").empty();
  if (config.size("capture.devices") == 0 && !scanFileOnly) {
    return Error(ErrorCode::kInvalidArgument,
                 "capture.devices is empty and there is no sim section: list the booth's devices (see "
                 "config/README.md), or give a scanner's file as scan_import.path");
  }
  STATION_ASSIGN_OR_RETURN(DeviceSources sources, drivers->registry.makeAll(config));
  if (config.getBool("capture.record")) {
    // Every stream also goes to recordings/<id>.rec, which the replay driver plays back later.
    const fs::path dir = context.layout.dir / "recordings";
    for (auto& s : sources.ranges) {
      const std::string id = s->info().id;
      STATION_ASSIGN_OR_RETURN(auto recorded,
                               RecordingSource<RangeSource>::create(std::move(s), dir / (id + ".rec")));
      s = std::move(recorded);
    }
    for (auto& s : sources.photos) {
      const std::string id = s->info().id;
      STATION_ASSIGN_OR_RETURN(auto recorded,
                               RecordingSource<PhotoSource>::create(std::move(s), dir / (id + ".rec")));
      s = std::move(recorded);
    }
  }
  const acquisition::CapturePlan plan = acquisition::capturePlanFromConfig(config);
  {
    std::error_code ec;  // raw/ exists even when there is no device (a scanner's file alone)
    fs::create_directories(context.layout.raw(), ec);
    if (ec) return Error(ErrorCode::kIo, context.layout.raw().string() + ": cannot create: " + ec.message());
  }

  // Devices stored completely by an earlier, interrupted run are kept as they are.
  std::vector<std::string> skip;
  if (auto stored = acquisition::loadRawCapture(context.layout.raw())) {
    for (const acquisition::RawDevice& d : *stored)
      if (!d.failed) skip.push_back(d.info.id);
  }
  if (!skip.empty())
    context.note("capture", "kept " + std::to_string(skip.size()) + " devices captured earlier");

  const double expected =
      static_cast<double>(sources.ranges.size() * plan.framesPerHead +
                          sources.photos.size() * (plan.plateFrames + plan.photosPerCamera));
  std::mutex mutex;
  std::map<std::string, int> done;
  auto events = [&](const acquisition::CaptureEvent& e) {
    std::lock_guard lock(mutex);
    done[e.device] = e.done;
    double total = 0;
    for (const auto& [id, n] : done)
      total += n;
    if (!e.message.empty() && e.message != "done") {
      context.progress.event({"warning", "capture", e.device, total, expected, e.device + ": " + e.message});
    } else {
      context.progress.event({"progress", "capture", e.device, total, expected, ""});
    }
  };
  STATION_ASSIGN_OR_RETURN(
      const acquisition::CaptureOutcome outcome,
      acquisition::runCapture(config, sources, plan, context.layout.raw(), skip, events, context.cancel));
  for (const std::string& w : outcome.warnings)
    context.warn("capture", w);

  json calibration = json::object();
  json devices = json::array();
  for (const acquisition::RawDevice& d : outcome.devices) {
    if (!d.failed) calibration[d.info.id] = json::parse(acquisition::calibrationToJson(d.calibration));
    devices.push_back({{"id", d.info.id},
                       {"kind", d.info.kind == DeviceKind::kRange ? "range" : "photo"},
                       {"driver", d.info.driver},
                       {"model", d.info.model},
                       {"serial", d.info.serial},
                       {"frames", d.frames.size()},
                       {"retries", d.retries},
                       {"failed", d.failed},
                       {"error", d.error},
                       {"warnings", d.warnings}});
  }
  STATION_TRY(writeFileAtomic(context.layout.calibration(), calibration.dump(2) + "\n"));

  bool truth = false;
  if (drivers->simBooth && config.getBool("session.truth")) {
    STATION_ASSIGN_OR_RETURN(const std::shared_ptr<const sim::SimBooth> booth, drivers->simBooth());
    STATION_TRY(sim::writeTruth(*booth, context.layout.truth()));
    truth = true;
  }
  return json{{"message", std::to_string(outcome.workingRangeHeads) + " range heads and " +
                              std::to_string(outcome.workingCameras) + " cameras captured"},
              {"devices", devices},
              {"working_range_heads", outcome.workingRangeHeads},
              {"working_cameras", outcome.workingCameras},
              {"warnings", outcome.warnings},
              {"truth", truth}};
}

}  // namespace station
