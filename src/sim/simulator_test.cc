#include "omniguide/sim/simulator.h"

#include <gtest/gtest.h>

#include "omniguide/optics/camera_io.h"
#include "testing/test_support.h"

namespace omniguide::sim {
namespace {

struct RunLog {
  std::vector<robot::SonarScan> scans;
  std::vector<Pose2> odometry;
  cv::Mat last_frame;
  Pose2 truth;
};

RunLog RunSimulation(const World& world, std::uint64_t seed, double seconds) {
  const optics::TwoMirrorCamera camera =
      *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  std::unique_ptr<Simulator> sim = *Simulator::Create(world, camera, {}, seed);
  RunLog log;
  EXPECT_TRUE(sim->drive().Command({0.6, 0.05}).ok());
  while (sim->clock().Now() < seconds) {
    sim->Step();
    log.scans.push_back(sim->sonar().Read());
    log.odometry.push_back(sim->drive().ReadOdometry().pose);
  }
  log.last_frame = sim->camera().Capture()->image;
  log.truth = sim->true_pose();
  return log;
}

TEST(SimulatorTest, SameWorldAndSeedGiveTheSameBytes) {
  const World world = *LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
  const RunLog a = RunSimulation(world, 11, 2.0), b = RunSimulation(world, 11, 2.0),
               c = RunSimulation(world, 12, 2.0);
  ASSERT_EQ(a.scans.size(), b.scans.size());
  for (std::size_t i = 0; i < a.scans.size(); ++i) {
    EXPECT_EQ(a.scans[i].ranges, b.scans[i].ranges);
    EXPECT_EQ(a.scans[i].stamps, b.scans[i].stamps);
    EXPECT_EQ(a.odometry[i].x, b.odometry[i].x);
  }
  EXPECT_EQ(cv::norm(a.last_frame, b.last_frame, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.last_frame, c.last_frame, cv::NORM_L1), 0.0);
  bool sonar_differs = false;
  for (std::size_t i = 0; i < a.scans.size(); ++i)
    sonar_differs |= a.scans[i].ranges != c.scans[i].ranges;
  EXPECT_TRUE(sonar_differs);
  // The robot moved, and the odometer is not the truth.
  EXPECT_GT(a.truth.x, 0.5);
}

TEST(SimulatorTest, ExposureIsRangeCheckedAndChangesTheImage) {
  const World world = *LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
  const optics::TwoMirrorCamera camera =
      *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  std::unique_ptr<Simulator> sim = *Simulator::Create(world, camera);
  const cv::Mat nominal = sim->camera().Capture()->image;
  EXPECT_FALSE(sim->camera().SetExposure(100.0).ok());
  EXPECT_FALSE(sim->camera().SetExposure(std::nan("")).ok());
  ASSERT_TRUE(sim->camera().SetExposure(0.5).ok());
  const robot::OmniFrame dim = *sim->camera().Capture();
  EXPECT_DOUBLE_EQ(dim.exposure, 0.5);
  EXPECT_LT(cv::mean(dim.image)[1], 0.7 * cv::mean(nominal)[1]);
  EXPECT_FALSE(sim->drive().Command({std::nan(""), 0.0}).ok());
}

TEST(SimulatorTest, DistanceTriggeredHandStaysForItsDuration) {
  World world = *LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
  HandEvent hand;
  hand.start_distance = 0.3;
  hand.duration = 1.0;
  hand.region = HandRegion::kLeft;
  world.hands = {hand};
  const optics::TwoMirrorCamera camera =
      *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  std::unique_ptr<Simulator> sim = *Simulator::Create(world, camera);
  ASSERT_TRUE(sim->drive().Command({0.3, 0.0}).ok());
  std::optional<double> first_seen, last_seen;
  while (sim->clock().Now() < 6.0) {
    sim->Step();
    const DynamicState now =
        sim->DynamicAt(sim->true_pose(), sim->time(), sim->drive().ReadOdometry().distance, true);
    if (!now.hand.empty()) {
      if (!first_seen) first_seen = sim->time();
      last_seen = sim->time();
    }
  }
  ASSERT_TRUE(first_seen.has_value());
  EXPECT_NEAR(*last_seen - *first_seen, 1.0, 0.02);
}

}  // namespace
}  // namespace omniguide::sim
