// Recording files, the recording decorator and the replay source: round trips, damage, pacing.
#include <gtest/gtest.h>
#include <zlib.h>

#include <chrono>
#include <cstdlib>
#include <cstring>

#include "drivers/record/recording_source.h"
#include "drivers/record/replay_source.h"
#include "tests/drivers/fixtures.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

using testing::RecordingScript;

void putU32(std::string& bytes, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    bytes[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}
std::uint32_t getU32(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= std::uint32_t{static_cast<std::uint8_t>(bytes[at + i])} << (8 * i);
  return v;
}
// Recomputes the CRC of the record at recordAt after a deliberate edit, so only the edited field is wrong.
void reseal(std::string& bytes, std::size_t recordAt) {
  const std::uint32_t length = getU32(bytes, recordAt + 4);
  const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(bytes.data() + recordAt), 8 + length);
  putU32(bytes, recordAt + 8 + length, static_cast<std::uint32_t>(crc));
}

std::size_t frameRecordOffset(const Recording& recording, std::size_t nthFrame) {
  std::size_t seen = 0;
  for (std::size_t i = 0; i < recording.items().size(); ++i) {
    if (!std::holds_alternative<RecordingFrame>(recording.items()[i])) continue;
    if (seen++ == nthFrame) return recording.offsetOf(i);
  }
  ADD_FAILURE() << "no frame " << nthFrame;
  return 0;
}

// Offset of the width field inside a frame record's payload (see recording_file.h).
std::size_t frameWidthOffset(const std::string& deviceId) {
  return 8 + 4 + deviceId.size() + 24 + 4;
}

class RecordingTest : public ::testing::Test {
 protected:
  std::filesystem::path dir_ = testing::makeTempDir("recording_test");
  RangeMode mode_ = testing::smallRangeMode();
  PhotoMode photoMode_ = testing::smallPhotoMode();
  DeviceInfo info_ = testing::testInfo("head_back", DeviceKind::kRange);
  DeviceInfo photoInfo_ = testing::testInfo("cam_front", DeviceKind::kPhoto);

  std::filesystem::path writeRange(const std::string& name, const RecordingScript<RangeFrame>& script,
                                   const RecordingWriterOptions& options = {}) {
    const auto path = dir_ / name;
    Status written = testing::writeRecording(path, info_, mode_, script, options);
    EXPECT_TRUE(written) << written.error().toString();
    return path;
  }
};

TEST_F(RecordingTest, WriterAndReaderRoundTripBitIdentical) {
  for (bool compress : {true, false}) {
    SCOPED_TRACE(compress ? "zlib" : "raw");
    auto frames = testing::makeRangeFrames(info_.id, mode_, 4);
    frames[2].status = FrameStatus::kPartial;
    RecordingWriterOptions options;
    options.compressDepth = compress;
    const auto path = writeRange(compress ? "z.srec" : "raw.srec", {frames}, options);
    auto recording = Recording::load(path);
    ASSERT_TRUE(recording) << recording.error().toString();
    EXPECT_EQ(recording->version(), kRecordingVersion);
    EXPECT_EQ(recording->info(), info_);
    EXPECT_EQ(recording->frameCount(), 4u);
    ASSERT_EQ(recording->items().size(), 6u);  // Config, Start, 4 frames
    const auto& config = std::get<RecordingConfig>(recording->items()[0]);
    EXPECT_EQ(std::get<RangeMode>(config.mode), mode_);
    EXPECT_EQ(config.calibration, testing::testCalibration(mode_.width, mode_.height));
    for (std::size_t i = 0; i < frames.size(); ++i) {
      auto decoded = recording->decodeRange(std::get<RecordingFrame>(recording->items()[2 + i]));
      ASSERT_TRUE(decoded) << decoded.error().toString();
      EXPECT_EQ(*decoded, frames[i]) << "frame " << i;
    }
  }
}

