#include "omniguide/sim/simulator.h"

#include <gtest/gtest.h>

#include "omniguide/core/text_io.h"
#include "omniguide/core/units.h"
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

// The times the hand appears (rising edges) while the robot drives at `speed` for `seconds`
// with one hand event at 0.3 m driven.
std::vector<double> HandAppearances(HandRegion region, double speed, double seconds, int* retries) {
  World world = *LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
  HandEvent hand;
  hand.start_distance = 0.3;
  hand.duration = 1.0;
  hand.region = region;
  world.hands = {hand};
  const optics::TwoMirrorCamera camera =
      *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  std::unique_ptr<Simulator> sim = *Simulator::Create(world, camera);
  EXPECT_TRUE(sim->drive().Command({0.3, 0.0}).ok());
  std::vector<double> appeared;
  bool shown = false;
  while (sim->clock().Now() < seconds) {
    sim->Step();
    // Once the hand is there, the robot goes on at `speed` (0: it read the touch and stopped).
    if (!appeared.empty()) {
      EXPECT_TRUE(sim->drive().Command({speed, 0.0}).ok());
    }
    const DynamicState now =
        sim->DynamicAt(sim->true_pose(), sim->time(), sim->drive().ReadOdometry().distance, true);
    if (!now.hand.empty() && !shown) appeared.push_back(sim->time());
    shown = !now.hand.empty();
  }
  *retries = sim->hand_retries();
  return appeared;
}

TEST(SimulatorTest, TheTeacherTouchesAgainWhenTheEndOfTheLessonWentUnread) {
  int retries = 0;
  // The robot drives on through LEFT + RIGHT: touched again every duration + retry_after s.
  const std::vector<double> unread = HandAppearances(HandRegion::kLeftRight, 0.3, 10.0, &retries);
  ASSERT_EQ(unread.size(), 3u);
  EXPECT_NEAR(unread[1] - unread[0], 1.0 + HandEvent{}.retry_after, 0.02);
  EXPECT_NEAR(unread[2] - unread[1], 1.0 + HandEvent{}.retry_after, 0.02);
  EXPECT_EQ(retries, 2);
  // It stopped: the touch was read, once.
  EXPECT_EQ(HandAppearances(HandRegion::kLeftRight, 0.0, 10.0, &retries).size(), 1u);
  EXPECT_EQ(retries, 0);
  // Other poses have no sign of being missed: once, whatever the robot does.
  EXPECT_EQ(HandAppearances(HandRegion::kLeft, 0.3, 10.0, &retries).size(), 1u);
  EXPECT_EQ(retries, 0);
}

// The nearest hit straight ahead of the robot at `pose` along a ray from `height` (m).
std::optional<Hit> RayAhead(const Simulator& sim, const DynamicState& dynamic, double height,
                            double pitch = 0.0) {
  const Pose2& pose = dynamic.T_world_base;
  const Eigen::Vector3f origin(static_cast<float>(pose.x), static_cast<float>(pose.y),
                               static_cast<float>(height));
  const Eigen::Vector3f direction(static_cast<float>(std::cos(pitch) * std::cos(pose.yaw)),
                                  static_cast<float>(std::cos(pitch) * std::sin(pose.yaw)),
                                  static_cast<float>(std::sin(pitch)));
  return sim.scene().Intersect(origin, direction, dynamic, 0.3f, 30.0f);
}

