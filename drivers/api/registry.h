#pragma once
// DriverRegistry: builds sources from the config's device blocks (capture.devices[]). Drivers are added
// explicitly by the program that knows them (station/), never by static self-registration.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/result.h"
#include "drivers/api/source.h"

namespace station {

// Builds a range source from one device block (a Config item view: getString("id"), getInt("width"), ...).
using RangeFactory = std::function<Result<std::unique_ptr<RangeSource>>(const Config& device)>;
// Builds a photo source from one device block.
using PhotoFactory = std::function<Result<std::unique_ptr<PhotoSource>>(const Config& device)>;

// Config keys owned by drivers/api under capture.devices[]: id, driver, kind, width, height, fps, minRangeM,
// maxRangeM. Drivers merge their own keys (e.g. capture.devices[].sim.*) into the program's schema.
ConfigSchema driverSchema();

// The mode asked for by a device block (width, height, fps, minRangeM, maxRangeM keys).
RangeMode rangeModeFromConfig(const Config& device);
// The mode asked for by a device block (width, height keys).
PhotoMode photoModeFromConfig(const Config& device);

// Every source built from a config, in config order per kind.
struct DeviceSources {
  std::vector<std::unique_ptr<RangeSource>> ranges;  // kind: range
  std::vector<std::unique_ptr<PhotoSource>> photos;  // kind: photo
};

// Named factories for range and photo drivers.
class DriverRegistry {
 public:
  // Adds a range driver; kInvalidArgument if the name is empty or already taken for range sources.
  Status addRange(const std::string& name, RangeFactory factory);
  // Adds a photo driver; kInvalidArgument if the name is empty or already taken for photo sources.
  Status addPhoto(const std::string& name, PhotoFactory factory);

  // Registered names, sorted.
  std::vector<std::string> rangeDrivers() const;
  std::vector<std::string> photoDrivers() const;

  // Builds the range source of one device block; keyPath names the block in messages
  // ("capture.devices[2]"). Unknown driver: kNotFound naming keyPath.driver with a did-you-mean.
  Result<std::unique_ptr<RangeSource>> makeRange(const Config& device, const std::string& keyPath) const;
  // Builds the photo source of one device block, as makeRange.
  Result<std::unique_ptr<PhotoSource>> makePhoto(const Config& device, const std::string& keyPath) const;
  // Builds every device of capture.devices (by its kind). Checks ids are unique. Reports every problem at
  // once (one per line); on any problem nothing is returned.
  Result<DeviceSources> makeAll(const Config& config) const;

 private:
  std::map<std::string, RangeFactory> range_;
  std::map<std::string, PhotoFactory> photo_;
};

}  // namespace station