TEST_F(RecordingTest, CompressionShrinksDepth) {
  const auto frames = testing::makeRangeFrames(info_.id, mode_, 4);
  RecordingWriterOptions raw;
  raw.compressDepth = false;
  const auto small = std::filesystem::file_size(writeRange("small.srec", {frames}));
  const auto large = std::filesystem::file_size(writeRange("large.srec", {frames}, raw));
  EXPECT_LT(small, large);
}

TEST_F(RecordingTest, NothingUnderTheFinalNameUntilClosed) {
  const auto path = dir_ / "atomic.srec";
  auto partial = path;
  partial += ".partial";
  {
    auto writer = RecordingWriter::create(path, info_);
    ASSERT_TRUE(writer) << writer.error().toString();
    ASSERT_TRUE(writer->writeConfig(mode_, testing::testCalibration(mode_.width, mode_.height)));
    ASSERT_TRUE(writer->writeFrame(testing::makeRangeFrames(info_.id, mode_, 1)[0]));
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_TRUE(std::filesystem::exists(partial));
    ASSERT_TRUE(writer->close());
    EXPECT_TRUE(writer->close()) << "close() is idempotent";
    EXPECT_FALSE(writer->writeStart(0)) << "nothing can be written after close()";
  }
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(partial));
  EXPECT_TRUE(Recording::load(path));

  const auto abandoned = dir_ / "abandoned.srec";
  {
    auto writer = RecordingWriter::create(abandoned, info_);
    ASSERT_TRUE(writer);
    ASSERT_TRUE(writer->writeConfig(mode_, testing::testCalibration(mode_.width, mode_.height)));
  }
  auto abandonedPartial = abandoned;
  abandonedPartial += ".partial";
  EXPECT_FALSE(std::filesystem::exists(abandoned));
  EXPECT_FALSE(std::filesystem::exists(abandonedPartial)) << "an unclosed recording leaves nothing behind";
}

TEST_F(RecordingTest, WriterRefusesTheOtherKind) {
  auto writer = RecordingWriter::create(dir_ / "kind.srec", info_);
  ASSERT_TRUE(writer);
  EXPECT_FALSE(writer->writeConfig(photoMode_, testing::testCalibration(24, 16)));
  EXPECT_FALSE(writer->writeFrame(testing::makePhotoFrames(info_.id, photoMode_, 1)[0]));
  RecordingWriterOptions badLevel;
  badLevel.zlibLevel = 12;
  EXPECT_FALSE(RecordingWriter::create(dir_ / "level.srec", info_, badLevel));
}

