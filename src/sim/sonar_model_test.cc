#include "omniguide/sim/sonar_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "testing/test_support.h"

namespace omniguide::sim {
namespace {

World Straight() {
  return *LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
}
optics::TwoMirrorCamera ShippedCamera() {
  return *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
}

TEST(SonarModelTest, AWallReadsItsDistanceOnTheSonarsFacingIt) {
  World world = Straight();
  world.follower.enabled = false;
  const double wall_x = 2.5;  // a wide, tall box across the sidewalk ahead
  Obstacle wall;
  wall.position = {wall_x + 0.1, 0.0};
  wall.size = {0.2, 2.8, 1.5};
  world.obstacles.push_back(wall);
  const Scene scene(world);
  const SonarModel sonar(scene, world.noise, 99);
  DynamicState dynamic;
  dynamic.T_world_base = {0.0, 0.0, 0.0};
  dynamic.robot_body = Scene::RobotBody(dynamic.T_world_base);
  for (const int i : {3, 4}) {  // ±10°, facing the wall
    const robot::SonarMount& unit = robot::PioneerSonarRing()[i];
    const double expected = (wall_x - unit.position_base.x()) / std::cos(unit.heading) *
                            std::cos(7.5 * M_PI / 180.0);  // the cone's nearest ray
    const std::optional<double> truth = sonar.TrueRange(i, dynamic);
    ASSERT_TRUE(truth.has_value());
    EXPECT_NEAR(*truth, expected, 0.05) << "sonar " << i;
    // Noisy firings scatter around the truth by the configured sigma.
    double sum = 0.0;
    int echoes = 0;
    for (int k = 0; k < 200; ++k) {
      const std::optional<double> r = sonar.Fire(i, 0.32 * k, dynamic);
      if (!r) continue;
      ++echoes;
      sum += *r;
      EXPECT_NEAR(*r, *truth,
                  5.0 * (world.noise.sonar_sigma + world.noise.sonar_relative_sigma * *truth));
    }
    EXPECT_GT(echoes, 180);  // 2 % drop-outs
    EXPECT_NEAR(sum / echoes, *truth, 0.01);
  }
  // The rear sonars see no wall.
  EXPECT_FALSE(sonar.TrueRange(11, dynamic).has_value());
}

TEST(SonarModelTest, FollowerLegsAreSeenBehindUpToRangeOnly) {
  const optics::TwoMirrorCamera camera = ShippedCamera();
  const auto rear_readings = [&](bool follower, double gap) {
    World world = Straight();
    world.follower.enabled = follower;
    world.follower.start_gap = gap;
    world.follower.speed = {{0.0, 0.0}};  // standing
    const std::unique_ptr<Simulator> sim = *Simulator::Create(world, camera);
    return sim->SonarAt({0.0, 0.0, 0.0}, 1.0);
  };
  const robot::SonarScan empty = rear_readings(false, 1.0);
  for (const double gap : {0.5, 1.0, 1.5, 2.0, 2.5}) {
    const robot::SonarScan scan = rear_readings(true, gap);
    double nearest = 1e9;
    for (int i = 9; i <= 14; ++i) {
      if (scan.ranges[i] && (!empty.ranges[i] || *scan.ranges[i] < *empty.ranges[i] - 0.05)) {
        nearest = std::min(nearest, *scan.ranges[i]);
      }
    }
    // The legs stand `gap` behind the axle (± half a step); the rear sonars sit ~0.25 m back.
    EXPECT_LT(nearest, gap + 0.1) << "gap " << gap;
    EXPECT_GT(nearest, gap - 0.25 - 0.4) << "gap " << gap;
  }
  const robot::SonarScan far = rear_readings(true, 6.0);
  for (int i = 9; i <= 14; ++i) {
    EXPECT_EQ(far.ranges[i].has_value(), empty.ranges[i].has_value()) << i;
    if (far.ranges[i] && empty.ranges[i]) {
      EXPECT_DOUBLE_EQ(*far.ranges[i], *empty.ranges[i]) << i;
    }
  }
}

TEST(SonarModelTest, FiringScheduleAndDeterminism) {
  const World world = Straight();
  const Scene scene(world);
  const SonarModel a(scene, world.noise, 5), b(scene, world.noise, 5), c(scene, world.noise, 6);
  // Two arrays, one transducer each per 40 ms: sonars 0 and 8 fire together.
  EXPECT_DOUBLE_EQ(*a.LastFiring(0, 0.33), 0.32);
  EXPECT_DOUBLE_EQ(*a.LastFiring(8, 0.33), 0.32);
  EXPECT_NEAR(*a.LastFiring(3, 0.33), 0.12, 1e-12);
  EXPECT_FALSE(a.LastFiring(7, 0.1).has_value());
  // The guide phase's polling: 3 and 4 twice per 8 slots (every 160 ms), 0 and 7 never.
  SonarOptions guide;
  guide.front_polling = robot::GuideFrontPolling();
  const SonarModel g(scene, world.noise, 5, guide);
  EXPECT_NEAR(*g.LastFiring(3, 0.17), 0.16, 1e-12);
  EXPECT_NEAR(*g.LastFiring(3, 0.15), 0.0, 1e-12);
  EXPECT_NEAR(*g.LastFiring(4, 0.33), 0.20, 1e-12);
  EXPECT_NEAR(*g.LastFiring(4, 0.37), 0.36, 1e-12);
  EXPECT_NEAR(*g.LastFiring(6, 0.33), 0.28, 1e-12);
  EXPECT_FALSE(g.LastFiring(0, 10.0).has_value());
  EXPECT_FALSE(g.LastFiring(7, 10.0).has_value());
  EXPECT_NEAR(*g.LastFiring(8, 0.33), 0.32, 1e-12);  // the rear array as before
  std::string error;
  EXPECT_TRUE(guide.IsValid(&error)) << error;
  guide.front_polling = {3, 9};
  EXPECT_FALSE(guide.IsValid(&error));
  EXPECT_NE(error.find("transducer 9"), std::string::npos) << error;
  DynamicState dynamic;
  dynamic.robot_body = Scene::RobotBody(dynamic.T_world_base);
  int differ = 0;
  for (int k = 0; k < 50; ++k) {
    const std::optional<double> ra = a.Fire(7, 0.32 * k + 0.28, dynamic);
    const std::optional<double> rb = b.Fire(7, 0.32 * k + 0.28, dynamic);
    const std::optional<double> rc = c.Fire(7, 0.32 * k + 0.28, dynamic);
    EXPECT_EQ(ra, rb);
    differ += ra != rc;
  }
  EXPECT_GT(differ, 25);
}

TEST(SonarModelTest, SmoothGroundAtGrazingIncidenceIsSilent) {
  World world = Straight();
  world.follower.enabled = false;
  const Scene scene(world);
  SonarOptions wide;
  wide.beam_width = 30.0 * M_PI / 180.0;  // the lower rays reach the ground at ~0.8 m
  const SonarModel sonar(scene, world.noise, 1, wide);
  DynamicState dynamic;
  dynamic.robot_body = Scene::RobotBody(dynamic.T_world_base);
  EXPECT_FALSE(sonar.TrueRange(3, dynamic).has_value());
}

}  // namespace
}  // namespace omniguide::sim
