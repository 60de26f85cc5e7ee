// The base-class state machine and frame checks, driven through the replay source (a real adapter) with
// recordings that act out misbehaving devices.
#include <gtest/gtest.h>

#include "drivers/record/replay_source.h"
#include "tests/drivers/fixtures.h"
#include "tests/support/test_data.h"

namespace station {
namespace {

using testing::RecordingScript;

class SourceTest : public ::testing::Test {
 protected:
  std::filesystem::path dir_ = testing::makeTempDir("source_test");
  RangeMode mode_ = testing::smallRangeMode();
  DeviceInfo info_ = testing::testInfo("head_left", DeviceKind::kRange);

  std::unique_ptr<ReplayRangeSource> replay(const RecordingScript<RangeFrame>& script) {
    const auto path = dir_ / ("r" + std::to_string(count_++) + ".srec");
    Status written = testing::writeRecording(path, info_, mode_, script);
    EXPECT_TRUE(written) << written.error().toString();
    auto source = ReplayRangeSource::open(path);
    EXPECT_TRUE(source) << source.error().toString();
    return source ? std::move(*source) : nullptr;
  }
  int count_ = 0;
};

TEST_F(SourceTest, NamesOfStatesAndVerdictsAreStable) {
  EXPECT_STREQ(sourceStateName(SourceState::kIdle), "idle");
  EXPECT_STREQ(sourceStateName(SourceState::kFailed), "failed");
  EXPECT_STREQ(modeVerdictName(ModeVerdict::kAdjusted), "adjusted");
  EXPECT_STREQ(frameStatusName(FrameStatus::kPartial), "partial");
  EXPECT_STREQ(deviceKindName(DeviceKind::kPhoto), "photo");
  EXPECT_EQ(toString(RangeMode{640, 480, 30, 0.2, 5}), "640x480 @30 fps, 0.2-5 m");
}

TEST_F(SourceTest, WrongStateMessagesSayWhatToDo) {
  auto source = replay({testing::makeRangeFrames(info_.id, mode_, 2)});
  ASSERT_TRUE(source);
  auto early = source->read(0);
  ASSERT_FALSE(early);
  EXPECT_EQ(early.error().code(), ErrorCode::kFailedPrecondition);
  EXPECT_NE(early.error().message().find("head_left"), std::string::npos) << early.error().message();
  EXPECT_NE(early.error().message().find("while idle"), std::string::npos) << early.error().message();
  EXPECT_NE(early.error().message().find("start()"), std::string::npos) << early.error().message();
}

TEST_F(SourceTest, RestartAfterStopNeedsNoReconfigure) {
  auto source = replay({testing::makeRangeFrames(info_.id, mode_, 4)});
  ASSERT_TRUE(source);
  ASSERT_TRUE(source->configure(mode_));
  ASSERT_TRUE(source->start());
  auto first = source->read(0);
  ASSERT_TRUE(first);
  ASSERT_TRUE(source->stop());
  ASSERT_TRUE(source->start()) << "a stopped source with a valid configuration can start again";
  auto second = source->read(0);
  ASSERT_TRUE(second) << second.error().toString();
  EXPECT_EQ(second->sequence, first->sequence + 1) << "replay resumes where it stopped";
}

TEST_F(SourceTest, ReconfigureWhileStoppedIsAllowed) {
  auto source = replay({testing::makeRangeFrames(info_.id, mode_, 3)});
  ASSERT_TRUE(source);
  ASSERT_TRUE(source->configure(mode_));
  ASSERT_TRUE(source->start());
  ASSERT_TRUE(source->read(0));
  ASSERT_TRUE(source->stop());
  auto calibration = source->configure(mode_);
  ASSERT_TRUE(calibration) << calibration.error().toString();
  EXPECT_EQ(source->state(), SourceState::kConfigured);
  ASSERT_TRUE(source->start());
  auto frame = source->read(0);
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 1u) << "configure() rewinds a replay with a single configuration";
}

TEST_F(SourceTest, NonIncreasingSequenceIsAnAdapterBug) {
  auto frames = testing::makeRangeFrames(info_.id, mode_, 3);
  frames[2].sequence = frames[1].sequence;  // the device repeated a sequence number
  auto source = replay({frames});
  ASSERT_TRUE(source);
  ASSERT_TRUE(source->configure(mode_));
  ASSERT_TRUE(source->start());
  ASSERT_TRUE(source->read(0));
  ASSERT_TRUE(source->read(0));
  auto bad = source->read(0);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code(), ErrorCode::kInternal);
  EXPECT_NE(bad.error().message().find("sequence must increase"), std::string::npos) << bad.error().message();
  EXPECT_EQ(source->state(), SourceState::kFailed);
}