// Records a replayed device through the decorator and replays the new file: everything must survive.
TEST_F(RecordingTest, DecoratorRecordsEverythingTheSourceDelivers) {
  RecordingScript<RangeFrame> script;
  script.frames = testing::makeRangeFrames(info_.id, mode_, 3);
  script.afterFrames = {Error(ErrorCode::kTimeout, "slow head")};
  script.afterEvents = testing::makeRangeFrames(info_.id, mode_, 2, 10, 5'000'000'000);
  const auto original = writeRange("original.srec", script);
  auto inner = ReplayRangeSource::open(original);
  ASSERT_TRUE(inner) << inner.error().toString();
  const auto copyPath = dir_ / "copy.srec";
  auto recorder = RecordingRangeSource::create(std::move(*inner), copyPath);
  ASSERT_TRUE(recorder) << recorder.error().toString();
  RecordingRangeSource& source = **recorder;
  EXPECT_EQ(source.info(), info_);

  auto calibration = source.configure(mode_);
  ASSERT_TRUE(calibration) << calibration.error().toString();
  ASSERT_TRUE(source.start());
  std::vector<RangeFrame> delivered;
  std::vector<ErrorCode> events;
  for (int i = 0; i < 10; ++i) {
    auto frame = source.read(100);
    if (frame) {
      delivered.push_back(*frame);
      continue;
    }
    events.push_back(frame.error().code());
    if (frame.error().code() == ErrorCode::kEndOfStream) break;
  }
  EXPECT_EQ(events, (std::vector<ErrorCode>{ErrorCode::kTimeout, ErrorCode::kEndOfStream}));
  ASSERT_EQ(delivered.size(), 5u);
  ASSERT_TRUE(source.finish());
  EXPECT_FALSE(source.configure(mode_)) << "a finished recording takes no new configuration";

  auto replayed = ReplayRangeSource::open(copyPath);
  ASSERT_TRUE(replayed) << replayed.error().toString();
  ReplayRangeSource& replay = **replayed;
  EXPECT_EQ(replay.info(), info_);
  auto replayedCalibration = replay.configure(mode_);
  ASSERT_TRUE(replayedCalibration);
  EXPECT_EQ(*replayedCalibration, *calibration);
  ASSERT_TRUE(replay.start());
  std::vector<RangeFrame> again;
  std::vector<ErrorCode> againEvents;
  for (int i = 0; i < 10; ++i) {
    auto frame = replay.read(100);
    if (frame) {
      again.push_back(*frame);
      continue;
    }
    againEvents.push_back(frame.error().code());
    if (frame.error().code() == ErrorCode::kEndOfStream) break;
  }
  EXPECT_EQ(againEvents, events);
  ASSERT_EQ(again.size(), delivered.size());
  for (std::size_t i = 0; i < again.size(); ++i)
    EXPECT_EQ(again[i], delivered[i]) << "frame " << i;
  std::vector<RangeFrame> expected = script.frames;
  expected.insert(expected.end(), script.afterEvents.begin(), script.afterEvents.end());
  for (std::size_t i = 0; i < again.size(); ++i)
    EXPECT_EQ(again[i], expected[i]) << "frame " << i;
}

TEST_F(RecordingTest, DecoratorRecordsPhotosAndDisconnects) {
  RecordingScript<PhotoFrame> script;
  script.frames = testing::makePhotoFrames(photoInfo_.id, photoMode_, 2);
  script.afterFrames = {Error(ErrorCode::kDisconnected, "cable pulled")};
  const auto original = dir_ / "photo.srec";
  ASSERT_TRUE(testing::writeRecording(original, photoInfo_, photoMode_, script));
  auto inner = ReplayPhotoSource::open(original);
  ASSERT_TRUE(inner);
  const auto copyPath = dir_ / "photo_copy.srec";
  {
    auto recorder = RecordingPhotoSource::create(std::move(*inner), copyPath);
    ASSERT_TRUE(recorder);
    ASSERT_TRUE((*recorder)->configure(photoMode_));
    ASSERT_TRUE((*recorder)->start());
    ASSERT_TRUE((*recorder)->read(100));
    ASSERT_TRUE((*recorder)->read(100));
    auto gone = (*recorder)->read(100);
    ASSERT_FALSE(gone);
    EXPECT_EQ(gone.error().code(), ErrorCode::kDisconnected);
    EXPECT_EQ((*recorder)->state(), SourceState::kFailed);
    EXPECT_FALSE(std::filesystem::exists(copyPath)) << "the recording appears only when finished";
  }  // the destructor finishes the recording
  auto copy = Recording::load(copyPath);
  ASSERT_TRUE(copy) << copy.error().toString();
  EXPECT_EQ(copy->info(), photoInfo_);
  EXPECT_EQ(copy->frameCount(), 2u);
  const auto& last = std::get<RecordingEvent>(copy->items().back());
  EXPECT_EQ(last.error.code(), ErrorCode::kDisconnected);
  EXPECT_NE(last.error.message().find("cable pulled"), std::string::npos);
  auto photo = copy->decodePhoto(std::get<RecordingFrame>(copy->items()[2]));
  ASSERT_TRUE(photo);
  EXPECT_EQ(*photo, script.frames[0]);
}

TEST_F(RecordingTest, DamagedRecordNamesFileAndOffset) {
  const auto path = writeRange("damaged.srec", {testing::makeRangeFrames(info_.id, mode_, 3)});
  auto good = Recording::load(path);
  ASSERT_TRUE(good);
  const std::size_t at = frameRecordOffset(*good, 1);
  std::string bytes = testing::slurp(path);
  bytes[at + 40] = static_cast<char>(bytes[at + 40] ^ 0x5a);
  auto damaged = Recording::parse(bytes, "damaged.srec");
  ASSERT_FALSE(damaged);
  EXPECT_EQ(damaged.error().code(), ErrorCode::kParse);
  EXPECT_NE(damaged.error().message().find("damaged.srec at byte " + std::to_string(at) + ": CRC mismatch"),
            std::string::npos)
      << damaged.error().message();
}

TEST_F(RecordingTest, TruncatedRecordingsAreReported) {
  const auto path = writeRange("whole.srec", {testing::makeRangeFrames(info_.id, mode_, 3)});
  const std::string bytes = testing::slurp(path);
  auto good = Recording::parse(bytes, "whole.srec");
  ASSERT_TRUE(good);
  const std::size_t lastFrame = frameRecordOffset(*good, 2);

  auto midRecord = Recording::parse(bytes.substr(0, lastFrame + 30), "cut.srec");
  ASSERT_FALSE(midRecord);
  EXPECT_NE(midRecord.error().message().find("cut.srec at byte " + std::to_string(lastFrame) +
                                             ": truncated record"),
            std::string::npos)
      << midRecord.error().message();

  // Cut exactly before the End record (12 bytes of framing + 8 of payload): every record is whole.
  const std::string withoutEnd = bytes.substr(0, bytes.size() - 20);
  auto noEnd = Recording::parse(withoutEnd, "noend.srec");
  ASSERT_FALSE(noEnd);
  EXPECT_NE(
      noEnd.error().message().find("at byte " + std::to_string(withoutEnd.size()) + ": truncated: no End"),
      std::string::npos)
      << noEnd.error().message();

  auto header = Recording::parse(bytes.substr(0, 10), "short.srec");
  ASSERT_FALSE(header);
  EXPECT_NE(header.error().message().find("too short"), std::string::npos);
  auto tail =
      Recording::parse(bytes.substr(0, bytes.size() - 20) + std::string("\x06\x00\x00", 3), "tail.srec");
  ASSERT_FALSE(tail);
  EXPECT_NE(tail.error().message().find("truncated record header"), std::string::npos)
      << tail.error().message();
}

TEST_F(RecordingTest, ForeignOrFutureFilesAreRefused) {
  const auto path = writeRange("v.srec", {testing::makeRangeFrames(info_.id, mode_, 1)});
  std::string bytes = testing::slurp(path);
  std::string notOurs = bytes;
  notOurs[1] = 'X';
  auto foreign = Recording::parse(notOurs, "foreign.bin");
  ASSERT_FALSE(foreign);
  EXPECT_NE(foreign.error().message().find("bad magic"), std::string::npos);
  std::string future = bytes;
  putU32(future, 8, 2);
  auto newer = Recording::parse(future, "future.srec");
  ASSERT_FALSE(newer);
  EXPECT_EQ(newer.error().code(), ErrorCode::kUnsupported);
  EXPECT_NE(newer.error().message().find("version 2"), std::string::npos);
  auto trailing = Recording::parse(bytes + bytes.substr(16, 40), "trailing.srec");
  ASSERT_FALSE(trailing);
  EXPECT_NE(trailing.error().message().find("data after the End record"), std::string::npos);
  auto missing = Recording::load(dir_ / "missing.srec");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("missing.srec"), std::string::npos);
}

