#include "acquisition/store/raw_store.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <system_error>

#include "core/camera_json.h"
#include "core/fs.h"

namespace station::acquisition {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json calibrationJson(const Calibration& calibration) {
  return {{"camera", cameraToJson(calibration.camera)}, {"depth_scale_m", calibration.depthScaleMetres}};
}

Calibration calibrationFrom(const json& j) {
  Calibration c;
  c.camera = cameraFromJson(j.at("camera"));
  c.depthScaleMetres = j.at("depth_scale_m").get<double>();
  return c;
}

const char* statusName(FrameStatus s) {
  switch (s) {
    case FrameStatus::kOk:
      return "ok";
    case FrameStatus::kPartial:
      return "partial";
    case FrameStatus::kCorrupt:
      return "corrupt";
  }
  return "ok";
}

FrameStatus statusFrom(const std::string& s) {
  if (s == "partial") return FrameStatus::kPartial;
  if (s == "corrupt") return FrameStatus::kCorrupt;
  return FrameStatus::kOk;
}

}  // namespace

const RawFrameEntry* RawDevice::firstPlate() const {
  for (const RawFrameEntry& f : frames)
    if (f.plate) return &f;
  return nullptr;
}

const RawFrameEntry* RawDevice::lastShot() const {
  for (auto it = frames.rbegin(); it != frames.rend(); ++it)
    if (!it->plate) return &*it;
  return nullptr;
}

std::string calibrationToJson(const Calibration& calibration) {
  return calibrationJson(calibration).dump(2);
}

Result<Calibration> calibrationFromJson(const std::string& text, const std::string& name) {
  try {
    Calibration c = calibrationFrom(json::parse(text));
    if (Status valid = c.camera.validate(); !valid) return valid.error().withContext(name);
    return c;
  } catch (const std::exception& e) {
    return Error(ErrorCode::kParse, name + ": not a calibration: " + e.what());
  }
}

Status writeRawDevice(const fs::path& rawDir, const RawDevice& d) {
  json frames = json::array();
  for (const RawFrameEntry& f : d.frames) {
    frames.push_back({{"file", f.file},
                      {"sequence", f.sequence},
                      {"sensor_time_ns", f.sensorTimeNs},
                      {"host_time_ns", f.hostTimeNs},
                      {"status", statusName(f.status)},
                      {"plate", f.plate}});
  }
  const json j = {{"id", d.info.id},
                  {"kind", d.info.kind == DeviceKind::kRange ? "range" : "photo"},
                  {"driver", d.info.driver},
                  {"model", d.info.model},
                  {"serial", d.info.serial},
                  {"firmware", d.info.firmware},
                  {"calibration", calibrationJson(d.calibration)},
                  {"frames", frames},
                  {"failed", d.failed},
                  {"error", d.error},
                  {"retries", d.retries},
                  {"warnings", d.warnings}};
  return writeFileAtomic(rawDir / d.info.id / "device.json", j.dump(2) + "\n");
}

Result<RawDevice> readRawDevice(const fs::path& path) {
  STATION_ASSIGN_OR_RETURN(const std::string text, readFile(path));
  try {
    const json j = json::parse(text);
    RawDevice d;
    d.info.id = j.at("id").get<std::string>();
    d.info.kind = j.at("kind").get<std::string>() == "range" ? DeviceKind::kRange : DeviceKind::kPhoto;
    d.info.driver = j.value("driver", "");
    d.info.model = j.value("model", "");
    d.info.serial = j.value("serial", "");
    d.info.firmware = j.value("firmware", "");
    if (j.contains("calibration")) d.calibration = calibrationFrom(j.at("calibration"));
    for (const json& f : j.at("frames")) {
      RawFrameEntry e;
      e.file = f.at("file").get<std::string>();
      if (e.file.find('/') != std::string::npos || e.file.find("..") != std::string::npos)
        return Error(ErrorCode::kParse,
                     path.string() + ": frame file '" + e.file + "' is not a plain file name");
      e.sequence = f.at("sequence").get<std::uint64_t>();
      e.sensorTimeNs = f.at("sensor_time_ns").get<std::int64_t>();
      e.hostTimeNs = f.at("host_time_ns").get<std::int64_t>();
      e.status = statusFrom(f.value("status", "ok"));
      e.plate = f.value("plate", false);
      d.frames.push_back(std::move(e));
    }
    d.failed = j.value("failed", false);
    d.error = j.value("error", "");
    d.retries = j.value("retries", 0);
    d.warnings = j.value("warnings", std::vector<std::string>{});
    d.dir = path.parent_path();
    return d;
  } catch (const std::exception& e) {
    return Error(ErrorCode::kParse,
                 path.string() + ": malformed device record: " + e.what() +
                     " (delete the device folder and run `station resume` to capture it again)");
  }
}

Result<std::vector<RawDevice>> loadRawCapture(const fs::path& rawDir) {
  std::error_code ec;
  if (!fs::is_directory(rawDir, ec))
    return Error(ErrorCode::kNotFound, "no raw capture folder " + rawDir.string());
  std::vector<RawDevice> out;
  for (const fs::directory_entry& entry : fs::directory_iterator(rawDir, ec)) {
    if (!entry.is_directory()) continue;
    const fs::path record = entry.path() / "device.json";
    if (!fs::exists(record)) continue;
    STATION_ASSIGN_OR_RETURN(RawDevice d, readRawDevice(record));
    out.push_back(std::move(d));
  }
  if (ec) return Error(ErrorCode::kIo, "cannot list " + rawDir.string() + ": " + ec.message());
  std::sort(out.begin(), out.end(),
            [](const RawDevice& a, const RawDevice& b) { return a.info.id < b.info.id; });
  return out;
}

Result<DepthImage> readRawDepth(const RawDevice& device, const RawFrameEntry& entry) {
  return readPng16(device.dir / entry.file);
}

Result<ImageRgb8> readRawPhoto(const RawDevice& device, const RawFrameEntry& entry) {
  return readImage8(device.dir / entry.file);
}

}  // namespace station::acquisition
