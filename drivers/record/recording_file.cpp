#include "drivers/record/recording_file.h"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <system_error>

#include "core/fs.h"
#include "core/log.h"

namespace station {

namespace {

constexpr std::array<unsigned char, 8> kMagic = {0x89, 'S', 'R', 'E', 'C', 0x0D, 0x0A, 0x1A};
constexpr std::size_t kFileHeaderBytes = 16;  // magic, version, flags
constexpr std::uint32_t kMaxStringBytes = 4096;
// Deflate expands at most ~1032:1; a larger claimed ratio is a lie that would make us allocate for nothing.
constexpr std::uint64_t kMaxDeflateRatio = 1040;

enum RecordType : std::uint32_t {
  kDeviceInfoRecord = 1,
  kConfigRecord = 2,
  kStartRecord = 3,
  kFrameRecord = 4,
  kEventRecord = 5,
  kEndRecord = 6,
};

enum PixelFormat : std::uint8_t { kDepth16 = 1, kRgb8 = 2 };
enum Compression : std::uint8_t { kRaw = 0, kZlib = 1 };

// ---- encoding ----

class Encoder {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
      u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i)
      u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void str(const std::string& s) {
    // Longer strings are cut (at a byte; ids and names are far shorter) so the reader's limit always holds.
    const std::size_t n = std::min<std::size_t>(s.size(), kMaxStringBytes);
    u32(static_cast<std::uint32_t>(n));
    out_.append(s, 0, n);
  }
  void bytes(const std::string& b) { out_ += b; }
  std::string& data() { return out_; }

 private:
  std::string out_;
};

void encodeCalibration(Encoder& e, const Calibration& c) {
  const CameraModel& m = c.camera;
  e.i32(m.width);
  e.i32(m.height);
  for (double v : {m.fx, m.fy, m.cx, m.cy, m.k1, m.k2, m.p1, m.p2, m.k3})
    e.f64(v);
  const Eigen::Matrix4d& t = m.worldFromCamera.matrix();
  for (int r = 0; r < 3; ++r) {
    for (int col = 0; col < 4; ++col)
      e.f64(t(r, col));
  }
  e.f64(c.depthScaleMetres);
}

void encodeHeader(Encoder& e, const FrameHeader& h) {
  e.str(h.deviceId);
  e.u64(h.sequence);
  e.i64(h.sensorTimeNs);
  e.i64(h.hostTimeNs);
  e.u8(static_cast<std::uint8_t>(h.status));
}

Result<std::string> deflateBytes(const std::string& raw, int level) {
  uLongf length = compressBound(static_cast<uLong>(raw.size()));
  std::string out(length, '\0');
  const int rc = compress2(reinterpret_cast<Bytef*>(out.data()), &length,
                           reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()), level);
  if (rc != Z_OK) return Error(ErrorCode::kInternal, "zlib compress2 failed with code " + std::to_string(rc));
  out.resize(length);
  return out;
}

Status writeAll(int fd, const char* data, std::size_t size, const std::filesystem::path& path) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error::fromErrno("cannot write recording " + path.string() + " (disk full?)");
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return ok();
}

