// The guide run's evaluation figures (docs/guide.md, "Output"): from per-cycle truth the robot
// never sees, pure functions of the samples, so the arithmetic the acceptance is judged on is
// tested on sequences made by hand (guide_metrics_test.cc).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "omniguide/mission/guide.h"
#include "omniguide/nav/speed_sync.h"

namespace omniguide::app {

/// One guide cycle as the evaluation sees it.
struct GuideSample {
  double time = 0.0;                   ///< s
  double gap_measured = std::nan("");  ///< m, the speed sync's d (NaN: no track)
  double gap_true = 0.0;               ///< m, rear edge to the person's body centre (track)
  double robot_speed = 0.0;            ///< m/s, odometry read this cycle
  double person_speed = 0.0;           ///< m/s, the person's true speed
  double target_speed = 0.0;           ///< m/s, the speed sync's target
  double lateral = 0.0;                ///< m, truth to the taught run's true path
  nav::GapRegion region = nav::GapRegion::kMiddle;  ///< the speed sync's region
  bool person_walking = false;  ///< the person's activity is walking (not aside)
  bool person_paused = false;   ///< a scripted pause
  bool waiting = false;         ///< the speed sync waits for the person
  bool region_changed = false;
  mission::GuideMode mode = mission::GuideMode::kCurb;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< m, the robot's true position
};

struct SpeedSyncFigures {
  /// Cycles the person walked (faster than kWalkingSpeed), and those in the middle region.
  int walking_cycles = 0, walking_middle = 0;
  /// m: the largest true and estimated gap while the person was behind the robot (walking or
  /// paused; not stepping aside).
  double gap_max = 0.0, gap_max_estimated = 0.0;
  /// s: the longest time from the person coming to a stand (a scripted pause, the robot still
  /// moving) to the robot standing.
  double stop_reaction_max = 0.0;
  /// m/s²: of the odometry's speed from cycle to cycle.
  double acceleration_max = 0.0, deceleration_max = 0.0;
  int region_changes = 0;
  int region_changes_max_per_s = 0;  ///< in any window of 1 s
  double middle_fraction() const {
    return walking_cycles > 0 ? static_cast<double>(walking_middle) / walking_cycles : 0.0;
  }
};

/// m/s: a person faster than this is walking; a speed at or below kStandingSpeed is a stand
/// (the person model decelerates to exactly 0); a robot at or below kRobotStandingSpeed (its
/// odometry's noise floor) stands.
inline constexpr double kWalkingSpeed = 0.1, kStandingSpeed = 1e-6, kRobotStandingSpeed = 0.02;

SpeedSyncFigures MeasureSpeedSync(const std::vector<GuideSample>& samples);

/// m driven until the lateral error stays below `tolerance` (m), looking at curb cycles within
/// the first `window` m (the start's stretch): the recovery from an off-start.
double StartSettleDistance(const std::vector<GuideSample>& samples, double tolerance = 0.05,
                           double window = 10.0);

}  // namespace omniguide::app
