#pragma once
// Recording files: everything one source delivered (device info, modes + calibrations, frames, timeouts,
// disconnects, end of stream) in one versioned, length-checked, CRC-protected binary file.
//
// Format, version 1. All integers little-endian; doubles IEEE-754 binary64 little-endian.
//   file    := magic[8] = 89 'S' 'R' 'E' 'C' 0D 0A 1A, u32 version (= 1), u32 flags (= 0), record*
//   record  := u32 type, u32 payloadLength, payload[payloadLength], u32 crc32 (zlib CRC-32 of type,
//              payloadLength and payload bytes)
//   string  := u32 length (<= 4096), bytes (UTF-8)
//   types:
//     1 DeviceInfo  u8 kind (0 range, 1 photo), string id, driver, model, serial, firmware. Exactly once,
//     first. 2 Config      u8 kind; mode: i32 width, i32 height, and for range f64 fps, minRangeM, maxRangeM;
//                   calibration: i32 width, i32 height, f64 fx fy cx cy k1 k2 p1 p2 k3,
//                   f64[12] worldFromSensor rows 0..2 of the 4x4 matrix (row-major), f64 depthScaleMetres.
//     3 Start       i64 hostTimeNs: start() was called (a new run: counters may restart).
//     4 Frame       string deviceId, u64 sequence, i64 sensorTimeNs, i64 hostTimeNs, u8 status (0 ok,
//                   1 partial, 2 corrupt), u8 format (1 depth u16, 2 rgb8), u8 compression (0 none, 1 zlib),
//                   u8 reserved (0), i32 width, i32 height, u32 dataLength, data[dataLength]: the pixels
//                   row-major (depth as u16 LE), raw or zlib-deflated.
//     5 Event       string code (errorCodeName: "timeout", "disconnected", "end-of-stream", ...),
//                   string message, i64 hostTimeNs: a read() that returned this error.
//     6 End         u64 frameCount: the recording was closed cleanly; nothing may follow.
// A file under its final name is always complete: the writer writes "<path>.partial", fsyncs it and renames
// it over <path> on close(); a crash leaves at most a .partial file. A file without End is reported
// truncated.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/result.h"
#include "drivers/api/device.h"
#include "drivers/api/frame.h"
#include "drivers/api/mode.h"

namespace station {

// The format version this build writes and reads.
inline constexpr std::uint32_t kRecordingVersion = 1;

// How the writer stores pixels (always lossless).
struct RecordingWriterOptions {
  bool compressDepth = true;    // zlib-deflate depth images
  bool compressPhotos = false;  // zlib-deflate colour images (slow for little gain on camera noise)
  int zlibLevel = 1;            // zlib level, 1 (fast) .. 9 (small)
};

// Writes one recording. Not thread-safe. Movable, not copyable.
class RecordingWriter {
 public:
  // Opens "<path>.partial" for writing and writes the file header and the DeviceInfo record.
  static Result<RecordingWriter> create(const std::filesystem::path& path, const DeviceInfo& info,
                                        const RecordingWriterOptions& options = {});
  RecordingWriter(RecordingWriter&& other) noexcept;
  RecordingWriter& operator=(RecordingWriter&& other) noexcept;
  // Without close(), removes the .partial file: an unfinished recording never appears under its name.
  ~RecordingWriter();

  // A Config record: the mode a source was configured with and the calibration it returned.
  Status writeConfig(const RangeMode& mode, const Calibration& calibration);
  Status writeConfig(const PhotoMode& mode, const Calibration& calibration);
  // A Start record at host time hostTimeNs.
  Status writeStart(std::int64_t hostTimeNs);
  // A Frame record (kind must match the device kind).
  Status writeFrame(const RangeFrame& frame);
  Status writeFrame(const PhotoFrame& frame);
  // An Event record: a read() that returned `event` at host time hostTimeNs.
  Status writeEvent(const Error& event, std::int64_t hostTimeNs);
  // Writes End, flushes, fsyncs, renames to the final path and fsyncs the directory. Idempotent.
  Status close();

  const std::filesystem::path& path() const { return path_; }
  std::uint64_t frameCount() const { return frameCount_; }

 private:
  RecordingWriter() = default;
  Status writeRecord(std::uint32_t type, const std::string& payload);
  // One frame record: header, pixel format, compression flag, size, then the (optionally deflated) pixels.
  Status writeFrameRecord(const FrameHeader& header, std::uint8_t pixelFormat, int width, int height,
                          bool compress, std::string raw);
  void discard();

  std::filesystem::path path_;     // final name
  std::filesystem::path partial_;  // name while writing
  int fd_ = -1;
  DeviceInfo info_;
  RecordingWriterOptions options_;
  std::uint64_t frameCount_ = 0;
  bool closed_ = false;
};

// Bounds that keep a hostile file from making the reader allocate or work without limit.
struct RecordingLimits {
  int maxWidth = 16384;                         // pixels
  int maxHeight = 16384;                        // pixels
  std::int64_t maxPixels = 64ll * 1024 * 1024;  // width * height
  std::uintmax_t maxFileBytes = 16ull << 30;    // whole file
};

// One parsed record of a recording (pixels stay encoded until decoded).
struct RecordingConfig {
  std::variant<RangeMode, PhotoMode> mode;  // matches the device kind
  Calibration calibration;
};
struct RecordingStart {
  std::int64_t hostTimeNs = 0;
};
struct RecordingFrame {
  FrameHeader header;
  std::uint8_t format = 0;       // 1 depth u16, 2 rgb8
  std::uint8_t compression = 0;  // 0 none, 1 zlib
  int width = 0;
  int height = 0;
  std::size_t dataOffset = 0;  // byte offset of the pixel data in the file
  std::size_t dataLength = 0;  // bytes
};
struct RecordingEvent {
  Error error{ErrorCode::kInternal, ""};  // what read() returned
  std::int64_t hostTimeNs = 0;
};
using RecordingItem = std::variant<RecordingConfig, RecordingStart, RecordingFrame, RecordingEvent>;

// A recording held in memory and parsed: framing, CRCs, headers and sizes are checked up front; pixels
// are decoded on demand. Errors are kParse naming the file and byte offset.
class Recording {
 public:
  // Reads and parses a file.
  static Result<Recording> load(const std::filesystem::path& path, const RecordingLimits& limits = {});
  // Parses bytes held in memory; name is used in messages.
  static Result<Recording> parse(std::string bytes, std::string name, const RecordingLimits& limits = {});

  const std::string& name() const { return name_; }
  std::uint32_t version() const { return version_; }
  const DeviceInfo& info() const { return info_; }
  // Every record after DeviceInfo and before End, in file order.
  const std::vector<RecordingItem>& items() const { return items_; }
  // Byte offset in the file of items()[i]'s record.
  std::size_t offsetOf(std::size_t i) const { return offsets_[i]; }
  // Number of Frame records.
  std::uint64_t frameCount() const { return frameCount_; }

  // The pixels of a frame record (decompressed, size-checked) as a range or photo frame.
  Result<RangeFrame> decodeRange(const RecordingFrame& frame) const;
  Result<PhotoFrame> decodePhoto(const RecordingFrame& frame) const;

 private:
  Result<std::string> pixelBytes(const RecordingFrame& frame, std::size_t expected) const;

  std::string bytes_;
  std::string name_;
  std::uint32_t version_ = 0;
  DeviceInfo info_;
  std::vector<RecordingItem> items_;
  std::vector<std::size_t> offsets_;
  std::uint64_t frameCount_ = 0;
};

}  // namespace station
