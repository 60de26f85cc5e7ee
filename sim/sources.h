#pragma once
// The `sim` driver: range heads and photo cameras of a SimBooth behind the drivers/api interfaces, with
// scripted faults. Registered explicitly with registerSimDrivers().

#include <functional>
#include <memory>

#include "core/config.h"
#include "drivers/api/registry.h"
#include "drivers/api/source.h"
#include "sim/booth.h"
#include "sim/faults.h"

namespace station::sim {

// Gives the booth every sim device shares (built on first use).
using SimBoothProvider = std::function<Result<std::shared_ptr<const SimBooth>>()>;

// A provider that builds the booth from options once, on first call, and then returns the same booth.
SimBoothProvider lazyBooth(SimOptions options);

// Device-block keys of the sim driver: capture.devices[].sim.head and the fault keys.
ConfigSchema simDriverSchema();

// Faults of one device block (capture.devices[i] view); errors name the key.
Result<FaultOptions> faultOptionsFromConfig(const Config& device);

// A simulated range head: frame k of a run is booth.rangeFrame(head, k), gated by the mode's range.
class SimRangeSource : public RangeSource {
 public:
  SimRangeSource(DeviceInfo info, std::shared_ptr<const SimBooth> booth, std::size_t head,
                 FaultOptions faults);
  ~SimRangeSource() override;

 private:
  ModeCheck doValidate(RangeMode& mode) const override;
  Result<Calibration> doConfigure(const RangeMode& mode) override;
  Status doStart() override;
  Result<RangeFrame> doRead(int timeoutMs) override;
  void doStop() override;

  std::shared_ptr<const SimBooth> booth_;
  std::size_t head_;
  FaultInjector faults_;
  RangeMode mode_;
  std::uint64_t sequence_ = 0;
};

// A simulated camera: every frame is the booth's photo of that camera. The first `plateFrames` frames of
// each run show the empty booth (the visitor steps in after the background plate is taken).
class SimPhotoSource : public PhotoSource {
 public:
  SimPhotoSource(DeviceInfo info, std::shared_ptr<const SimBooth> booth, std::size_t photo,
                 FaultOptions faults, int plateFrames = 0);
  ~SimPhotoSource() override;

 private:
  ModeCheck doValidate(PhotoMode& mode) const override;
  Result<Calibration> doConfigure(const PhotoMode& mode) override;
  Status doStart() override;
  Result<PhotoFrame> doRead(int timeoutMs) override;
  void doStop() override;

  std::shared_ptr<const SimBooth> booth_;
  std::size_t photo_;
  FaultInjector faults_;
  int plateFrames_ = 0;
  std::uint64_t sequence_ = 0;
};

// Registers the range and photo driver "sim"; devices name their rig head / camera with sim.head (default:
// the device id).
Status registerSimDrivers(DriverRegistry& registry, SimBoothProvider booth);

}  // namespace station::sim