std::uint32_t crcOf(const char* data, std::size_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib's crc32 takes uInt lengths; feed it in chunks so huge records stay correct.
  while (size > 0) {
    const std::size_t chunk = std::min<std::size_t>(size, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(chunk));
    data += chunk;
    size -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

// ---- decoding ----

// Reads little-endian values from [pos, end) of a buffer. Never reads past end: a short read sets failed()
// and returns zeros, so a record is parsed straight through and checked once at the end.
class Decoder {
 public:
  Decoder(const std::string& bytes, std::size_t pos, std::size_t end) : bytes_(bytes), pos_(pos), end_(end) {}

  std::uint8_t u8() {
    if (!need(1)) return 0;
    return static_cast<std::uint8_t>(bytes_[pos_++]);
  }
  std::uint32_t u32() {
    if (!need(4)) return 0;
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= std::uint32_t{static_cast<std::uint8_t>(bytes_[pos_++])} << (8 * i);
    return v;
  }
  std::uint64_t u64() {
    if (!need(8)) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
      v |= std::uint64_t{static_cast<std::uint8_t>(bytes_[pos_++])} << (8 * i);
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64() { return std::bit_cast<double>(u64()); }
  std::string str() {
    const std::size_t at = pos_;
    const std::uint32_t n = u32();
    if (failed_) return {};
    if (n > kMaxStringBytes) {
      fail(at, "string of " + std::to_string(n) + " bytes (limit " + std::to_string(kMaxStringBytes) + ")");
      return {};
    }
    if (!need(n)) return {};
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  // Skips n bytes (pixel data), returning where they start.
  std::size_t skip(std::size_t n) {
    const std::size_t at = pos_;
    if (need(n)) pos_ += n;
    return at;
  }

  void fail(std::size_t at, std::string what) {
    if (failed_) return;
    failed_ = true;
    failAt_ = at;
    what_ = std::move(what);
  }
  bool failed() const { return failed_; }
  std::size_t failAt() const { return failAt_; }
  const std::string& what() const { return what_; }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return end_ - pos_; }

 private:
  bool need(std::size_t n) {
    if (failed_) return false;
    if (n > end_ - pos_) {
      fail(pos_, "needs " + std::to_string(n) + " bytes but the record has " + std::to_string(end_ - pos_) +
                     " left");
      return false;
    }
    return true;
  }

  const std::string& bytes_;
  std::size_t pos_;
  std::size_t end_;
  bool failed_ = false;
  std::size_t failAt_ = 0;
  std::string what_;
};

Error parseError(const std::string& name, std::size_t offset, const std::string& what) {
  return Error(ErrorCode::kParse, name + " at byte " + std::to_string(offset) + ": " + what);
}

bool finite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

std::optional<ErrorCode> errorCodeFromName(const std::string& name) {
  for (int i = 0; i <= static_cast<int>(ErrorCode::kInternal); ++i) {
    const auto code = static_cast<ErrorCode>(i);
    if (name == errorCodeName(code)) return code;
  }
  return std::nullopt;
}

int bytesPerPixel(std::uint8_t format) {
  return format == kDepth16 ? 2 : 3;
}

}  // namespace

// ---- RecordingWriter ----

Result<RecordingWriter> RecordingWriter::create(const std::filesystem::path& path, const DeviceInfo& info,
                                                const RecordingWriterOptions& options) {
  if (options.zlibLevel < 1 || options.zlibLevel > 9) {
    return Error(ErrorCode::kInvalidArgument,
                 "recording zlib level " + std::to_string(options.zlibLevel) + " is outside 1..9");
  }
  RecordingWriter writer;
  writer.path_ = path;
  writer.partial_ = path;
  writer.partial_ += ".partial";
  writer.info_ = info;
  writer.options_ = options;
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) {
    return Error(ErrorCode::kIo,
                 "cannot create the directory of recording " + path.string() + ": " + ec.message());
  }
  writer.fd_ = ::open(writer.partial_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (writer.fd_ < 0) return Error::fromErrno("cannot create recording " + writer.partial_.string());

  Encoder header;
  for (unsigned char c : kMagic)
    header.u8(c);
  header.u32(kRecordingVersion);
  header.u32(0);
  STATION_TRY(writeAll(writer.fd_, header.data().data(), header.data().size(), writer.partial_));

  Encoder e;
  e.u8(static_cast<std::uint8_t>(info.kind));
  for (const std::string* s : {&info.id, &info.driver, &info.model, &info.serial, &info.firmware})
    e.str(*s);
  STATION_TRY(writer.writeRecord(kDeviceInfoRecord, e.data()));
  return writer;
}

RecordingWriter::RecordingWriter(RecordingWriter&& other) noexcept {
  *this = std::move(other);
}

RecordingWriter& RecordingWriter::operator=(RecordingWriter&& other) noexcept {
  if (this == &other) return *this;
  discard();
  path_ = std::move(other.path_);
  partial_ = std::move(other.partial_);
  fd_ = other.fd_;
  info_ = std::move(other.info_);
  options_ = other.options_;
  frameCount_ = other.frameCount_;
  closed_ = other.closed_;
  other.fd_ = -1;
  other.closed_ = true;
  return *this;
}

RecordingWriter::~RecordingWriter() {
  discard();
}

void RecordingWriter::discard() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
    std::error_code ec;
    std::filesystem::remove(partial_, ec);
  }
}

