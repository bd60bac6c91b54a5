#include "omniguide/nav/speed_sync.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace omniguide::nav {
namespace {

constexpr double kDt = 0.2;  // the guide cycle

// A scan in which sonars 11 and 12 (straight back, ±170°) see legs `gap` m behind the rear
// edge, fired at `now`; the others silent.
robot::SonarScan PersonAt(double gap, robot::Time now) {
  robot::SonarScan scan;
  for (int i : {11, 12}) {
    const robot::SonarMount& m = robot::PioneerSonarRing()[i];
    const double x = -(gap + robot::kPioneerFootprint.rear);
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

// Runs `seconds` with the person at a constant `gap` behind a robot driving at `robot_speed`
// (so the person walks at that speed too); returns the last state.
SpeedSyncState Hold(SpeedSync& sync, double gap, double seconds, robot::Time& now,
                    double robot_speed = 0.8) {
  SpeedSyncState last;
  for (double t = 0.0; t < seconds - 1e-9; t += kDt) {
    now += kDt;
    last = sync.Update(PersonAt(gap, now), now, kDt, robot_speed);
  }
  return last;
}

// A walker behind a robot that drives at the speed sync's command (through the drive's
// acceleration limits): the gap grows by what the robot drives and shrinks by what the walker
// walks; readings see the nearer leg, which swings up to 0.15 m nearer each step.
struct Walk {
  SpeedSync sync;
  double gap = 0.7, robot = 0.0, walker = 0.0, now = 0.0, walked = 0.0;
  explicit Walk(const SpeedSyncOptions& options) : sync(options) {}
  const SpeedSyncState& Step(double walker_target, double walker_acceleration = 1.5) {
    walker = walker_target > walker ? std::min(walker_target, walker + 0.8 * kDt)
                                    : std::max(walker_target, walker - walker_acceleration * kDt);
    const double command = sync.state().speed;
    robot = command > robot ? std::min(command, robot + 0.3 * kDt)
                            : std::max(command, robot - 0.6 * kDt);
    gap = std::max(0.3, gap + (robot - walker) * kDt);
    walked += walker * kDt;
    now += kDt;
    const double swing = 0.15 * std::abs(std::sin(M_PI * walked / 0.65));
    return sync.Update(PersonAt(gap - swing, now), now, kDt, robot);
  }
};

TEST(SpeedSyncTest, TheCycleHoldsApplyOnceTheLowestWinning) {
  SpeedCaps caps;
  EXPECT_FALSE(caps.lowest());
  caps.Hold(0.4);
  caps.Hold(0.7);
  caps.Hold(0.25);
  ASSERT_TRUE(caps.lowest());
  EXPECT_EQ(*caps.lowest(), 0.25);
  SpeedSync sync(SpeedSyncOptions{});
  robot::SonarScan nobody;
  (void)sync.Update(nobody, 0.2, 0.2, 0.0);
  sync.Apply(caps);
  EXPECT_EQ(sync.state().speed, 0.25);
  EXPECT_EQ(sync.state().acceleration, 0.0);
  sync.Apply(SpeedCaps{});  // no holds: the ramp goes on untouched
  EXPECT_EQ(sync.state().speed, 0.25);
}

TEST(SpeedSyncTest, EachRowOfTable61GivesItsCommand) {
  EXPECT_EQ(CommandFor(GapRegion::kNear), SyncCommand::kAccelerate);
  EXPECT_EQ(CommandFor(GapRegion::kMiddle), SyncCommand::kDefaultSpeed);
  EXPECT_EQ(CommandFor(GapRegion::kFar), SyncCommand::kSlowDown);
  EXPECT_EQ(CommandFor(GapRegion::kTooFar), SyncCommand::kStop);

  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  // Starts waiting; someone keeping 0.75 m behind a robot at 0.8 m/s walks at 0.8 m/s: the
  // middle region's default is their speed.
  SpeedSyncState s = Hold(sync, options.gap_target, 6.0, now);
  EXPECT_EQ(s.region, GapRegion::kMiddle);
  EXPECT_EQ(s.command, SyncCommand::kDefaultSpeed);
  EXPECT_FALSE(s.waiting);
  EXPECT_NEAR(s.person_speed, 0.8, 0.02);
  EXPECT_NEAR(s.target_speed, 0.8, 0.03);
  EXPECT_NEAR(*s.gap, options.gap_target, 0.02);

  s = Hold(sync, 0.3, 3.0, now);  // near: faster than the person
  EXPECT_EQ(s.region, GapRegion::kNear);
  EXPECT_EQ(s.command, SyncCommand::kAccelerate);
  EXPECT_NEAR(s.target_speed, s.person_speed + options.accelerate_by, 1e-9);

  s = Hold(sync, 1.35, 3.0, now);  // far: slower than the person
  EXPECT_EQ(s.region, GapRegion::kFar);
  EXPECT_EQ(s.command, SyncCommand::kSlowDown);
  EXPECT_NEAR(s.target_speed,
              std::min(options.slow_fraction * s.person_speed,
                       s.person_speed - options.gap_gain * (*s.gap - options.gap_target)),
              1e-9);
  EXPECT_LT(s.target_speed, s.person_speed);

  s = Hold(sync, 1.9, 3.0, now);  // too far: stop
  EXPECT_EQ(s.region, GapRegion::kTooFar);
  EXPECT_EQ(s.command, SyncCommand::kStop);
  EXPECT_EQ(s.target_speed, 0.0);
  EXPECT_EQ(s.speed, 0.0);

  // Back to far, shuffling up (0.25 m/s, slower than resume_walking_speed: not walking up)
  // and standing there: still waiting (stopped) until the person is within the middle again;
  // then it starts off at the default speed.
  for (double gap = 1.9; gap > 1.35; gap -= 0.25 * kDt) s = Hold(sync, gap, kDt, now, 0.0);
  EXPECT_TRUE(s.waiting);
  s = Hold(sync, 1.35, 2.0, now, 0.0);
  EXPECT_TRUE(s.waiting);
  EXPECT_EQ(s.speed, 0.0);
  s = Hold(sync, 0.8, 2.4, now, 0.0);
  EXPECT_FALSE(s.waiting);
  EXPECT_GT(s.speed, 0.0);
  EXPECT_GT(s.target_speed, 0.5 * options.default_speed);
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
    changes += sync.Update(PersonAt(gap, now), now, kDt, 0.8).region_changed ? 1 : 0;
  }
  EXPECT_EQ(changes, 0);
  EXPECT_EQ(sync.state().region, GapRegion::kMiddle);
  // Clearly past the bound: it changes, once.
  const SpeedSyncState s = Hold(sync, options.far_above + 0.15, 2.0, now);
  EXPECT_EQ(s.region, GapRegion::kFar);
}

TEST(SpeedSyncTest, AChangeWaitsForItsConfirmationAndTheDwellTime) {
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  Hold(sync, 0.8, 6.0, now);
  // Far for one cycle: no change (the confirmation time).
  Hold(sync, 1.4, kDt, now);
  EXPECT_EQ(sync.state().region, GapRegion::kMiddle);
  double changed = -1.0;
  for (int k = 0; k < 20 && changed < 0.0; ++k) {
    now += kDt;
    if (sync.Update(PersonAt(1.4, now), now, kDt, 0.8).region == GapRegion::kFar) changed = now;
  }
  ASSERT_GT(changed, 0.0);
  EXPECT_GE(changed - (now - 20 * kDt), options.confirm - 1e-9);
  // Back in the middle at once, but the region holds until the dwell has passed.
  double back_at = -1.0;
  for (int k = 0; k < 30 && back_at < 0.0; ++k) {
    now += kDt;
    if (sync.Update(PersonAt(0.8, now), now, kDt, 0.8).region == GapRegion::kMiddle) {
      back_at = now;
    }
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
    s = sync.Update(Nobody(now), now, kDt, s.speed);
    if (s.person_lost && lost_at < 0.0) lost_at = now;
    if (now - gone > options.view_timeout + kDt) {
      EXPECT_EQ(s.target_speed, 0.0);
    }
  }
  EXPECT_TRUE(s.person_lost);
  EXPECT_NEAR(lost_at - gone, options.lost_timeout, kDt + 1e-9);
  EXPECT_EQ(s.command, SyncCommand::kStop);
  EXPECT_EQ(s.speed, 0.0);
  // Back: seen standing behind the stopped robot, it starts off at the default speed.
  s = Hold(sync, 0.6, options.resume_after + 1.0, now, 0.0);
  EXPECT_FALSE(s.person_lost);
  EXPECT_FALSE(s.waiting);
  EXPECT_GT(s.speed, 0.0);
  EXPECT_GT(s.target_speed, 0.5 * options.default_speed);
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
    sync.Update(scan, now, kDt, 0.8);
  }
  EXPECT_FALSE(sync.state().gap.has_value());
  EXPECT_TRUE(sync.state().person_lost);
}

TEST(SpeedSyncTest, APersonNearerThanTheTrackTakesItOverAtOnce) {
  // After a turn in place the first echo behind can be the curb corner, not the person; once
  // they step in behind, nearer than it, the track is theirs within a cycle.
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  Hold(sync, 1.4, 2.0, now, 0.0);  // something standing 1.4 m behind a stopped robot
  ASSERT_NEAR(*sync.state().gap, 1.4, 0.05);
  now += kDt;
  const SpeedSyncState& s = sync.Update(PersonAt(0.5, now), now, kDt, 0.0);
  EXPECT_NEAR(*s.gap, 0.5, 0.05);
  // One stray far reading does not move a track, nor do two (a swing, a hidden shank).
  robot::SonarScan stray = PersonAt(0.5, now + kDt);
  stray.ranges[11] = 2.0;
  now += kDt;
  sync.Update(stray, now, kDt, 0.0);
  EXPECT_NEAR(*sync.state().gap, 0.5, 0.05);
}

TEST(SpeedSyncTest, StartingOffBeforeAnyReadingGoesAtTheDefaultSpeedWithoutAGap) {
  // After a turn in place the track starts afresh: until the first reading there is no gap,
  // the region is still the middle, and the robot sets off at the default speed.
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  Hold(sync, 0.8, 6.0, now);
  sync.StartOff(now);
  now += kDt;
  const SpeedSyncState& s = sync.Update(Nobody(now), now, kDt, 0.0);
  EXPECT_FALSE(s.gap.has_value());
  EXPECT_EQ(s.command, SyncCommand::kDefaultSpeed);
  EXPECT_DOUBLE_EQ(s.target_speed, options.default_speed);
}

TEST(SpeedSyncTest, SwingingLegsAndDropOutsNeitherStopNorChatter) {
  const SpeedSyncOptions options;
  Walk walk(options);
  int middle = 0, cycles = 0, changes = 0;
  for (int k = 0; k < 400; ++k) {
    SpeedSyncState s;
    if (k % 7 == 3) {
      walk.now += kDt;  // a cycle whose readings all dropped out
      s = walk.sync.Update(Nobody(walk.now), walk.now, kDt, walk.robot);
    } else {
      s = walk.Step(0.9);
    }
    if (k < 50) continue;  // starting off
    ++cycles;
    middle += s.region == GapRegion::kMiddle ? 1 : 0;
    changes += s.region_changed ? 1 : 0;
    EXPECT_NE(s.region, GapRegion::kTooFar) << "t " << walk.now;
    EXPECT_FALSE(s.person_lost);
  }
  EXPECT_GE(middle, 0.95 * cycles);
  EXPECT_LE(changes, 2);
  EXPECT_NEAR(walk.robot, 0.9, 0.1);  // keeping the walker's pace
}

TEST(SpeedSyncTest, TheCommandKeepsItsAccelerationAndJerkLimits) {
  const SpeedSyncOptions options;
  Walk walk(options);
  double previous_speed = 0.0, previous_a = 0.0;
  const double paces[] = {0.9, 1.2, 0.0, 0.6, 1.0, 0.0, 0.8};
  for (const double pace : paces) {
    for (int k = 0; k < 40; ++k) {
      const SpeedSyncState& s = walk.Step(pace);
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

TEST(SpeedSyncTest, TheDefaultSpeedBecomesTheWalkersAndTheGapSettles) {
  for (const double pace : {0.6, 1.1}) {
    const SpeedSyncOptions options;
    Walk walk(options);
    double estimate = 0.0, robot = 0.0, gap = 0.0;
    int middle = 0;
    for (int k = 0; k < 400; ++k) {
      const SpeedSyncState& s = walk.Step(pace);
      if (k < 300) continue;  // the last 20 s
      estimate += s.person_speed / 100.0;
      robot += walk.robot / 100.0;
      gap += walk.gap / 100.0;
      middle += s.region == GapRegion::kMiddle ? 1 : 0;
    }
    EXPECT_NEAR(estimate, pace, 0.05) << pace;
    EXPECT_NEAR(robot, pace, 0.05) << pace;
    // The body keeps well inside the middle region (the readings see the nearer leg).
    EXPECT_GT(gap, options.near_below + 0.1) << pace;
    EXPECT_LT(gap, options.far_above) << pace;
    EXPECT_EQ(middle, 100) << pace;
  }
}

TEST(SpeedSyncTest, AStoppingWalkerStopsTheRobotSoon) {
  // A walker at 0.9 m/s stops (in about a step, 1.5 m/s²): the command follows their speed
  // down, and the robot stands within 1.8 s of them — braking from 0.9 m/s at the drive's
  // 0.6 m/s² alone takes 1.5 s, and the filter needs a few readings to see the stop.
  const SpeedSyncOptions options;
  Walk walk(options);
  double robot = 0.0;
  for (int k = 0; k < 300; ++k) {
    walk.Step(0.9);
    if (k >= 250) robot += walk.robot / 50.0;
  }
  ASSERT_NEAR(robot, 0.9, 0.05);
  double stood = -1.0, robot_stood = -1.0;
  std::vector<double> changes;  // s, the region changes from here on
  double lowest_target = 1e9;   // m/s, the lowest command asked for since the walker stood
  for (int k = 0; k < 60 && robot_stood < 0.0; ++k) {
    const SpeedSyncState& s = walk.Step(0.0);
    if (s.region_changed) changes.push_back(walk.now);
    if (walk.walker == 0.0 && stood < 0.0) stood = walk.now;
    if (walk.robot == 0.0 && robot_stood < 0.0) robot_stood = walk.now;
    if (stood >= 0.0 && lowest_target < 1e9) {
      // Once it has asked for a stand, the command does not creep up again while the walker
      // stands (the filter's lagging speed estimate wanders about standing_below).
      EXPECT_LE(s.target_speed, lowest_target + 1e-9) << "at " << walk.now;
    }
    if (stood >= 0.0) lowest_target = std::min(lowest_target, s.target_speed);
  }
  ASSERT_GT(robot_stood, 0.0);
  EXPECT_LE(robot_stood - stood, 1.8);
  // Far, then too far once the robot is already stopping: the stand needs no second change
  // inside the dwell time (that would be chatter).
  for (std::size_t i = 1; i < changes.size(); ++i) {
    EXPECT_GE(changes[i] - changes[i - 1], options.dwell - 1e-9) << "at " << changes[i];
  }
  EXPECT_LT(walk.gap, options.too_far_above + 0.3);
  // They walk on: so does the robot.
  for (int k = 0; k < 50; ++k) walk.Step(0.9);
  EXPECT_GT(walk.robot, 0.5);
}

TEST(SpeedSyncTest, AStandingPersonStaysStandingUntilTheyWalkClearlyAgain) {
  // Someone 0.9 m behind (the middle, beyond the target gap) walks, then all but stands, then
  // moves at 0.3 m/s: the filter's estimate of a person who stopped mid-stride wanders that
  // high (campus seed 2: 0.38 m/s), and the robot, braking, must not pick up speed again.
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  SpeedSyncState s = Hold(sync, 0.9, 6.0, now, 0.8);
  ASSERT_FALSE(s.person_standing);
  ASSERT_GT(s.target_speed, 0.5);
  s = Hold(sync, 0.9, 3.0, now, 0.1);  // 0.1 m/s: standing
  ASSERT_LT(s.person_speed, options.standing_below);
  EXPECT_TRUE(s.person_standing);
  EXPECT_EQ(s.target_speed, 0.0);
  s = Hold(sync, 0.9, 3.0, now, 0.3);  // between the two bounds: still standing
  ASSERT_GT(s.person_speed, options.standing_below);
  ASSERT_LT(s.person_speed, options.walking_above);
  EXPECT_TRUE(s.person_standing);
  EXPECT_EQ(s.target_speed, 0.0);
  s = Hold(sync, 0.9, 3.0, now, 0.6);  // walking again
  EXPECT_FALSE(s.person_standing);
  EXPECT_GT(s.target_speed, options.min_speed);
}

TEST(SpeedSyncTest, TheCommandIsAStandOrAtLeastTheSlowestGuidingSpeed) {
  // Steady walks at every pace and gap: the robot is asked to stand or to guide, never to
  // crawl (a far-region target of 0.07-0.1 m/s behind someone who stopped added 0.8 s to the
  // campus stop reaction).
  const SpeedSyncOptions options;
  for (double pace = 0.05; pace < 1.2; pace += 0.05) {
    for (double gap = 0.3; gap < 1.55; gap += 0.1) {
      SpeedSync sync(options);
      robot::Time now = 0.0;
      Hold(sync, 0.7, 4.0, now, pace);  // walking together, then at this gap
      const SpeedSyncState& s = Hold(sync, gap, 3.0, now, pace);
      EXPECT_TRUE(s.target_speed == 0.0 || s.target_speed >= options.min_speed - 1e-12)
          << "pace " << pace << " gap " << gap << ": " << s.target_speed << " m/s";
    }
  }
}

TEST(SpeedSyncTest, APersonStandingCloseBehindAStandingRobotGetsRoom) {
  // The robot stood for someone it estimates standing 0.5 m behind (short of the 0.7 m target
  // gap): the pull alone asks for 0.1 m/s, a stand. After make_room_after the robot moves off
  // at the slowest guiding speed, and stands again once the gap is the target.
  const SpeedSyncOptions options;
  SpeedSync sync(options);
  robot::Time now = 0.0;
  SpeedSyncState s = Hold(sync, 0.7, 6.0, now, 0.8);  // walking together
  ASSERT_FALSE(s.waiting);
  s = Hold(sync, 0.5, 3.0, now, 0.0);  // both stand, the person 0.5 m behind
  ASSERT_TRUE(s.person_standing);
  ASSERT_EQ(s.command, SyncCommand::kDefaultSpeed);
  double room_at = -1.0;
  for (int k = 0; k < 20 && room_at < 0.0; ++k) {
    now += kDt;
    s = sync.Update(PersonAt(0.5, now), now, kDt, 0.0);
    if (s.making_room) room_at = now;
  }
  ASSERT_GT(room_at, 0.0) << "the robot never made room";
  EXPECT_DOUBLE_EQ(s.target_speed, options.min_speed);
  // The gap grows to the target: the robot stands again.
  double gap = 0.5;
  for (int k = 0; k < 40; ++k) {
    now += kDt;
    gap += options.min_speed * kDt;
    s = sync.Update(PersonAt(gap, now), now, kDt, options.min_speed);
    if (gap > options.gap_target + 0.1) break;
  }
  EXPECT_FALSE(s.making_room);
  EXPECT_EQ(s.target_speed, 0.0);

  // Standing beyond the target gap (a pause the person chose): no room to make, the robot
  // stands.
  SpeedSync far_sync(options);
  now = 0.0;
  Hold(far_sync, 0.7, 6.0, now, 0.8);
  s = Hold(far_sync, 0.9, 6.0, now, 0.0);
  EXPECT_FALSE(s.making_room);
  EXPECT_EQ(s.target_speed, 0.0);
}

TEST(SpeedSyncTest, LeavingARegionConfirmsEvenIfTheNewOneFlickers) {
  // Far, then the gap reads near and middle by turns (a walker catching up, legs swinging
  // about the near bound): it has left "far", and the region changes once the confirmation
  // has passed, not only once one of the two holds that long.
  SpeedSyncOptions options;
  options.reading_sigma = 0.02;  // the estimate follows each reading
  SpeedSync sync(options);
  robot::Time now = 0.0;
  Hold(sync, 0.7, 6.0, now, 0.6);
  SpeedSyncState s = Hold(sync, 1.3, 3.0, now, 0.6);
  ASSERT_EQ(s.region, GapRegion::kFar);
  const robot::Time left = now;
  robot::Time changed = -1.0;
  for (int k = 0; k < 20 && changed < 0.0; ++k) {
    s = Hold(sync, k % 2 == 0 ? 0.25 : 0.6, kDt, now, 0.6);
    if (s.region != GapRegion::kFar) changed = now;
  }
  ASSERT_GT(changed, 0.0) << "stuck in far";
  EXPECT_LE(changed - left, options.confirm + 2 * kDt + 1e-9);
  EXPECT_NE(s.region, GapRegion::kFar);
}

TEST(SpeedSyncTest, AWaitingRobotSetsOffWhenThePersonWalksUpBeforeTheyReachTheMiddle) {
  // The robot waits (nobody behind yet); the person comes up from 2.2 m behind at 0.9 m/s.
  // It takes the robot 3 s to reach their pace at 0.3 m/s²: it must set off while they are
  // still in the far region, not once they stand in the middle behind it.
  const SpeedSyncOptions options;
  Walk walk(options);
  for (int k = 0; k < 50; ++k) walk.Step(0.9);  // walking together
  // They let go and step out of view: the robot stops and waits.
  for (int k = 0; k < 20; ++k) {
    walk.now += kDt;
    walk.sync.Update(Nobody(walk.now), walk.now, kDt, walk.robot);
    walk.robot = std::max(0.0, std::min(walk.sync.state().speed, walk.robot - 0.6 * kDt));
  }
  ASSERT_TRUE(walk.sync.state().person_lost);
  ASSERT_EQ(walk.robot, 0.0);
  // Back in the lane 2.2 m behind, walking up.
  walk.gap = 2.2;
  walk.walker = 0.0;
  double set_off_gap = -1.0;
  for (int k = 0; k < 60 && walk.gap > options.near_below; ++k) {
    const SpeedSyncState& s = walk.Step(0.9);
    if (s.speed > 0.0 && set_off_gap < 0.0) set_off_gap = walk.gap;
  }
  EXPECT_GE(set_off_gap, options.far_above - 0.5 * options.hysteresis);
  EXPECT_LE(set_off_gap, 2.0);  // seen walking up first
  EXPECT_FALSE(walk.sync.state().waiting);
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
  o = {};
  o.reading_sigma = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.walking_above = 0.1;  // below standing_below: no hysteresis but a gap
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.min_speed = 1.0;  // above the default speed: it could never start
  EXPECT_FALSE(o.IsValid(&error));
  o = {};
  o.resume_walking_speed = o.standing_below;  // standing would count as walking up
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("resume walking"), std::string::npos);
  o = {};
  o.make_room_after = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("timeouts"), std::string::npos);
}

}  // namespace
}  // namespace omniguide::nav
