#include "app/guide_metrics.h"

#include <gtest/gtest.h>

namespace omniguide::app {
namespace {

constexpr double kCycle = 0.2;  // s, the guide cycle

// A person walking at 0.9 m/s behind a robot at 0.9 m/s, in the middle region.
GuideSample Walking(double time) {
  GuideSample s;
  s.time = time;
  s.gap_true = 0.75;
  s.gap_measured = 0.7;
  s.robot_speed = s.person_speed = 0.9;
  s.person_walking = true;
  s.position = Eigen::Vector2d(0.9 * time, 0.0);
  return s;
}

TEST(GuideMetricsTest, MiddleShareCountsOnlyTheCyclesThePersonWalks) {
  std::vector<GuideSample> samples;
  for (int i = 0; i < 10; ++i) samples.push_back(Walking(i * kCycle));
  samples[3].region = nav::GapRegion::kNear;
  GuideSample slow = Walking(2.0);  // getting going: not yet walking
  slow.person_speed = 0.05;
  slow.region = nav::GapRegion::kFar;
  GuideSample aside = Walking(2.2);  // stepping aside: not walking behind
  aside.person_walking = false;
  aside.region = nav::GapRegion::kTooFar;
  aside.gap_true = 3.0;  // and not a gap behind the robot either
  samples.push_back(slow);
  samples.push_back(aside);
  const SpeedSyncFigures f = MeasureSpeedSync(samples);
  EXPECT_EQ(f.walking_cycles, 10);
  EXPECT_EQ(f.walking_middle, 9);
  EXPECT_DOUBLE_EQ(f.middle_fraction(), 0.9);
  EXPECT_DOUBLE_EQ(f.gap_max, 0.75);
  EXPECT_DOUBLE_EQ(f.gap_max_estimated, 0.7);
  EXPECT_EQ(MeasureSpeedSync({}).middle_fraction(), 0.0);
}

// The person pauses at `stand` (s), from whatever speed their last walking cycle showed; the
// robot brakes from 0.9 m/s at 0.6 m/s² from `brake` (s). Returns the samples to `until`.
std::vector<GuideSample> PauseAndBrake(double stand, double last_speed, double brake,
                                       double until) {
  std::vector<GuideSample> samples;
  for (double t = 0.0; t < until - 1e-9; t += kCycle) {
    GuideSample s = Walking(t);
    if (t >= stand - kCycle - 1e-9) s.person_speed = last_speed;
    if (t >= stand - 1e-9) {
      s.person_speed = 0.0;
      s.person_walking = false;
      s.person_paused = true;
      s.gap_true = 0.75 + 0.9 * (t - stand);
    }
    if (t >= brake - 1e-9) s.robot_speed = std::max(0.0, 0.9 - 0.6 * (t - brake));
    samples.push_back(s);
  }
  return samples;
}

TEST(GuideMetricsTest, StopReactionRunsFromThePersonStandingToTheRobotStanding) {
  // Braking from the stand: 0.9 m/s at 0.6 m/s² is 1.5 s; the odometry reads 0 at 11.6 s.
  SpeedSyncFigures f = MeasureSpeedSync(PauseAndBrake(10.0, 0.3, 10.0, 14.0));
  EXPECT_NEAR(f.stop_reaction_max, 1.6, 1e-9);
  EXPECT_NEAR(f.deceleration_max, 0.6, 1e-9);
  EXPECT_NEAR(f.acceleration_max, 0.0, 1e-9);
  // A person whose last walking cycle read only 0.03 m/s still came to a stand (the summary once
  // needed more than 0.05 m/s there and missed such stops).
  f = MeasureSpeedSync(PauseAndBrake(10.0, 0.03, 10.4, 14.0));
  EXPECT_NEAR(f.stop_reaction_max, 2.0, 1e-9);
  // The gap while paused counts.
  EXPECT_GT(f.gap_max, 0.75 + 0.9 * 1.5);
}

TEST(GuideMetricsTest, AStandBehindARobotThatAlreadyStandsIsNoStopToReactTo) {
  std::vector<GuideSample> samples = PauseAndBrake(10.0, 0.3, 5.0, 14.0);  // stood at 6.6 s
  EXPECT_EQ(MeasureSpeedSync(samples).stop_reaction_max, 0.0);
  // Of two pauses, the slower reaction is the figure.
  std::vector<GuideSample> first = PauseAndBrake(10.0, 0.3, 10.0, 14.0);
  std::vector<GuideSample> second = PauseAndBrake(10.0, 0.3, 10.6, 14.0);
  for (GuideSample& s : second) s.time += 14.0;
  first.insert(first.end(), second.begin(), second.end());
  EXPECT_NEAR(MeasureSpeedSync(first).stop_reaction_max, 2.2, 1e-9);
}

TEST(GuideMetricsTest, RegionChangesAreCountedAndTheBusiestSecondFound) {
  std::vector<GuideSample> samples;
  for (int i = 0; i < 30; ++i) samples.push_back(Walking(i * kCycle));
  for (const int i : {5, 7, 9, 15, 25}) samples[i].region_changed = true;  // 1.0, 1.4, 1.8 s …
  SpeedSyncFigures f = MeasureSpeedSync(samples);
  EXPECT_EQ(f.region_changes, 5);
  EXPECT_EQ(f.region_changes_max_per_s, 3);
  samples[7].region_changed = false;  // 1.0 and 1.8 s: two in a second
  EXPECT_EQ(MeasureSpeedSync(samples).region_changes_max_per_s, 2);
  samples[9].region_changed = false;  // 1.0, 3.0, 5.0 s
  EXPECT_EQ(MeasureSpeedSync(samples).region_changes_max_per_s, 1);
}

TEST(GuideMetricsTest, StartSettleIsWhereTheLateralErrorLastExceedsTheTolerance) {
  std::vector<GuideSample> samples;
  for (int i = 0; i <= 100; ++i) {
    GuideSample s;
    s.position = Eigen::Vector2d(0.2 * i, 0.0);    // 0.2 m a cycle
    s.lateral = i <= 10 ? 0.2 - 0.015 * i : 0.01;  // 0.2 m off, back under 5 cm after 2.0 m
    s.mode = mission::GuideMode::kCurb;
    samples.push_back(s);
  }
  EXPECT_NEAR(StartSettleDistance(samples), 2.0, 1e-9);
  samples[20].mode = mission::GuideMode::kBlind;  // off the curb: not counted
  samples[20].lateral = 0.1;
  EXPECT_NEAR(StartSettleDistance(samples), 2.0, 1e-9);
  samples[80].lateral = 0.1;  // beyond the first 10 m: another stretch's business
  EXPECT_NEAR(StartSettleDistance(samples), 2.0, 1e-9);
  samples[40].lateral = 0.1;  // within it: not settled until there
  EXPECT_NEAR(StartSettleDistance(samples), 8.0, 1e-9);
}

}  // namespace
}  // namespace omniguide::app