Status RecordingWriter::writeFrameRecord(const FrameHeader& header, std::uint8_t pixelFormat, int width,
                                         int height, bool compress, std::string raw) {
  Encoder e;
  encodeHeader(e, header);
  e.u8(pixelFormat);
  compress = compress && !raw.empty();
  e.u8(compress ? kZlib : kRaw);
  e.u8(0);
  e.i32(width);
  e.i32(height);
  if (compress) {
    STATION_ASSIGN_OR_RETURN(raw, deflateBytes(raw, options_.zlibLevel));
  }
  e.u32(static_cast<std::uint32_t>(raw.size()));
  e.bytes(raw);
  STATION_TRY(writeRecord(kFrameRecord, e.data()));
  ++frameCount_;
  return ok();
}

Status RecordingWriter::writeRecord(std::uint32_t type, const std::string& payload) {
  if (closed_ || fd_ < 0) {
    return Error(ErrorCode::kFailedPrecondition, "recording " + path_.string() + " is already closed");
  }
  if (payload.size() > std::numeric_limits<std::uint32_t>::max()) {
    return Error(ErrorCode::kInvalidArgument, "record of " + std::to_string(payload.size()) +
                                                  " bytes is too large for recording " + path_.string());
  }
  Encoder e;
  e.u32(type);
  e.u32(static_cast<std::uint32_t>(payload.size()));
  e.bytes(payload);
  e.u32(crcOf(e.data().data(), e.data().size()));
  return writeAll(fd_, e.data().data(), e.data().size(), partial_);
}

Status RecordingWriter::writeConfig(const RangeMode& mode, const Calibration& calibration) {
  if (info_.kind != DeviceKind::kRange) {
    return Error(ErrorCode::kInvalidArgument, "range mode written to photo recording " + path_.string());
  }
  Encoder e;
  e.u8(static_cast<std::uint8_t>(DeviceKind::kRange));
  e.i32(mode.width);
  e.i32(mode.height);
  e.f64(mode.fps);
  e.f64(mode.minRangeM);
  e.f64(mode.maxRangeM);
  encodeCalibration(e, calibration);
  return writeRecord(kConfigRecord, e.data());
}

Status RecordingWriter::writeConfig(const PhotoMode& mode, const Calibration& calibration) {
  if (info_.kind != DeviceKind::kPhoto) {
    return Error(ErrorCode::kInvalidArgument, "photo mode written to range recording " + path_.string());
  }
  Encoder e;
  e.u8(static_cast<std::uint8_t>(DeviceKind::kPhoto));
  e.i32(mode.width);
  e.i32(mode.height);
  encodeCalibration(e, calibration);
  return writeRecord(kConfigRecord, e.data());
}

Status RecordingWriter::writeStart(std::int64_t hostTimeNs) {
  Encoder e;
  e.i64(hostTimeNs);
  return writeRecord(kStartRecord, e.data());
}

Status RecordingWriter::writeFrame(const RangeFrame& frame) {
  if (info_.kind != DeviceKind::kRange) {
    return Error(ErrorCode::kInvalidArgument, "range frame written to photo recording " + path_.string());
  }
  if (frame.depth.channels() > 1) {
    return Error(ErrorCode::kInvalidArgument, "depth image with " + std::to_string(frame.depth.channels()) +
                                                  " channels cannot be recorded (1 expected)");
  }
  std::string raw;
  raw.reserve(frame.depth.size() * 2);
  for (std::uint16_t v : frame.depth.pixels()) {
    raw.push_back(static_cast<char>(v & 0xff));
    raw.push_back(static_cast<char>(v >> 8));
  }
  return writeFrameRecord(frame, kDepth16, frame.depth.width(), frame.depth.height(), options_.compressDepth,
                          std::move(raw));
}