TEST(SimulatorTest, GuideTimeObstaclesAreAbsentWhileTeachingAndAppearWhenTriggered) {
  const World world = *LoadWorldYaml(testing::SourcePath("config/worlds/obstacles.yaml"));
  const optics::TwoMirrorCamera camera =
      *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  SimulatorOptions teach_options, guide_options;
  guide_options.guided_person = true;
  std::unique_ptr<Simulator> teach = *Simulator::Create(world, camera, teach_options);
  std::unique_ptr<Simulator> guide = *Simulator::Create(world, camera, guide_options);
  // The box in mid-sidewalk at x = 14 m, 0.8 m tall: 0.5 m up, straight ahead from x = 10.
  const Pose2 before_box{10.0, 0.0, 0.0};
  const std::optional<Hit> taught = RayAhead(*teach, teach->DynamicAt(before_box, 1.0, 10.0), 0.5);
  const std::optional<Hit> guided = RayAhead(*guide, guide->DynamicAt(before_box, 1.0, 10.0), 0.5);
  EXPECT_TRUE(!taught || taught->kind != SurfaceKind::kObstacle);
  ASSERT_TRUE(guided.has_value());
  EXPECT_EQ(guided->kind, SurfaceKind::kObstacle);
  EXPECT_NEAR(guided->t, 14.0 - 0.25 - 10.0, 1e-3);
  // The road works at x = 62 m appear once the robot has driven 57 m and clear 12 s later.
  const Pose2 before_works{58.0, 0.0, 0.0};
  const auto works_hit = [&](double time, double distance) {
    const std::optional<Hit> hit =
        RayAhead(*guide, guide->DynamicAt(before_works, time, distance), 0.5);
    return hit && hit->kind == SurfaceKind::kObstacle && hit->index == 5;
  };
  EXPECT_FALSE(works_hit(60.0, 56.0));
  EXPECT_TRUE(works_hit(60.0, 58.0));
  // The sign board: its underside 1.6 m up, so a ray at 1.0 m passes under it and one at
  // 1.8 m meets it.
  const Pose2 before_sign{64.0, 0.0, 0.0};
  const DynamicState at_sign = guide->DynamicAt(before_sign, 60.0, 64.0);
  const std::optional<Hit> low = RayAhead(*guide, at_sign, 1.0);
  EXPECT_TRUE(!low || low->kind != SurfaceKind::kObstacle || low->index != 6);
  const std::optional<Hit> high = RayAhead(*guide, at_sign, 1.8);
  ASSERT_TRUE(high.has_value());
  EXPECT_EQ(high->kind, SurfaceKind::kObstacle);
  EXPECT_EQ(high->index, 6);
  EXPECT_NEAR(high->t, 68.0 - 0.05 - 64.0, 1e-3);
}

TEST(SimulatorTest, APedestrianAppearsByDistanceIsSeenByTheFrontSonarsAndWalksAway) {
  World world = *LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
  Pedestrian pedestrian;
  pedestrian.path = {{2.0, 0.0}, {2.0, 2.8}};
  pedestrian.speed = 1.0;
  pedestrian.wait = 2.0;
  pedestrian.presence.guide_only = true;
  pedestrian.presence.from_distance = 0.2;
  world.pedestrians = {pedestrian};
  world.noise.sonar_dropout = 0.0;
  const optics::TwoMirrorCamera camera =
      *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  SimulatorOptions options;
  options.guided_person = true;
  std::unique_ptr<Simulator> sim = *Simulator::Create(world, camera, options);
  ASSERT_TRUE(sim->drive().Command({0.3, 0.0}).ok());
  std::optional<double> appeared;
  double nearest_ahead_while_there = 0.0;
  while (sim->clock().Now() < 2.5) {
    sim->Step();
    if (sim->drive().ReadOdometry().distance >= 0.2 && !appeared) appeared = sim->time();
  }
  ASSERT_TRUE(appeared.has_value());
  ASSERT_TRUE(sim->drive().Command({0.0, 0.0}).ok());
  while (sim->clock().Now() < *appeared + 1.9) sim->Step();
  // Transducers 3 and 4 face 10° either side of ahead: they see the nearer leg (the pedestrian
  // faces across, legs 0.075 m either side of 2 m along x), less its radius, where the robot
  // stopped and the sonar's 0.166 m before the axle.
  const robot::SonarScan scan = sim->sonar().Read();
  nearest_ahead_while_there = 1e9;
  for (int i : {3, 4}) {
    if (scan.ranges[i])
      nearest_ahead_while_there = std::min(nearest_ahead_while_there, *scan.ranges[i]);
  }
  const double expected =
      2.0 - 0.075 - 0.055 - sim->true_pose().x - robot::PioneerSonarRing()[3].position_base.x();
  EXPECT_NEAR(nearest_ahead_while_there, expected, 0.05);
  // After its wait it walks 2.8 m off the robot's line.
  while (sim->clock().Now() < *appeared + 6.0) sim->Step();
  const robot::SonarScan later = sim->sonar().Read();
  for (int i : {3, 4}) {
    EXPECT_TRUE(!later.ranges[i].has_value() || *later.ranges[i] > 1.5) << i;
  }
  // Not there in the teach phase.
  std::unique_ptr<Simulator> teach = *Simulator::Create(world, camera);
  const DynamicState taught = teach->DynamicAt({0.0, 0.0, 0.0}, 1.0, 1.0);
  EXPECT_TRUE(taught.pedestrians.empty());
}

