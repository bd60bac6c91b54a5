#include "omniguide/nav/collision_monitor.h"

#include <gtest/gtest.h>

namespace omniguide::nav {
namespace {

// A scan with transducer `i` reading `range` m at `stamp`.
robot::SonarScan ScanWith(int i, double range, robot::Time stamp) {
  robot::SonarScan scan;
  scan.ranges[i] = range;
  scan.stamps[i] = stamp;
  return scan;
}

const robot::VelocityCommand kCruise{0.9, 0.1};

TEST(CollisionMonitorTest, SomethingJustAheadStopsItFartherOnSlowsItBesideTheFootprintIsIgnored) {
  const CollisionMonitorOptions options;
  CollisionMonitor monitor(options, robot::DriveLimits{});
  // Transducer 3 faces 10° left of ahead, 0.166 m before the axle.
  const CollisionVerdict stop = monitor.Gate(kCruise, ScanWith(3, 0.5, 9.9), 10.0, 0.9);
  EXPECT_EQ(stop.zone, CollisionZone::kStop);
  EXPECT_TRUE(stop.command.emergency_stop);
  EXPECT_EQ(stop.command.linear, 0.0);
  EXPECT_EQ(stop.command.angular, 0.0);
  EXPECT_EQ(stop.source, "sonar 3 (0.50 m)");
  EXPECT_NEAR(stop.nearest_ahead, 0.166 + 0.5 * std::cos(DegToRad(17.5)) - 0.210, 1e-3);

  CollisionMonitor fresh(options, robot::DriveLimits{});
  // 1.1 m from the sonar: beyond the stop zone at a standstill (0.21 + 0.6 m), inside the
  // slow zone (0.21 + 1.2 m).
  const CollisionVerdict slow = fresh.Gate(kCruise, ScanWith(3, 1.1, 9.9), 10.0, 0.0);
  EXPECT_EQ(slow.zone, CollisionZone::kSlow);
  EXPECT_DOUBLE_EQ(slow.command.linear, options.slow_speed);
  EXPECT_DOUBLE_EQ(slow.command.angular, kCruise.angular);
  // Transducer 7 faces right (−90°): the curb 0.8 m beside the robot is not in its way.
  const CollisionVerdict side = fresh.Gate(kCruise, ScanWith(7, 0.8, 9.9), 10.0, 0.9);
  EXPECT_EQ(side.zone, CollisionZone::kClear);
  EXPECT_DOUBLE_EQ(side.command.linear, kCruise.linear);
  // The rear array is speed sync's, not the monitor's.
  EXPECT_EQ(fresh.Gate(kCruise, ScanWith(11, 0.3, 9.9), 10.0, 0.9).zone, CollisionZone::kClear);
}

// At a turning node the person, who walks the robot's track, stands beside the robot once it
// has turned: seen by transducer 1 (50° left) 0.3 m out, beside the front corner. That neither
// stops the turn in place nor driving forward (obstacles.yaml stood still for 450 s there).
// Something inside the circle the turn sweeps does stop the turn.
TEST(CollisionMonitorTest, ATurnInPlaceIsStoppedOnlyByWhatItsSweepWouldHit) {
  const CollisionMonitorOptions options;
  const robot::VelocityCommand spin{0.0, 0.6};
  CollisionMonitor monitor(options, robot::DriveLimits{});
  const CollisionVerdict beside = monitor.Gate(spin, ScanWith(1, 0.3, 9.9), 10.0, 0.0);
  EXPECT_EQ(beside.zone, CollisionZone::kClear);
  EXPECT_DOUBLE_EQ(beside.command.angular, spin.angular);
  EXPECT_EQ(monitor.Gate(kCruise, ScanWith(1, 0.3, 10.0), 10.1, 0.0).zone, CollisionZone::kSlow);
  // Every arc point of a 0.05 m reading from transducer 3 is within the sweep (0.42 m).
  CollisionMonitor close(options, robot::DriveLimits{});
  const CollisionVerdict blocked = close.Gate(spin, ScanWith(3, 0.05, 9.9), 10.0, 0.0);
  EXPECT_EQ(blocked.zone, CollisionZone::kStop);
  EXPECT_EQ(blocked.command.angular, 0.0);
  EXPECT_EQ(blocked.source, "sonar 3 (0.05 m)");
}

TEST(CollisionMonitorTest, TheStopZoneStretchesWithTheBrakingDistance) {
  const CollisionMonitorOptions options;
  const robot::DriveLimits limits;
  CollisionMonitor monitor(options, limits);
  EXPECT_DOUBLE_EQ(monitor.StopReach(0.0), robot::kPioneerFootprint.front + options.stop_margin);
  EXPECT_NEAR(monitor.StopReach(0.9) - monitor.StopReach(0.0),
              0.81 / (2.0 * limits.emergency_deceleration), 1e-12);
  // 0.75 m from sonar 3: clear of a standing robot's stop zone, inside a 0.9 m/s one's.
  EXPECT_EQ(monitor.Gate(kCruise, ScanWith(3, 0.75, 9.9), 10.0, 0.0).zone, CollisionZone::kSlow);
  CollisionMonitor moving(options, limits);
  EXPECT_EQ(moving.Gate(kCruise, ScanWith(3, 0.75, 9.9), 10.0, 0.9).zone, CollisionZone::kStop);
}

TEST(CollisionMonitorTest, StaleOrBadReadingsAreIgnoredAndAStopHoldsUntilClearForClearTime) {
  const CollisionMonitorOptions options;
  CollisionMonitor monitor(options, robot::DriveLimits{});
  EXPECT_EQ(monitor.Gate(kCruise, ScanWith(3, 0.3, 9.0), 10.0, 0.5).zone, CollisionZone::kClear);
  for (const double bad : {std::nan(""), -0.3, 0.0}) {
    EXPECT_EQ(monitor.Gate(kCruise, ScanWith(3, bad, 9.9), 10.0, 0.5).zone, CollisionZone::kClear);
  }
  EXPECT_EQ(monitor.Gate(kCruise, ScanWith(4, 0.3, 10.0), 10.0, 0.5).zone, CollisionZone::kStop);
  // The next round misses the leg: still stopped (holding), braking hard while it moves.
  const CollisionVerdict held = monitor.Gate(kCruise, robot::SonarScan{}, 10.3, 0.2);
  EXPECT_EQ(held.zone, CollisionZone::kStop);
  EXPECT_EQ(held.source, "holding");
  EXPECT_TRUE(held.command.emergency_stop);
  EXPECT_FALSE(monitor.Gate(kCruise, robot::SonarScan{}, 10.35, 0.0).command.emergency_stop);
  EXPECT_EQ(monitor.Gate(kCruise, robot::SonarScan{}, 10.0 + options.clear_time + 0.01, 0.0).zone,
            CollisionZone::kClear);
}

TEST(CollisionMonitorTest, StereoObstaclePointsCountAsTheSonarsDo) {
  CollisionMonitor monitor(CollisionMonitorOptions{}, robot::DriveLimits{});
  const CollisionVerdict v =
      monitor.Gate(kCruise, robot::SonarScan{}, 10.0, 0.9, {Eigen::Vector2d(0.7, 0.1)});
  EXPECT_EQ(v.zone, CollisionZone::kStop);
  EXPECT_EQ(v.source, "stereo obstacle");
  // Behind the axle: not ahead.
  CollisionMonitor other(CollisionMonitorOptions{}, robot::DriveLimits{});
  EXPECT_EQ(other.Gate(kCruise, robot::SonarScan{}, 10.0, 0.9, {Eigen::Vector2d(-0.5, 0.0)}).zone,
            CollisionZone::kClear);
}

TEST(CollisionMonitorTest, OptionsAreValidated) {
  std::string error;
  EXPECT_TRUE(CollisionMonitorOptions{}.IsValid(&error)) << error;
  CollisionMonitorOptions bad;
  bad.slow_length = bad.stop_margin;
  EXPECT_FALSE(bad.IsValid(&error));
  bad = {};
  bad.last_transducer = 16;
  EXPECT_FALSE(bad.IsValid(&error));
  bad = {};
  bad.slow_speed = 0.0;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("collision monitor"), std::string::npos);
}

}  // namespace
}  // namespace omniguide::nav