Status RecordingWriter::writeFrame(const PhotoFrame& frame) {
  if (info_.kind != DeviceKind::kPhoto) {
    return Error(ErrorCode::kInvalidArgument, "photo frame written to range recording " + path_.string());
  }
  if (!frame.rgb.empty() && frame.rgb.channels() != 3) {
    return Error(ErrorCode::kInvalidArgument, "photo with " + std::to_string(frame.rgb.channels()) +
                                                  " channels cannot be recorded (3 expected)");
  }
  std::string raw(reinterpret_cast<const char*>(frame.rgb.data()), frame.rgb.size());
  return writeFrameRecord(frame, kRgb8, frame.rgb.width(), frame.rgb.height(), options_.compressPhotos,
                          std::move(raw));
}

Status RecordingWriter::writeEvent(const Error& event, std::int64_t hostTimeNs) {
  Encoder e;
  e.str(errorCodeName(event.code()));
  e.str(event.message());
  e.i64(hostTimeNs);
  return writeRecord(kEventRecord, e.data());
}

Status RecordingWriter::close() {
  if (closed_) return ok();
  Encoder e;
  e.u64(frameCount_);
  STATION_TRY(writeRecord(kEndRecord, e.data()));
  closed_ = true;
  if (::fsync(fd_) != 0) {
    Error error = Error::fromErrno("cannot flush recording " + partial_.string());
    discard();
    return error;
  }
  if (::close(fd_) != 0) {
    Error error = Error::fromErrno("cannot close recording " + partial_.string());
    fd_ = -1;
    return error;
  }
  fd_ = -1;
  if (::rename(partial_.c_str(), path_.c_str()) != 0) {
    return Error::fromErrno("cannot rename recording " + partial_.string() + " to " + path_.string());
  }
  // The rename is durable only once the directory entry is on disk.
  const std::filesystem::path dir =
      path_.has_parent_path() ? path_.parent_path() : std::filesystem::path(".");
  const int dirFd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dirFd >= 0) {
    ::fsync(dirFd);
    ::close(dirFd);
  }
  return ok();
}

// ---- Recording ----

Result<Recording> Recording::load(const std::filesystem::path& path, const RecordingLimits& limits) {
  STATION_ASSIGN_OR_RETURN(std::string bytes, readFile(path, limits.maxFileBytes));
  return parse(std::move(bytes), path.string(), limits);
}