// Issue 14's faults, each doing what world.yaml says, from the same seed the same way. The
// camera is the shipped one on a 16x smaller sensor: the faults act on whole frames.
std::unique_ptr<Simulator> FaultySimulator(const std::string& faults_yaml) {
  std::string text = *ReadFile(testing::SourcePath("config/worlds/straight_short.yaml"));
  text += "\nfaults:\n" + faults_yaml;
  Expected<World> world = ParseWorldYaml(text, "faults.yaml");
  EXPECT_TRUE(world) << world.error().message;
  const optics::TwoMirrorCameraConfig config = testing::ScaledDown(
      optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"))->config(), 16);
  return *Simulator::Create(*world, *optics::TwoMirrorCamera::Create(config), {}, 5);
}

void StepTo(Simulator& sim, double time) {
  while (sim.clock().Now() < time - 1e-9) sim.Step();
}

TEST(SimulatorFaultsTest, FramesDropAtTheirRateAndFreezeWhereTold) {
  std::unique_ptr<Simulator> sim = FaultySimulator("  frame_drop_rate: 0.3\n");
  int lost = 0;
  std::vector<bool> pattern;
  for (int k = 0; k < 200; ++k) {
    const Expected<robot::OmniFrame> f = sim->camera().Capture();
    pattern.push_back(f.has_value());
    lost += !f;
    if (!f) {
      EXPECT_NE(f.error().message.find("frame_drop_rate"), std::string::npos);
    }
  }
  EXPECT_NEAR(lost / 200.0, 0.3, 0.08);
  // The same seed drops the same frames.
  std::unique_ptr<Simulator> again = FaultySimulator("  frame_drop_rate: 0.3\n");
  for (int k = 0; k < 200; ++k) EXPECT_EQ(again->camera().Capture().has_value(), pattern[k]) << k;
  // Frozen: the image sent before, again, with the time of now.
  std::unique_ptr<Simulator> frozen = FaultySimulator("  frames_frozen: [[1.0, 1.5]]\n");
  StepTo(*frozen, 0.9);
  const cv::Mat before = frozen->camera().Capture()->image;
  StepTo(*frozen, 1.2);
  const robot::OmniFrame during = *frozen->camera().Capture();
  EXPECT_EQ(cv::norm(during.image, before, cv::NORM_INF), 0.0);
  EXPECT_NEAR(during.stamp, 1.2, 1e-9);
  StepTo(*frozen, 1.6);
  EXPECT_GT(cv::norm(frozen->camera().Capture()->image, before, cv::NORM_INF), 0.0);
}

TEST(SimulatorFaultsTest, AStuckExposureAcceptsChangesAndKeepsItsValue) {
  std::unique_ptr<Simulator> sim = FaultySimulator("  exposure_stuck: [[0.5, 2.0]]\n");
  ASSERT_TRUE(sim->camera().SetExposure(1.5).ok());
  EXPECT_DOUBLE_EQ(sim->camera().exposure(), 1.5);
  StepTo(*sim, 1.0);
  EXPECT_TRUE(sim->camera().SetExposure(0.5).ok());
  EXPECT_DOUBLE_EQ(sim->camera().exposure(), 1.5);
  StepTo(*sim, 2.0);
  EXPECT_TRUE(sim->camera().SetExposure(0.5).ok());
  EXPECT_DOUBLE_EQ(sim->camera().exposure(), 0.5);
}

TEST(SimulatorFaultsTest, DeadTransducersAreSilentAndSpikesAreNearPhantoms) {
  std::unique_ptr<Simulator> sim = FaultySimulator(
      "  sonar_dead: [3, 12]\n  sonar_spike_rate: 0.2\n  sonar_spike_range: [0.2, 0.4]\n");
  int readings = 0, phantoms = 0;
  for (int k = 0; k < 300; ++k) {
    sim->Step();
    const robot::SonarScan scan = sim->sonar().Read();
    EXPECT_FALSE(scan.ranges[3].has_value());
    EXPECT_FALSE(scan.ranges[12].has_value());
    for (int i = 0; i < robot::kSonarCount; ++i) {
      if (i == 3 || i == 12 || !scan.ranges[i]) continue;
      ++readings;
      // Nothing in straight_short stands within 0.4 m of the start: those are phantoms.
      phantoms += *scan.ranges[i] >= 0.2 && *scan.ranges[i] <= 0.4;
    }
  }
  EXPECT_GT(phantoms, 0);
  EXPECT_LT(phantoms, readings);
}

TEST(SimulatorFaultsTest, AWheelSlipJumpsTheOdometryInTheRobotsFrame) {
  std::unique_ptr<Simulator> slipping =
      FaultySimulator("  odometry_jumps: [{time: 1.0, dx: 0.3, dyaw_deg: 5}]\n");
  std::unique_ptr<Simulator> clean = FaultySimulator("  frames_lost: []\n");
  for (Simulator* sim : {slipping.get(), clean.get()}) {
    ASSERT_TRUE(sim->drive().Command({0.4, 0.0}).ok());
    StepTo(*sim, 0.95);
  }
  EXPECT_NEAR(slipping->drive().ReadOdometry().pose.x, clean->drive().ReadOdometry().pose.x, 1e-12);
  StepTo(*slipping, 2.0);
  StepTo(*clean, 2.0);
  const robot::Odometry a = slipping->drive().ReadOdometry(), b = clean->drive().ReadOdometry();
  // Heading straight along x, the 0.3 m forward slip adds to x, the 5 deg to the yaw.
  EXPECT_NEAR(a.pose.yaw - b.pose.yaw, DegToRad(5.0), 1e-9);
  EXPECT_GT(a.pose.x - b.pose.x, 0.29);
  EXPECT_NEAR(a.distance - b.distance, 0.3, 1e-9);
  // The truth does not slip.
  EXPECT_NEAR(slipping->true_pose().x, clean->true_pose().x, 1e-12);
}

TEST(SimulatorFaultsTest, TheFaultsBlockIsValidated) {
  const auto refused = [](const std::string& faults, const std::string& what) {
    std::string text = *ReadFile(testing::SourcePath("config/worlds/straight_short.yaml"));
    const Expected<World> w = ParseWorldYaml(text + "\nfaults:\n" + faults, "f.yaml");
    if (w) return ::testing::AssertionFailure() << "accepted " << faults;
    if (w.error().message.find(what) == std::string::npos)
      return ::testing::AssertionFailure() << w.error().message;
    return ::testing::AssertionSuccess();
  };
  EXPECT_TRUE(refused("  frame_drop_rate: 1.0\n", "faults.frame_drop_rate"));
  EXPECT_TRUE(refused("  sonar_spike_rate: -0.1\n", "faults.sonar_spike_rate"));
  EXPECT_TRUE(refused("  sonar_spike_range: [0.5, 0.2]\n", "faults.sonar_spike_range"));
  EXPECT_TRUE(refused("  sonar_dead: [16]\n", "transducer 16"));
  EXPECT_TRUE(refused("  sonar_dead: [1.5]\n", "faults.sonar_dead"));
  EXPECT_TRUE(refused("  frames_frozen: [[2, 1]]\n", "faults.frames_frozen"));
  EXPECT_TRUE(refused("  odometry_jumps: [{time: 1, dx: 5}]\n", "a slip, not a teleport"));
  EXPECT_TRUE(refused("  odometry_jumps: [{time: 1, dz: 5}]\n", "unknown key"));
  EXPECT_TRUE(refused("  lighting_jumps: [{start: 3, end: 2, gain: 2}]\n", "must be after"));
  EXPECT_TRUE(refused("  lighting_jumps: [{start: 1, end: 2, gain: 20}]\n", "[0, 10]"));
  EXPECT_TRUE(refused("  gremlins: 3\n", "unknown key"));
  // A lighting jump is a cloud with no ramp.
  std::string text = *ReadFile(testing::SourcePath("config/worlds/straight_short.yaml"));
  const Expected<World> w = ParseWorldYaml(
      text + "\nfaults:\n  lighting_jumps: [{start: 4, end: 9, gain: 2.5}]\n", "f.yaml");
  ASSERT_TRUE(w) << w.error().message;
  ASSERT_FALSE(w->lighting.clouds.empty());
  EXPECT_EQ(w->lighting.clouds.back().ramp, 0.0);
  EXPECT_EQ(w->lighting.clouds.back().gain, 2.5);
}

}  // namespace
}  // namespace omniguide::sim