TEST_F(SourceTest, SensorTimeGoingBackIsAnAdapterBug) {
  auto frames = testing::makeRangeFrames(info_.id, mode_, 2);
  frames[1].sensorTimeNs = frames[0].sensorTimeNs;
  auto source = replay({frames});
  ASSERT_TRUE(source);
  ASSERT_TRUE(source->configure(mode_));
  ASSERT_TRUE(source->start());
  ASSERT_TRUE(source->read(0));
  auto bad = source->read(0);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code(), ErrorCode::kInternal);
  EXPECT_NE(bad.error().message().find("sensor time"), std::string::npos) << bad.error().message();
}

TEST_F(SourceTest, HostTimeGoingBackIsAnAdapterBug) {
  auto frames = testing::makeRangeFrames(info_.id, mode_, 2);
  frames[1].hostTimeNs = frames[0].hostTimeNs - 1;
  auto source = replay({frames});
  ASSERT_TRUE(source);
  ASSERT_TRUE(source->configure(mode_));
  ASSERT_TRUE(source->start());
  ASSERT_TRUE(source->read(0));
  auto bad = source->read(0);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message().find("host time"), std::string::npos) << bad.error().message();
}

TEST_F(SourceTest, SequenceMayRestartInANewRun) {
  // Two recorded runs, each counting from 1 (a device that resets its counters on start).
  const auto path = dir_ / "two_runs.srec";
  {
    auto writer = RecordingWriter::create(path, info_);
    ASSERT_TRUE(writer) << writer.error().toString();
    ASSERT_TRUE(writer->writeConfig(mode_, testing::testCalibration(mode_.width, mode_.height)));
    ASSERT_TRUE(writer->writeStart(0));
    for (const auto& f : testing::makeRangeFrames(info_.id, mode_, 2, 1, 1'000'000))
      ASSERT_TRUE(writer->writeFrame(f));
    ASSERT_TRUE(writer->writeStart(5'000'000'000));
    for (const auto& f : testing::makeRangeFrames(info_.id, mode_, 2, 1, 6'000'000'000)) {
      ASSERT_TRUE(writer->writeFrame(f));
    }
    ASSERT_TRUE(writer->close());
  }
  auto source = ReplayRangeSource::open(path);
  ASSERT_TRUE(source) << source.error().toString();
  ASSERT_TRUE((*source)->configure(mode_));
  ASSERT_TRUE((*source)->start());
  EXPECT_EQ((*source)->read(0)->sequence, 1u);
  EXPECT_EQ((*source)->read(0)->sequence, 2u);
  auto endOfRun = (*source)->read(0);
  ASSERT_FALSE(endOfRun);
  EXPECT_EQ(endOfRun.error().code(), ErrorCode::kEndOfStream);
  ASSERT_TRUE((*source)->stop());
  ASSERT_TRUE((*source)->start());
  auto second = (*source)->read(0);
  ASSERT_TRUE(second) << second.error().toString();
  EXPECT_EQ(second->sequence, 1u) << "the second recorded run starts again from 1";
  EXPECT_EQ(second->sensorTimeNs, 6'000'000'000);
}

TEST_F(SourceTest, WrongSizedFrameIsAnAdapterBugButCorruptFramesMayBeEmpty) {
  auto frames = testing::makeRangeFrames(info_.id, mode_, 3);
  frames[1].status = FrameStatus::kCorrupt;
  frames[1].depth = DepthImage();
  frames[2].depth = DepthImage(mode_.width - 1, mode_.height, 1);
  auto source = replay({frames});
  ASSERT_TRUE(source);
  ASSERT_TRUE(source->configure(mode_));
  ASSERT_TRUE(source->start());
  ASSERT_TRUE(source->read(0));
  auto corrupt = source->read(0);
  ASSERT_TRUE(corrupt) << corrupt.error().toString();
  EXPECT_EQ(corrupt->status, FrameStatus::kCorrupt);
  EXPECT_TRUE(corrupt->depth.empty());
  auto bad = source->read(0);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code(), ErrorCode::kInternal);
  EXPECT_NE(bad.error().message().find("31x24"), std::string::npos) << bad.error().message();
}

TEST_F(SourceTest, FailedSourceRecoversThroughStopAndConfigure) {
  // Recorded: 2 frames, a disconnect, then the device came back (Config + Start) with 2 more frames.
  const auto path = dir_ / "reconnect.srec";
  {
    auto writer = RecordingWriter::create(path, info_);
    ASSERT_TRUE(writer);
    const Calibration calibration = testing::testCalibration(mode_.width, mode_.height);
    ASSERT_TRUE(writer->writeConfig(mode_, calibration));
    ASSERT_TRUE(writer->writeStart(0));
    for (const auto& f : testing::makeRangeFrames(info_.id, mode_, 2, 1, 1'000'000))
      ASSERT_TRUE(writer->writeFrame(f));
    ASSERT_TRUE(writer->writeEvent(Error(ErrorCode::kDisconnected, "USB reset"), 100'000'000));
    ASSERT_TRUE(writer->writeConfig(mode_, calibration));
    ASSERT_TRUE(writer->writeStart(200'000'000));
    for (const auto& f : testing::makeRangeFrames(info_.id, mode_, 2, 50, 300'000'000)) {
      ASSERT_TRUE(writer->writeFrame(f));
    }
    ASSERT_TRUE(writer->close());
  }
  auto opened = ReplayRangeSource::open(path);
  ASSERT_TRUE(opened) << opened.error().toString();
  auto& source = **opened;
  ASSERT_TRUE(source.configure(mode_));
  ASSERT_TRUE(source.start());
  ASSERT_TRUE(source.read(0));
  ASSERT_TRUE(source.read(0));
  auto gone = source.read(0);
  ASSERT_FALSE(gone);
  EXPECT_EQ(gone.error().code(), ErrorCode::kDisconnected);
  EXPECT_NE(gone.error().message().find("USB reset"), std::string::npos);
  EXPECT_EQ(source.state(), SourceState::kFailed);
  auto configureFailed = source.configure(mode_);
  ASSERT_FALSE(configureFailed);
  EXPECT_EQ(configureFailed.error().code(), ErrorCode::kFailedPrecondition);
  EXPECT_NE(configureFailed.error().message().find("stop()"), std::string::npos);
  ASSERT_TRUE(source.stop());
  ASSERT_TRUE(source.configure(mode_));
  ASSERT_TRUE(source.start());
  auto back = source.read(0);
  ASSERT_TRUE(back) << back.error().toString();
  EXPECT_EQ(back->sequence, 50u) << "the replay continues with the reconnected run";
}

TEST_F(SourceTest, ReplayRefusesTheOtherKind) {
  const auto path = dir_ / "range.srec";
  ASSERT_TRUE(testing::writeRecording(path, info_, mode_, {testing::makeRangeFrames(info_.id, mode_, 1)}));
  auto asPhoto = ReplayPhotoSource::open(path);
  ASSERT_FALSE(asPhoto);
  EXPECT_EQ(asPhoto.error().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(asPhoto.error().message().find("range device"), std::string::npos) << asPhoto.error().message();
}

TEST_F(SourceTest, InvalidModeIsRefusedAndLeavesTheStateAlone) {
  auto source = replay({testing::makeRangeFrames(info_.id, mode_, 2)});
  ASSERT_TRUE(source);
  RangeMode bad = mode_;
  bad.width = 0;
  RangeMode checked = bad;
  EXPECT_EQ(source->validate(checked).verdict, ModeVerdict::kInvalid);
  auto refused = source->configure(bad);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(refused.error().message().find("0x24"), std::string::npos) << refused.error().message();
  EXPECT_EQ(source->state(), SourceState::kIdle);
  EXPECT_FALSE(source->mode());
  ASSERT_TRUE(source->configure(mode_));
  auto again = source->configure(bad);
  ASSERT_FALSE(again);
  EXPECT_EQ(source->state(), SourceState::kConfigured) << "a refused mode keeps the previous configuration";
  EXPECT_TRUE(source->start());
}

}  // namespace
}  // namespace station