Result<Recording> Recording::parse(std::string bytes, std::string name, const RecordingLimits& limits) {
  Recording rec;
  rec.bytes_ = std::move(bytes);
  rec.name_ = std::move(name);
  const std::string& b = rec.bytes_;
  const std::string& n = rec.name_;
  if (b.size() < kFileHeaderBytes) {
    return parseError(n, 0,
                      "file of " + std::to_string(b.size()) + " bytes is too short for a recording header (" +
                          std::to_string(kFileHeaderBytes) + " bytes)");
  }
  if (std::memcmp(b.data(), kMagic.data(), kMagic.size()) != 0) {
    return parseError(n, 0, "not a station recording (bad magic)");
  }
  Decoder header(b, kMagic.size(), kFileHeaderBytes);
  rec.version_ = header.u32();
  const std::uint32_t flags = header.u32();
  if (rec.version_ != kRecordingVersion) {
    return Error(ErrorCode::kUnsupported, n + " at byte 8: recording format version " +
                                              std::to_string(rec.version_) + "; this build reads version " +
                                              std::to_string(kRecordingVersion));
  }
  if (flags != 0) return parseError(n, 12, "unknown header flags " + std::to_string(flags));

  bool haveInfo = false;
  bool ended = false;
  std::size_t pos = kFileHeaderBytes;
  while (pos < b.size()) {
    const std::size_t recordAt = pos;
    if (ended) return parseError(n, recordAt, "data after the End record");
    if (b.size() - pos < 8) {
      return parseError(n, recordAt,
                        "truncated record header (" + std::to_string(b.size() - pos) + " bytes left)");
    }
    Decoder framing(b, pos, b.size());
    const std::uint32_t type = framing.u32();
    const std::uint32_t length = framing.u32();
    if (std::uint64_t{length} + 4 > b.size() - pos - 8) {
      return parseError(n, recordAt,
                        "truncated record: type " + std::to_string(type) + " claims " +
                            std::to_string(length) + " payload bytes, " + std::to_string(b.size() - pos - 8) +
                            " bytes left in the file");
    }
    const std::size_t payloadAt = pos + 8;
    const std::size_t payloadEnd = payloadAt + length;
    Decoder crcField(b, payloadEnd, payloadEnd + 4);
    const std::uint32_t storedCrc = crcField.u32();
    const std::uint32_t actualCrc = crcOf(b.data() + pos, 8 + std::size_t{length});
    if (storedCrc != actualCrc) {
      return parseError(n, recordAt,
                        "CRC mismatch in record of type " + std::to_string(type) + " (the file is damaged)");
    }
    pos = payloadEnd + 4;
    if (!haveInfo && type != kDeviceInfoRecord) {
      return parseError(n, recordAt,
                        "the first record must be DeviceInfo, found type " + std::to_string(type));
    }

    Decoder d(b, payloadAt, payloadEnd);
    const DeviceKind kind = rec.info_.kind;
    switch (type) {
      case kDeviceInfoRecord: {
        if (haveInfo) return parseError(n, recordAt, "second DeviceInfo record");
        const std::uint8_t k = d.u8();
        if (k > 1) d.fail(payloadAt, "unknown device kind " + std::to_string(k));
        rec.info_.kind = static_cast<DeviceKind>(k);
        rec.info_.id = d.str();
        rec.info_.driver = d.str();
        rec.info_.model = d.str();
        rec.info_.serial = d.str();
        rec.info_.firmware = d.str();
        haveInfo = true;
        break;
      }
      case kConfigRecord: {
        RecordingConfig config;
        const std::uint8_t k = d.u8();
        if (k != static_cast<std::uint8_t>(kind)) {
          d.fail(payloadAt, std::string("Config record of kind ") + std::to_string(k) + " in a " +
                                deviceKindName(kind) + " recording");
        }
        int width = d.i32();
        int height = d.i32();
        if (kind == DeviceKind::kRange) {
          RangeMode mode;
          mode.width = width;
          mode.height = height;
          mode.fps = d.f64();
          mode.minRangeM = d.f64();
          mode.maxRangeM = d.f64();
          if (!d.failed() && !finite({mode.fps, mode.minRangeM, mode.maxRangeM})) {
            d.fail(payloadAt, "range mode with a non-finite value");
          }
          config.mode = mode;
        } else {
          config.mode = PhotoMode{width, height};
        }
        CameraModel& m = config.calibration.camera;
        m.width = d.i32();
        m.height = d.i32();
        for (double* v : {&m.fx, &m.fy, &m.cx, &m.cy, &m.k1, &m.k2, &m.p1, &m.p2, &m.k3})
          *v = d.f64();
        Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 4; ++c)
            t(r, c) = d.f64();
        }
        m.worldFromCamera.matrix() = t;
        config.calibration.depthScaleMetres = d.f64();
        if (!d.failed()) {
          if (width < 1 || height < 1 || width > limits.maxWidth || height > limits.maxHeight) {
            d.fail(payloadAt + 1, "mode size " + std::to_string(width) + "x" + std::to_string(height) +
                                      " is outside 1.." + std::to_string(limits.maxWidth) + "x" +
                                      std::to_string(limits.maxHeight));
          } else if (m.width != width || m.height != height) {
            d.fail(payloadAt + 9, "calibration size differs from the mode size");
          } else if (!finite({m.fx, m.fy, m.cx, m.cy, m.k1, m.k2, m.p1, m.p2, m.k3,
                              config.calibration.depthScaleMetres}) ||
                     !t.allFinite() || !(config.calibration.depthScaleMetres > 0)) {
            d.fail(payloadAt, "calibration with a non-finite value or a depth scale <= 0");
          }
        }
        if (!d.failed()) {
          rec.items_.push_back(std::move(config));
          rec.offsets_.push_back(recordAt);
        }
        break;
      }
      case kStartRecord: {
        RecordingStart start{d.i64()};
        if (!d.failed()) {
          rec.items_.push_back(start);
          rec.offsets_.push_back(recordAt);
        }
        break;
      }
      case kFrameRecord: {
        RecordingFrame frame;
        frame.header.deviceId = d.str();
        frame.header.sequence = d.u64();
        frame.header.sensorTimeNs = d.i64();
        frame.header.hostTimeNs = d.i64();
        const std::size_t statusAt = d.pos();
        const std::uint8_t status = d.u8();
        frame.format = d.u8();
        frame.compression = d.u8();
        const std::uint8_t reserved = d.u8();
        frame.width = d.i32();
        frame.height = d.i32();
        const std::uint32_t dataLength = d.u32();
        if (!d.failed()) {
          const std::uint8_t expectedFormat = kind == DeviceKind::kRange ? kDepth16 : kRgb8;
          const std::int64_t pixels = std::int64_t{frame.width} * frame.height;
          if (frame.header.deviceId != rec.info_.id) {
            d.fail(payloadAt, "frame of device '" + frame.header.deviceId + "' in the recording of '" +
                                  rec.info_.id + "'");
          } else if (status > 2) {
            d.fail(statusAt, "unknown frame status " + std::to_string(status));
          } else if (frame.format != expectedFormat) {
            d.fail(statusAt + 1, "pixel format " + std::to_string(frame.format) + " in a " +
                                     deviceKindName(kind) + " recording");
          } else if (frame.compression > kZlib) {
            d.fail(statusAt + 2, "unknown compression " + std::to_string(frame.compression));
          } else if (reserved != 0) {
            d.fail(statusAt + 3, "reserved byte is " + std::to_string(reserved) + ", not 0");
          } else if (frame.width < 0 || frame.height < 0 || frame.width > limits.maxWidth ||
                     frame.height > limits.maxHeight || pixels > limits.maxPixels ||
                     ((frame.width == 0) != (frame.height == 0))) {
            d.fail(statusAt + 4, "image size " + std::to_string(frame.width) + "x" +
                                     std::to_string(frame.height) + " is outside the limits");
          } else {
            const std::uint64_t raw = static_cast<std::uint64_t>(pixels) * bytesPerPixel(frame.format);
            if (frame.compression == kRaw && dataLength != raw) {
              d.fail(statusAt + 12, "raw pixel data of " + std::to_string(dataLength) + " bytes for " +
                                        std::to_string(raw) + " bytes of pixels");
            } else if (frame.compression == kZlib &&
                       raw > std::uint64_t{dataLength} * kMaxDeflateRatio + 64) {
              d.fail(statusAt + 12, "compressed pixel data of " + std::to_string(dataLength) +
                                        " bytes cannot hold " + std::to_string(raw) + " bytes of pixels");
            }
          }
        }
        frame.dataLength = dataLength;
        frame.dataOffset = d.skip(dataLength);
        frame.header.status = static_cast<FrameStatus>(status);
        if (!d.failed()) {
          rec.items_.push_back(std::move(frame));
          rec.offsets_.push_back(recordAt);
          ++rec.frameCount_;
        }
        break;
      }
      case kEventRecord: {
        const std::string codeName = d.str();
        std::string message = d.str();
        const std::int64_t host = d.i64();
        const auto code = errorCodeFromName(codeName);
        if (!d.failed() && !code) d.fail(payloadAt, "unknown event code '" + codeName + "'");
        if (!d.failed()) {
          rec.items_.push_back(RecordingEvent{Error(*code, std::move(message)), host});
          rec.offsets_.push_back(recordAt);
        }
        break;
      }
      case kEndRecord: {
        const std::uint64_t count = d.u64();
        if (!d.failed() && count != rec.frameCount_) {
          d.fail(payloadAt, "End record counts " + std::to_string(count) + " frames, the file holds " +
                                std::to_string(rec.frameCount_));
        }
        ended = true;
        break;
      }
      default:
        return parseError(n, recordAt, "unknown record type " + std::to_string(type));
    }
    if (d.failed()) return parseError(n, d.failAt(), d.what());
    if (d.remaining() != 0) {
      return parseError(n, d.pos(),
                        std::to_string(d.remaining()) + " unexpected bytes at the end of a record of type " +
                            std::to_string(type));
    }
  }
  if (!haveInfo) return parseError(n, kFileHeaderBytes, "no DeviceInfo record");
  if (!ended) {
    return parseError(n, b.size(), "truncated: no End record (the recording was not closed cleanly)");
  }
  return rec;
}