TEST_F(RecordingTest, HostileImageSizesAreRefusedWithoutAllocating) {
  const auto path = writeRange("sizes.srec", {testing::makeRangeFrames(info_.id, mode_, 1)});
  const std::string bytes = testing::slurp(path);
  auto good = Recording::parse(bytes, "sizes.srec");
  ASSERT_TRUE(good);
  const std::size_t at = frameRecordOffset(*good, 0);
  const std::size_t widthAt = at + frameWidthOffset(info_.id);
  ASSERT_EQ(getU32(bytes, widthAt), static_cast<std::uint32_t>(mode_.width));

  std::string wide = bytes;
  putU32(wide, widthAt, 100000);
  reseal(wide, at);
  auto tooWide = Recording::parse(wide, "wide.srec");
  ASSERT_FALSE(tooWide);
  EXPECT_NE(tooWide.error().message().find("100000x24 is outside the limits"), std::string::npos)
      << tooWide.error().message();

  // 16384 x 4096 depth = 128 MiB claimed from a few hundred compressed bytes: more than deflate can expand.
  std::string inflated = bytes;
  putU32(inflated, widthAt, 16384);
  putU32(inflated, widthAt + 4, 4096);
  reseal(inflated, at);
  auto bomb = Recording::parse(inflated, "bomb.srec");
  ASSERT_FALSE(bomb);
  EXPECT_NE(bomb.error().message().find("cannot hold"), std::string::npos) << bomb.error().message();

  std::string negative = bytes;
  putU32(negative, widthAt, 0xffffffffu);
  reseal(negative, at);
  EXPECT_FALSE(Recording::parse(negative, "negative.srec"));

  RecordingLimits tight;
  tight.maxPixels = 100;
  auto limited = Recording::parse(bytes, "limited.srec", tight);
  ASSERT_FALSE(limited) << "32x24 exceeds a limit of 100 pixels";
}

