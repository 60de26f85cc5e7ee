#include "tests/drivers/fixtures.h"

#include <fstream>
#include <iterator>

namespace station::testing {

RangeMode smallRangeMode() {
  return RangeMode{32, 24, 30.0, 0.3, 4.0};
}
PhotoMode smallPhotoMode() {
  return PhotoMode{24, 16};
}

Calibration testCalibration(int width, int height, double depthScaleMetres) {
  Calibration c;
  c.camera = CameraModel::fromFov(width, height, 60.0);
  c.camera.k1 = -0.12;
  c.camera.k2 = 0.03;
  c.camera.p1 = 1e-4;
  c.camera.lookAt(Eigen::Vector3d(0.1, 1.2, 2.0), Eigen::Vector3d(0, 1.0, 0));
  c.depthScaleMetres = depthScaleMetres;
  return c;
}

DeviceInfo testInfo(const std::string& id, DeviceKind kind) {
  return DeviceInfo{id, "test-generator", "TG-1", "SN0042", "1.2.3", kind};
}

std::vector<RangeFrame> makeRangeFrames(const std::string& id, const RangeMode& mode, int count,
                                        std::uint64_t firstSequence, std::int64_t startNs,
                                        std::int64_t periodNs) {
  std::vector<RangeFrame> frames;
  for (int i = 0; i < count; ++i) {
    RangeFrame f;
    f.deviceId = id;
    f.sequence = firstSequence + static_cast<std::uint64_t>(i);
    f.sensorTimeNs = startNs + i * periodNs;
    f.hostTimeNs = startNs + i * periodNs + 250'000;
    f.status = FrameStatus::kOk;
    f.depth = DepthImage(mode.width, mode.height, 1);
    for (int y = 0; y < mode.height; ++y) {
      for (int x = 0; x < mode.width; ++x) {
        // A tilted plane with a hole that moves with the sequence number.
        const bool hole = (x + y + i) % 7 == 0;
        f.depth.at(x, y) = hole ? 0 : static_cast<std::uint16_t>(1500 + 10 * x + 3 * y + i);
      }
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

std::vector<PhotoFrame> makePhotoFrames(const std::string& id, const PhotoMode& mode, int count,
                                        std::uint64_t firstSequence, std::int64_t startNs,
                                        std::int64_t periodNs) {
  std::vector<PhotoFrame> frames;
  for (int i = 0; i < count; ++i) {
    PhotoFrame f;
    f.deviceId = id;
    f.sequence = firstSequence + static_cast<std::uint64_t>(i);
    f.sensorTimeNs = startNs + i * periodNs;
    f.hostTimeNs = startNs + i * periodNs + 400'000;
    f.rgb = ImageRgb8(mode.width, mode.height, 3);
    for (int y = 0; y < mode.height; ++y) {
      for (int x = 0; x < mode.width; ++x) {
        f.rgb.at(x, y, 0) = static_cast<std::uint8_t>(x * 9 + i);
        f.rgb.at(x, y, 1) = static_cast<std::uint8_t>(y * 13);
        f.rgb.at(x, y, 2) = static_cast<std::uint8_t>((x * y + i) & 0xff);
      }
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

namespace {

template <class ModeT, class FrameT>
Status writeScript(const std::filesystem::path& path, const DeviceInfo& info, const ModeT& mode,
                   const RecordingScript<FrameT>& script, const RecordingWriterOptions& options) {
  STATION_ASSIGN_OR_RETURN(RecordingWriter writer, RecordingWriter::create(path, info, options));
  STATION_TRY(writer.writeConfig(mode, testCalibration(mode.width, mode.height)));
  const std::int64_t startNs = script.frames.empty() ? 0 : script.frames.front().hostTimeNs - 1'000'000;
  STATION_TRY(writer.writeStart(startNs));
  std::int64_t lastNs = startNs;
  for (const FrameT& f : script.frames) {
    STATION_TRY(writer.writeFrame(f));
    lastNs = f.hostTimeNs;
  }
  for (const Error& e : script.afterFrames) {
    lastNs += 1'000'000;
    STATION_TRY(writer.writeEvent(e, lastNs));
  }
  for (const FrameT& f : script.afterEvents)
    STATION_TRY(writer.writeFrame(f));
  return writer.close();
}

}  // namespace

Status writeRecording(const std::filesystem::path& path, const DeviceInfo& info, const RangeMode& mode,
                      const RecordingScript<RangeFrame>& script, const RecordingWriterOptions& options) {
  return writeScript(path, info, mode, script, options);
}

Status writeRecording(const std::filesystem::path& path, const DeviceInfo& info, const PhotoMode& mode,
                      const RecordingScript<PhotoFrame>& script, const RecordingWriterOptions& options) {
  return writeScript(path, info, mode, script, options);
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void spit(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace station::testing
