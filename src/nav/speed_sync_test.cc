#include "omniguide/nav/speed_sync.h"

#include <gtest/gtest.h>

#include <cmath>

namespace omniguide::nav {
namespace {

constexpr double kDt = 0.2;  // the guide cycle

// A scan in which sonars 11 and 12 (straight back, ±170°) see legs `gap` m behind the rear
// edge, fired at `now`; the others silent.
robot::SonarScan PersonAt(double gap, robot::Time now) {
  robot::SonarScan scan;
  for (int i : {11, 12}) {
    const robot::SonarMount& m = robot::PioneerSonarRing()[i];
    const double x = -(gap + robot::kPioneerRearOffset);
    scan.ranges[i] = (x - m.position_base.x()) / std::cos(m.heading);
    scan.stamps[i] = now;
  }
  return scan;
}

robot::SonarScan Nobody(robot::Time now) {
  robot::SonarScan scan;
  for (int i = 0; i < robot::kSonarCount; ++i) scan.stamps[i] = now;
  return scan;
}

// Runs `seconds` with the person at `gap`; returns the last state.
SpeedSyncState Hold(SpeedSync& sync, double gap, double seconds, robot::Time& now) {
  SpeedSyncState last;
  for (double t = 0.0; t < seconds - 1e-9; t += kDt) {
    now += kDt;
    last = sync.Update(PersonAt(gap, now), now, kDt);
  }
  return last;
}

TEST(SpeedSyncTest, EachRowOfTable61GivesItsCommand) {
  EXPECT_EQ(CommandFor(GapRegion::kNear), SyncCommand::kAccelerate);
  EXPECT_EQ(CommandFor(GapRegion::kMiddle), SyncCommand::kDefaultSpeed);
  EXPECT_EQ(CommandFor(GapRegion::kFar), SyncCommand::kSlowDown);
  EXPECT_EQ(CommandFor(GapRegion::kTooFar), SyncCommand::kStop);

  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  // Starts waiting; the person in the middle region starts it at the default speed.
  SpeedSyncState s = Hold(sync, options.gap_target, 6.0, now);
  EXPECT_EQ(s.region, GapRegion::kMiddle);
  EXPECT_EQ(s.command, SyncCommand::kDefaultSpeed);
  EXPECT_FALSE(s.waiting);
  EXPECT_NEAR(s.speed, options.default_speed, 1e-6);
  EXPECT_NEAR(*s.gap, options.gap_target, 1e-9);

  s = Hold(sync, 0.3, 3.0, now);  // near: faster than the default
  EXPECT_EQ(s.region, GapRegion::kNear);
  EXPECT_EQ(s.command, SyncCommand::kAccelerate);
  EXPECT_NEAR(s.target_speed, s.default_speed + options.accelerate_by, 1e-9);
  EXPECT_GT(s.speed, options.default_speed);

  s = Hold(sync, 1.35, 3.0, now);  // far: slower than the default
  EXPECT_EQ(s.region, GapRegion::kFar);
  EXPECT_EQ(s.command, SyncCommand::kSlowDown);
  EXPECT_NEAR(s.target_speed, options.slow_fraction * s.default_speed, 1e-9);
  EXPECT_LT(s.speed, options.default_speed);

  s = Hold(sync, 1.9, 3.0, now);  // too far: stop
  EXPECT_EQ(s.region, GapRegion::kTooFar);
  EXPECT_EQ(s.command, SyncCommand::kStop);
  EXPECT_EQ(s.speed, 0.0);

  // Back to far: still waiting (stopped) until the person is in the middle again.
  s = Hold(sync, 1.35, 2.0, now);
  EXPECT_TRUE(s.waiting);
  EXPECT_EQ(s.speed, 0.0);
  s = Hold(sync, 0.8, 3.0, now);
  EXPECT_FALSE(s.waiting);
  EXPECT_GT(s.speed, 0.0);
}

TEST(SpeedSyncTest, HysteresisKeepsTheRegionWhileTheGapWobblesAcrossABound) {
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  Hold(sync, 0.8, 6.0, now);
  int changes = 0;
  for (int k = 0; k < 100; ++k) {
    now += kDt;
    // ±3 cm about the middle/far bound, inside the hysteresis band.
    const double gap = options.far_above + (k % 2 ? 0.03 : -0.03);
    changes += sync.Update(PersonAt(gap, now), now, kDt).region_changed ? 1 : 0;
  }
  EXPECT_EQ(changes, 0);
  EXPECT_EQ(sync.state().region, GapRegion::kMiddle);
  // Clearly past the bound: it changes, once.
  const SpeedSyncState s = Hold(sync, options.far_above + 0.1, 2.0, now);
  EXPECT_EQ(s.region, GapRegion::kFar);
}

TEST(SpeedSyncTest, AFasterRegionWaitsForTheDwellTime) {
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  Hold(sync, 0.8, 6.0, now);
  // Far for one cycle: no change (the confirmation time).
  now += kDt;
  EXPECT_EQ(sync.Update(PersonAt(1.35, now), now, kDt).region, GapRegion::kMiddle);
  Hold(sync, 1.35, options.confirm + 0.4, now);  // far now
  ASSERT_EQ(sync.state().region, GapRegion::kFar);
  const double changed = now;
  // Back in the middle at once, but the region holds until the dwell has passed.
  double back_at = -1.0;
  for (int k = 0; k < 20 && back_at < 0.0; ++k) {
    now += kDt;
    if (sync.Update(PersonAt(0.8, now), now, kDt).region == GapRegion::kMiddle) back_at = now;
  }
  ASSERT_GT(back_at, 0.0);
  EXPECT_GE(back_at - changed, options.dwell - 1e-9);
}

TEST(SpeedSyncTest, NobodyBehindStopsAfterTheTimeoutAndResumesInTheMiddle) {
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  Hold(sync, 0.8, 6.0, now);
  SpeedSyncState s;
  double lost_at = -1.0;
  const double gone = now;
  for (int k = 0; k < 25; ++k) {
    now += kDt;
    s = sync.Update(Nobody(now), now, kDt);
    if (s.person_lost && lost_at < 0.0) lost_at = now;
  }
  EXPECT_TRUE(s.person_lost);
  EXPECT_NEAR(lost_at - gone, options.lost_timeout, kDt + 1e-9);
  EXPECT_EQ(s.command, SyncCommand::kStop);
  EXPECT_EQ(s.speed, 0.0);
  s = Hold(sync, 0.8, 3.0, now);
  EXPECT_FALSE(s.person_lost);
  EXPECT_FALSE(s.waiting);
  EXPECT_GT(s.speed, 0.3);
}

TEST(SpeedSyncTest, EchoesOutsideTheLaneOrRangeAreNotThePerson) {
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  Hold(sync, 0.8, 6.0, now);
  for (int k = 0; k < 20; ++k) {
    now += kDt;
    robot::SonarScan scan = Nobody(now);
    scan.ranges[9] = 1.15;   // sideways at −130°: a curb 1 m to the right, not the person
    scan.ranges[14] = 1.15;  // a wall on the left
    scan.ranges[11] = 4.0;   // beyond the detectable range
    scan.ranges[12] = std::nan("");
    sync.Update(scan, now, kDt);
  }
  EXPECT_FALSE(sync.state().gap.has_value());
  EXPECT_TRUE(sync.state().person_lost);
}

TEST(SpeedSyncTest, TheMedianRidesOutSwingingLegsAndDropOuts) {
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  Hold(sync, 0.8, 6.0, now);
  // The nearer leg swings 0–0.3 m closer than the body's 1.0 m every step; one reading in
  // seven is lost.
  int k = 0;
  for (double t = 0.0; t < 20.0; t += kDt, ++k) {
    now += kDt;
    const double gap = 1.0 - 0.3 * std::abs(std::sin(3.0 * now));
    const SpeedSyncState s =
        k % 7 == 3 ? sync.Update(Nobody(now), now, kDt) : sync.Update(PersonAt(gap, now), now, kDt);
    EXPECT_NE(s.region, GapRegion::kTooFar) << "t " << now;
    EXPECT_FALSE(s.person_lost);
  }
}

TEST(SpeedSyncTest, TheCommandKeepsItsAccelerationAndJerkLimits) {
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  double previous_speed = 0.0, previous_a = 0.0;
  const double gaps[] = {0.8, 0.3, 0.8, 1.9, 0.8, 1.3, 0.3};
  for (const double gap : gaps) {
    for (int k = 0; k < 25; ++k) {
      now += kDt;
      const SpeedSyncState& s = sync.Update(PersonAt(gap, now), now, kDt);
      const double a = (s.speed - previous_speed) / kDt;
      EXPECT_LE(a, options.max_acceleration + 1e-9);
      EXPECT_GE(a, -options.max_deceleration - 1e-9);
      EXPECT_LE(std::abs(s.acceleration - previous_a), options.max_jerk * kDt + 1e-9);
      EXPECT_GE(s.speed, 0.0);
      EXPECT_LE(s.speed, options.max_speed + 1e-9);
      previous_speed = s.speed;
      previous_a = s.acceleration;
    }
  }
}

TEST(SpeedSyncTest, TheDefaultSpeedAdaptsToTheWalker) {
  // A walker slower than the default: in the middle the gap grows, so the default comes down
  // toward the walker's speed and the gap settles at the target.
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  double gap = options.gap_target;
  const double walker = 0.6;
  for (int k = 0; k < 600; ++k) {
    now += kDt;
    const SpeedSyncState& s = sync.Update(PersonAt(gap, now), now, kDt);
    // The walker keeps a comfort gap of 0.35 m behind a slower robot.
    gap = std::max(0.35, gap + (s.speed - walker) * kDt);
  }
  EXPECT_NEAR(sync.state().default_speed, walker, 0.05);
  EXPECT_NEAR(gap, options.gap_target, 0.05);
  EXPECT_EQ(sync.state().region, GapRegion::kMiddle);
}

TEST(SpeedSyncTest, BadOptionsAreNamed) {
  std::string error;
  SpeedSyncOptions o;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.far_above = 0.4;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("regions"), std::string::npos);
  o = {};
  o.last_transducer = 16;
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.max_jerk = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.default_speed = 2.0;
  EXPECT_FALSE(o.IsValid(&error));
}

}  // namespace
}  // namespace omniguide::nav