TEST_F(RecordingTest, RealTimeReplayHonoursRecordedTiming) {
  constexpr std::int64_t kPeriodNs = 30'000'000;
  constexpr int kFrames = 5;
  const auto path = writeRange(
      "paced.srec", {testing::makeRangeFrames(info_.id, mode_, kFrames, 1, 1'000'000'000, kPeriodNs)});
  for (double speed : {1.0, 3.0}) {
    SCOPED_TRACE("speed " + std::to_string(speed));
    ReplayOptions options;
    options.realTime = true;
    options.speed = speed;
    auto source = ReplayRangeSource::open(path, options);
    ASSERT_TRUE(source);
    ASSERT_TRUE((*source)->configure(mode_));
    // Pacing follows the recorded schedule from start(): a late frame is followed by earlier ones.
    const auto begin = std::chrono::steady_clock::now();
    ASSERT_TRUE((*source)->start());
    auto first = (*source)->read(1000);
    ASSERT_TRUE(first) << first.error().toString();
    std::uint64_t last = first->sequence;
    for (int i = 1; i < kFrames; ++i) {
      auto frame = (*source)->read(1000);
      ASSERT_TRUE(frame) << frame.error().toString();
      EXPECT_EQ(frame->sequence, last + 1);
      last = frame->sequence;
    }
    const double elapsedNs = static_cast<double>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - begin)
            .count());
    // Lower bound only: the recorded span from start() to the last frame must have been waited out.
    EXPECT_GE(elapsedNs, 0.99 * (kFrames - 1) * kPeriodNs / speed);
  }
}

TEST_F(RecordingTest, RealTimeReplayTimesOutWithoutLosingTheFrame) {
  const auto path =
      writeRange("gap.srec", {testing::makeRangeFrames(info_.id, mode_, 2, 1, 1'000'000'000, 400'000'000)});
  ReplayOptions options;
  options.realTime = true;
  auto source = ReplayRangeSource::open(path, options);
  ASSERT_TRUE(source);
  ASSERT_TRUE((*source)->configure(mode_));
  ASSERT_TRUE((*source)->start());
  ASSERT_TRUE((*source)->read(1000));
  const auto begin = std::chrono::steady_clock::now();
  auto early = (*source)->read(50);
  const auto waitedMs =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - begin).count();
  ASSERT_FALSE(early);
  EXPECT_EQ(early.error().code(), ErrorCode::kTimeout);
  EXPECT_GE(waitedMs, 45) << "read() waits its timeout before giving up";
  auto second = (*source)->read(2000);
  ASSERT_TRUE(second) << second.error().toString();
  EXPECT_EQ(second->sequence, 2u);
}

TEST_F(RecordingTest, ReplayOptionsAreChecked) {
  const auto path = writeRange("opts.srec", {testing::makeRangeFrames(info_.id, mode_, 1)});
  ReplayOptions options;
  options.speed = 0;
  auto bad = ReplayRangeSource::open(path, options);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code(), ErrorCode::kInvalidArgument);

  // A recording of a source that was never configured has nothing to replay.
  const auto bare = dir_ / "bare.srec";
  {
    auto writer = RecordingWriter::create(bare, info_);
    ASSERT_TRUE(writer);
    ASSERT_TRUE(writer->close());
  }
  auto empty = ReplayRangeSource::open(bare);
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message().find("no Config record"), std::string::npos);
}

// The fuzz seed corpus (tests/data/fuzz/replay): valid_* seeds parse and decode, the others fail cleanly.
// STATION_WRITE_REPLAY_SEEDS=<dir> regenerates the seeds there.
TEST_F(RecordingTest, FuzzSeedsStayMeaningful) {
  if (const char* out = std::getenv("STATION_WRITE_REPLAY_SEEDS")) {
    const std::filesystem::path seeds(out);
    std::filesystem::create_directories(seeds);
    const RangeMode tiny{4, 3, 30, 0.2, 5};
    ASSERT_TRUE(testing::writeRecording(seeds / "valid_range", info_, tiny,
                                        {testing::makeRangeFrames(info_.id, tiny, 2)}));
    RecordingWriterOptions raw;
    raw.compressDepth = false;
    ASSERT_TRUE(testing::writeRecording(seeds / "valid_range_events", info_, tiny,
                                        {testing::makeRangeFrames(info_.id, tiny, 1),
                                         {Error(ErrorCode::kTimeout, "t")},
                                         testing::makeRangeFrames(info_.id, tiny, 1, 5, 2'000'000'000)},
                                        raw));
    const PhotoMode tinyPhoto{3, 2};
    RecordingWriterOptions zipped;
    zipped.compressPhotos = true;
    ASSERT_TRUE(testing::writeRecording(seeds / "valid_photo", photoInfo_, tinyPhoto,
                                        {testing::makePhotoFrames(photoInfo_.id, tinyPhoto, 2)}, zipped));
    const std::string whole = testing::slurp(seeds / "valid_range");
    testing::spit(seeds / "broken_truncated", whole.substr(0, whole.size() - 7));
    std::string flipped = whole;
    flipped[40] = static_cast<char>(flipped[40] ^ 1);
    testing::spit(seeds / "broken_crc", flipped);
    testing::spit(seeds / "broken_no_end", whole.substr(0, whole.size() - 20));
    testing::spit(seeds / "broken_header", whole.substr(0, 12));
  }
  const auto seeds = testing::repoTestData() / "fuzz" / "replay";
  ASSERT_TRUE(std::filesystem::is_directory(seeds)) << seeds;
  int valid = 0;
  int broken = 0;
  for (const auto& entry : std::filesystem::directory_iterator(seeds)) {
    const std::string name = entry.path().filename().string();
    auto recording = Recording::load(entry.path());
    if (name.rfind("valid_", 0) == 0) {
      ++valid;
      ASSERT_TRUE(recording) << name << ": " << recording.error().toString();
      for (const auto& item : recording->items()) {
        if (const auto* f = std::get_if<RecordingFrame>(&item)) {
          const bool decoded = recording->info().kind == DeviceKind::kRange
                                   ? bool(recording->decodeRange(*f))
                                   : bool(recording->decodePhoto(*f));
          EXPECT_TRUE(decoded) << name;
        }
      }
    } else {
      ++broken;
      ASSERT_FALSE(recording) << name << " should not parse";
      EXPECT_EQ(recording.error().code(), ErrorCode::kParse) << name;
    }
  }
  EXPECT_GE(valid, 3);
  EXPECT_GE(broken, 3);
}

}  // namespace
}  // namespace station
