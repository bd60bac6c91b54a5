#include "omniguide/vision/hand_commands.h"

#include <gtest/gtest.h>

#include <vector>

namespace omniguide::vision {
namespace {

// Holds `sighting` for `frames` frames, then no hand for 3; returns the commands issued.
std::vector<CommandEvent> Touch(HandCommandDecoder& decoder, HandSighting sighting,
                                int frames = 6) {
  std::vector<CommandEvent> events;
  for (int i = 0; i < frames; ++i) {
    if (auto e = decoder.Update(sighting)) events.push_back(*e);
  }
  for (int i = 0; i < 3; ++i) decoder.Update(HandSighting::kNone);
  return events;
}

TEST(HandCommandsTest, UpCounterFollowsTable52WithTheC2Confirmation) {
  HandCommandDecoder decoder;
  const std::vector<GuidanceCommand> expected = {
      GuidanceCommand::kStopAndEndGuideLine, GuidanceCommand::kStop, GuidanceCommand::kGoForward,
      GuidanceCommand::kStop, GuidanceCommand::kGoForward};
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const std::vector<CommandEvent> events = Touch(decoder, HandSighting::kUp);
    ASSERT_EQ(events.size(), 1u) << "touch " << k + 1;  // held 6 frames: one command
    EXPECT_EQ(events[0].command, expected[k]) << "C = " << k + 1;
    EXPECT_EQ(events[0].up_count, static_cast<int>(k + 1));
    EXPECT_EQ(events[0].confirmation, k == 1);  // C = 2 (ERRATA 17)
  }
  // DOWN resumes guide-line following and resets the counter.
  EXPECT_EQ(Touch(decoder, HandSighting::kDown)[0].command, GuidanceCommand::kResumeGuideLine);
  EXPECT_EQ(decoder.up_count(), 0);
  EXPECT_EQ(Touch(decoder, HandSighting::kUp)[0].command, GuidanceCommand::kStopAndEndGuideLine);
}

TEST(HandCommandsTest, TurnsAndFinish) {
  HandCommandDecoder decoder;
  EXPECT_EQ(Touch(decoder, HandSighting::kLeft)[0].command, GuidanceCommand::kTurnLeft);
  EXPECT_EQ(Touch(decoder, HandSighting::kRight)[0].command, GuidanceCommand::kTurnRight);
  EXPECT_EQ(Touch(decoder, HandSighting::kLeftRight)[0].command, GuidanceCommand::kFinishLearning);
  EXPECT_EQ(ToString(GuidanceCommand::kFinishLearning), "finish_learning");
}

TEST(HandCommandsTest, DebouncesFlickerAndBriefTouches) {
  HandCommandDecoder decoder;
  // Two frames are not enough (3 needed); a flicker between regions never settles.
  EXPECT_TRUE(Touch(decoder, HandSighting::kUp, 2).empty());
  for (int i = 0; i < 10; ++i) {
    EXPECT_FALSE(decoder.Update(i % 2 ? HandSighting::kLeft : HandSighting::kRight).has_value());
  }
  // A hand that stays: one command, however long it stays.
  for (int i = 0; i < 3; ++i) decoder.Update(HandSighting::kNone);
  int commands = 0;
  for (int i = 0; i < 50; ++i) commands += decoder.Update(HandSighting::kLeft).has_value();
  EXPECT_EQ(commands, 1);
  // A one-frame gap does not re-arm (frames_to_release = 2).
  decoder.Update(HandSighting::kNone);
  for (int i = 0; i < 5; ++i) commands += decoder.Update(HandSighting::kLeft).has_value();
  EXPECT_EQ(commands, 1);
}

TEST(HandCommandsTest, LostFramesBetweenSightingsOfOneHandCountTowardTheHold) {
  // A 1 s hold at 5 Hz with 3 of its 5 frames lost (obstacles.yaml, 20 % frame loss, seed 1):
  // seen, lost, lost, seen, lost. The hand was there on both sides of the gap: a command.
  HandCommandDecoder decoder;
  EXPECT_FALSE(decoder.Update(HandSighting::kLeftRight).has_value());
  decoder.MissedFrame();
  decoder.MissedFrame();
  const std::optional<CommandEvent> finish = decoder.Update(HandSighting::kLeftRight);
  ASSERT_TRUE(finish.has_value());
  EXPECT_EQ(finish->command, GuidanceCommand::kFinishLearning);

  // One sighting and then nothing but lost frames is not a command (one frame can be a
  // false skin blob) ...
  HandCommandDecoder alone;
  EXPECT_FALSE(alone.Update(HandSighting::kUp).has_value());
  for (int i = 0; i < 10; ++i) alone.MissedFrame();
  EXPECT_EQ(alone.up_count(), 0);
  // ... nor are two sightings of different hands around a gap, nor a gap closed by no hand.
  EXPECT_FALSE(alone.Update(HandSighting::kLeft).has_value());
  alone.MissedFrame();
  alone.MissedFrame();
  EXPECT_FALSE(alone.Update(HandSighting::kRight).has_value());
  alone.MissedFrame();
  EXPECT_FALSE(alone.Update(HandSighting::kNone).has_value());
  EXPECT_FALSE(alone.Update(HandSighting::kRight).has_value());
  EXPECT_FALSE(alone.Update(HandSighting::kRight).has_value());
  EXPECT_TRUE(alone.Update(HandSighting::kRight).has_value());  // three frames in a row
  // Lost frames release nothing: the hand still on the enclosure gives no second command.
  for (int i = 0; i < 5; ++i) alone.MissedFrame();
  EXPECT_FALSE(alone.Update(HandSighting::kRight).has_value());
}

}  // namespace
}  // namespace omniguide::vision
