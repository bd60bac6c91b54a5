#include "omniguide/mission/perception_step.h"

#include <gtest/gtest.h>

#include "omniguide/core/text_io.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "testing/test_support.h"

namespace omniguide::mission {
namespace {

// The simulator with a faults block, its camera on a 16x smaller sensor (whole frames matter).
std::unique_ptr<sim::Simulator> WithFaults(const std::string& faults) {
  const std::string text =
      *ReadFile(testing::SourcePath("config/worlds/straight_short.yaml")) + "\nfaults:\n" + faults;
  const sim::World world = *sim::ParseWorldYaml(text, "faults.yaml");
  const optics::TwoMirrorCameraConfig config = testing::ScaledDown(
      optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"))->config(), 16);
  return *sim::Simulator::Create(world, *optics::TwoMirrorCamera::Create(config), {}, 3);
}

TEST(PerceptionStepTest, RetriesRideOutLostFramesAndNameTheirCount) {
  std::unique_ptr<sim::Simulator> sim = WithFaults("  frame_drop_rate: 0.5\n");
  int single_failures = 0;
  for (int k = 0; k < 40; ++k) single_failures += !CaptureWithRetries(sim->camera(), 1);
  EXPECT_GT(single_failures, 5);  // one capture alone fails about half the time
  for (int k = 0; k < 40; ++k) EXPECT_TRUE(CaptureWithRetries(sim->camera(), 20)) << k;
  // A camera that sends nothing: the error says how many captures were tried.
  std::unique_ptr<sim::Simulator> dead = WithFaults("  frames_lost: [[0, 100]]\n");
  const Expected<robot::OmniFrame> none = CaptureWithRetries(dead->camera(), 4);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("frames_lost"), std::string::npos);
  EXPECT_NE(none.error().message.find("4 captures tried"), std::string::npos);
}

TEST(PerceptionStepTest, AFrozenCameraIsSeenAndANoisyOneNever) {
  std::unique_ptr<sim::Simulator> sim = WithFaults("  frames_frozen: [[1.0, 2.0]]\n");
  RepeatedFrameDetector detector;
  int repeated_before = 0, repeated_during = 0, frames_during = 0;
  while (sim->clock().Now() < 3.0) {
    for (int s = 0; s < 20; ++s) sim->Step();  // 5 Hz
    const robot::OmniFrame frame = *sim->camera().Capture();
    const bool repeated = detector.Repeated(frame.image);
    const bool frozen = sim->clock().Now() >= 1.0 && sim->clock().Now() < 2.0;
    if (frozen) {
      repeated_during += repeated;
      ++frames_during;
    } else if (sim->clock().Now() < 1.0) {
      repeated_before += repeated;
    }
  }
  EXPECT_EQ(repeated_before, 0);  // sensor noise: no two frames alike, even standing still
  EXPECT_EQ(repeated_during, frames_during);
  EXPECT_GE(frames_during, 4);
}

}  // namespace
}  // namespace omniguide::mission
