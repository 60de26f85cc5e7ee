#pragma once
// The driver contract suite: parameterised GoogleTest suites every source adapter must pass (libcamera's
// lc-compliance). An adapter provides a factory that builds a fresh source for a scenario and says which
// scenarios it can produce; the suite skips the others with a message.
//
// Use (in a test file of the adapter, linking station_driver_contract):
//   station::contract::RangeContractAdapter sim{"Sim", {kinds...}, mode, adjustable, factory};
//   INSTANTIATE_TEST_SUITE_P(Sim, RangeContractTest, ::testing::Values(sim),
//   station::contract::AdapterName());

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "drivers/api/source.h"

namespace station::contract {

// What the suite asks a freshly made source to do once configured with the adapter's mode and started.
enum class ScenarioKind {
  kNormal,             // deliver at least `frames` frames, each within kReadTimeoutMs
  kTimeout,            // deliver `frames` frames, then a read(timeoutMs) returns kTimeout
  kDisconnectAfterN,   // deliver `frames` frames, then a read returns kDisconnected
  kEndOfStreamAfterN,  // deliver `frames` frames, then every read returns kEndOfStream
};

// Short name ("normal", "timeout", "disconnect-after-n", "end-of-stream-after-n").
const char* scenarioName(ScenarioKind kind);

// One request to the adapter's factory.
struct ContractScenario {
  ScenarioKind kind = ScenarioKind::kNormal;
  int frames = 0;       // N: frames to deliver before the event (kNormal: at least this many), >= 0
  int timeoutMs = 300;  // kTimeout: the timeout the suite passes to the read that must time out, ms
};

// Timeout of every read that must deliver a frame, ms (generous: real devices and sanitizers are slow).
inline constexpr int kReadTimeoutMs = 5000;

// What an adapter gives the suite. SourceT is RangeSource or PhotoSource.
template <class SourceT>
struct ContractAdapter {
  using Mode = typename SourceT::Mode;
  std::string name;                     // test-name suffix: letters, digits and underscores only
  std::vector<ScenarioKind> supported;  // scenarios makeSource can produce (others are skipped)
  Mode mode;                            // a mode the device supports exactly (validate says Valid)
  std::optional<Mode> unsupportedMode;  // a mode validate() answers Adjusted; nullopt skips that test
  // A fresh Idle source for the scenario (called once per test, sometimes more).
  std::function<Result<std::unique_ptr<SourceT>>(const ContractScenario&)> makeSource;

  bool supports(ScenarioKind kind) const;
};

using RangeContractAdapter = ContractAdapter<RangeSource>;
using PhotoContractAdapter = ContractAdapter<PhotoSource>;

// The suites; instantiate with INSTANTIATE_TEST_SUITE_P(<Adapter>, RangeContractTest, Values(adapter),
// AdapterName()).
class RangeContractTest : public ::testing::TestWithParam<RangeContractAdapter> {};
class PhotoContractTest : public ::testing::TestWithParam<PhotoContractAdapter> {};

// Test-name generator for INSTANTIATE_TEST_SUITE_P: the adapter's name.
struct AdapterName {
  template <class Adapter>
  std::string operator()(const ::testing::TestParamInfo<Adapter>& info) const {
    return info.param.name;
  }
};

}  // namespace station::contract
