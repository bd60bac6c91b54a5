// A differential-drive base with the reference velocity and acceleration limits, and an
// odometer that drifts as the thesis measured (Table 4.1): on a straight run the true vehicle
// veers left of where the odometer says, by y(s) = Σ c_i s^i (s = distance since the run
// began), with heading error atan(y'(s)); plus zero-mean random error per metre driven.
// Ground truth is kept apart and only the simulator's own API returns it.
#pragma once

#include <cstdint>
#include <random>

#include "omniguide/fit/polynomial.h"
#include "omniguide/robot/interfaces.h"
#include "omniguide/sim/world.h"

namespace omniguide::sim {

struct DriveModelOptions {
  robot::DriveLimits limits;
  /// |ω| below this (rad/s) counts as driving straight, so the drift run continues.
  double straight_threshold = 0.02;
  bool IsValid(std::string* error) const;
};

class DriveModel {
 public:
  DriveModel(const Drift& drift, const Noise& noise, std::uint64_t seed,
             DriveModelOptions options = {});

  /// Sets the velocity target (clamped to the limits).
  void SetTarget(const robot::VelocityCommand& command);
  /// Places the true vehicle before the first Step (a start off the taught pose); the odometer
  /// still starts at the origin, as a real one does.
  void PlaceTruth(const Pose2& pose) { true_pose_ = pose; }
  /// Advances by dt (s): accelerates toward the target, integrates truth and odometry.
  void Step(double dt);

  const Pose2& true_pose() const { return true_pose_; }
  const Pose2& odometry_pose() const { return odometry_pose_; }
  /// Path length the odometer reports (m), with its random error.
  double distance() const { return odometry_distance_; }
  /// Path length actually driven (m): ground truth.
  double true_distance() const { return distance_; }
  const robot::VelocityCommand& velocity() const { return velocity_; }
  const robot::DriveLimits& limits() const { return options_.limits; }

 private:
  void EndStraightRun();

  DriveModelOptions options_;
  fit::Polynomial drift_m_;  // lateral drift (m) of distance (m)
  Noise noise_;
  std::mt19937_64 rng_;
  robot::VelocityCommand target_, velocity_;
  bool emergency_ = false;  // the last command was an emergency stop
  Pose2 true_pose_, odometry_pose_;
  double distance_ = 0.0;
  double odometry_distance_ = 0.0;
  // The current straight run: where it began (true and odometry), how far it has gone.
  bool in_run_ = false;
  Pose2 run_true_start_, run_odometry_start_;
  double run_distance_ = 0.0;             // true path length of the run (m)
  double run_drift_heading_ = 0.0;        // the body's drift turn in this run (rad)
  double committed_drift_heading_ = 0.0;  // … and in the runs before (rad)
  double heading_error_ = 0.0;  // random heading error accumulated (rad), truth − odometry
};

}  // namespace omniguide::sim