Result<std::string> Recording::pixelBytes(const RecordingFrame& frame, std::size_t expected) const {
  if (frame.dataOffset > bytes_.size() || frame.dataLength > bytes_.size() - frame.dataOffset) {
    return parseError(name_, frame.dataOffset, "pixel data lies outside the file");
  }
  if (frame.compression == kRaw) {
    if (frame.dataLength != expected) {
      return parseError(name_, frame.dataOffset,
                        "pixel data has " + std::to_string(frame.dataLength) + " bytes, expected " +
                            std::to_string(expected));
    }
    return bytes_.substr(frame.dataOffset, frame.dataLength);
  }
  std::string out(expected, '\0');
  uLongf length = static_cast<uLongf>(expected);
  const int rc = uncompress(reinterpret_cast<Bytef*>(out.data()), &length,
                            reinterpret_cast<const Bytef*>(bytes_.data() + frame.dataOffset),
                            static_cast<uLong>(frame.dataLength));
  if (rc != Z_OK || length != expected) {
    return parseError(name_, frame.dataOffset,
                      "compressed pixel data does not inflate to " + std::to_string(expected) +
                          " bytes (zlib code " + std::to_string(rc) + ")");
  }
  return out;
}

Result<RangeFrame> Recording::decodeRange(const RecordingFrame& frame) const {
  if (frame.format != kDepth16) {
    return parseError(name_, frame.dataOffset, "frame is not a depth image");
  }
  RangeFrame out;
  static_cast<FrameHeader&>(out) = frame.header;
  if (frame.width == 0) return out;
  STATION_ASSIGN_OR_RETURN(const std::string raw,
                           pixelBytes(frame, static_cast<std::size_t>(frame.width) * frame.height * 2));
  out.depth = DepthImage(frame.width, frame.height, 1);
  std::uint16_t* px = out.depth.data();
  for (std::size_t i = 0; i < out.depth.size(); ++i) {
    px[i] = static_cast<std::uint16_t>(static_cast<std::uint8_t>(raw[2 * i]) |
                                       (static_cast<std::uint8_t>(raw[2 * i + 1]) << 8));
  }
  return out;
}

Result<PhotoFrame> Recording::decodePhoto(const RecordingFrame& frame) const {
  if (frame.format != kRgb8) {
    return parseError(name_, frame.dataOffset, "frame is not a colour image");
  }
  PhotoFrame out;
  static_cast<FrameHeader&>(out) = frame.header;
  if (frame.width == 0) return out;
  STATION_ASSIGN_OR_RETURN(const std::string raw,
                           pixelBytes(frame, static_cast<std::size_t>(frame.width) * frame.height * 3));
  out.rgb = ImageRgb8(frame.width, frame.height, 3);
  std::memcpy(out.rgb.data(), raw.data(), raw.size());
  return out;
}

}  // namespace station
