#include "drivers/api/registry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace station {

ConfigSchema driverSchema() {
  ConfigSchema s;
  s.add({"capture.devices[].id",
         ConfigType::kString,
         "",
         -INFINITY,
         INFINITY,
         {},
         "",
         "unique device name, used in frames, files and logs",
         true});
  s.add({"capture.devices[].driver",
         ConfigType::kString,
         "",
         -INFINITY,
         INFINITY,
         {},
         "",
         "registered driver that builds the device (sim, replay, v4l2, ...)",
         true});
  s.add({"capture.devices[].kind",
         ConfigType::kEnum,
         "",
         -INFINITY,
         INFINITY,
         {"range", "photo"},
         "",
         "range head (depth) or camera (colour)",
         true});
  s.addInt("capture.devices[].width", 640, 1, 16384, "px", "image width asked for");
  s.addInt("capture.devices[].height", 480, 1, 16384, "px", "image height asked for");
  s.addDouble("capture.devices[].fps", 30.0, 0.1, 1000.0, "Hz", "frame rate asked for (range heads)");
  s.addDouble("capture.devices[].minRangeM", 0.2, 0.0, 100.0, "m", "nearest distance reported (range heads)");
  s.addDouble("capture.devices[].maxRangeM", 5.0, 0.01, 100.0, "m",
              "farthest distance reported (range heads)");
  return s;
}

RangeMode rangeModeFromConfig(const Config& device) {
  RangeMode mode;
  mode.width = static_cast<int>(device.getInt("width"));
  mode.height = static_cast<int>(device.getInt("height"));
  mode.fps = device.getDouble("fps");
  mode.minRangeM = device.getDouble("minRangeM");
  mode.maxRangeM = device.getDouble("maxRangeM");
  return mode;
}

PhotoMode photoModeFromConfig(const Config& device) {
  PhotoMode mode;
  mode.width = static_cast<int>(device.getInt("width"));
  mode.height = static_cast<int>(device.getInt("height"));
  return mode;
}

namespace {

template <class Factory>
Status addFactory(std::map<std::string, Factory>& table, const std::string& name, Factory factory,
                  const char* kind) {
  if (name.empty()) return Error(ErrorCode::kInvalidArgument, std::string("empty ") + kind + " driver name");
  if (!factory) {
    return Error(ErrorCode::kInvalidArgument, std::string(kind) + " driver '" + name + "' has no factory");
  }
  if (!table.emplace(name, std::move(factory)).second) {
    return Error(ErrorCode::kInvalidArgument,
                 std::string(kind) + " driver '" + name + "' is already registered");
  }
  return ok();
}

template <class Factory>
std::vector<std::string> namesOf(const std::map<std::string, Factory>& table) {
  std::vector<std::string> names;
  for (const auto& [name, factory] : table)
    names.push_back(name);
  return names;
}

// "unknown range driver 'sin' at capture.devices[0].driver; did you mean 'sim'? (known: replay, sim)"
Error unknownDriver(const std::string& name, const std::string& keyPath, const char* kind,
                    const std::vector<std::string>& known, const std::vector<std::string>& otherKind) {
  std::string message = keyPath + ".driver: unknown " + kind + " driver '" + name + "'";
  if (std::find(otherKind.begin(), otherKind.end(), name) != otherKind.end()) {
    message += " (it exists for the other kind: check " + keyPath + ".kind)";
  } else {
    std::string best;
    std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
    for (const std::string& candidate : known) {
      const std::size_t d = editDistance(name, candidate);
      if (d < bestDistance) {
        bestDistance = d;
        best = candidate;
      }
    }
    if (!best.empty() && bestDistance <= std::max<std::size_t>(2, name.size() / 3)) {
      message += "; did you mean '" + best + "'?";
    }
  }
  std::string list;
  for (const std::string& n : known)
    list += (list.empty() ? "" : ", ") + n;
  message += " (known: " + (list.empty() ? std::string("none") : list) + ")";
  return Error(ErrorCode::kNotFound, message);
}

template <class SourceT, class Factory>
Result<std::unique_ptr<SourceT>> make(const std::map<std::string, Factory>& table, const Config& device,
                                      const std::string& keyPath, const char* kind,
                                      const std::vector<std::string>& otherKind) {
  const std::string driver = device.getString("driver");
  auto it = table.find(driver);
  if (it == table.end()) return unknownDriver(driver, keyPath, kind, namesOf(table), otherKind);
  const std::string id = device.getString("id");
  Result<std::unique_ptr<SourceT>> source = it->second(device);
  if (!source) return source.error().withContext(keyPath + " (" + id + ", driver " + driver + ")");
  if (!*source) {
    return Error(ErrorCode::kInternal, keyPath + ": driver '" + driver + "' returned no source and no error");
  }
  if ((*source)->info().id != id) {
    return Error(ErrorCode::kInternal, keyPath + ": driver '" + driver + "' built device '" +
                                           (*source)->info().id + "' instead of '" + id + "'");
  }
  return source;
}

}  // namespace

Status DriverRegistry::addRange(const std::string& name, RangeFactory factory) {
  return addFactory(range_, name, std::move(factory), "range");
}

Status DriverRegistry::addPhoto(const std::string& name, PhotoFactory factory) {
  return addFactory(photo_, name, std::move(factory), "photo");
}

std::vector<std::string> DriverRegistry::rangeDrivers() const {
  return namesOf(range_);
}
std::vector<std::string> DriverRegistry::photoDrivers() const {
  return namesOf(photo_);
}

Result<std::unique_ptr<RangeSource>> DriverRegistry::makeRange(const Config& device,
                                                               const std::string& keyPath) const {
  return make<RangeSource>(range_, device, keyPath, "range", photoDrivers());
}

Result<std::unique_ptr<PhotoSource>> DriverRegistry::makePhoto(const Config& device,
                                                               const std::string& keyPath) const {
  return make<PhotoSource>(photo_, device, keyPath, "photo", rangeDrivers());
}

Result<DeviceSources> DriverRegistry::makeAll(const Config& config) const {
  DeviceSources sources;
  std::string problems;
  std::set<std::string> ids;
  const std::size_t count = config.size("capture.devices");
  for (std::size_t i = 0; i < count; ++i) {
    const std::string keyPath = "capture.devices[" + std::to_string(i) + "]";
    const Config device = config.item("capture.devices", i);
    const std::string id = device.getString("id");
    if (!ids.insert(id).second) {
      problems += (problems.empty() ? "" : "\n") + keyPath + ".id: '" + id + "' is used by an earlier device";
      continue;
    }
    const std::string kind = device.getString("kind");
    if (kind == "photo") {
      auto source = makePhoto(device, keyPath);
      if (source)
        sources.photos.push_back(std::move(*source));
      else
        problems += (problems.empty() ? "" : "\n") + source.error().toString();
    } else {
      auto source = makeRange(device, keyPath);
      if (source)
        sources.ranges.push_back(std::move(*source));
      else
        problems += (problems.empty() ? "" : "\n") + source.error().toString();
    }
  }
  if (!problems.empty()) {
    return Error(ErrorCode::kInvalidArgument, config.name() + ": cannot build the devices:\n" + problems);
  }
  return sources;
}

}  // namespace station
