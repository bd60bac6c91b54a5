#include "omniguide/sim/drive_model.h"

#include <algorithm>
#include <cmath>

namespace omniguide::sim {
namespace {

double Approach(double current, double target, double up, double down, double dt) {
  // Speeding up (|v| growing) uses `up`, slowing down uses `down`.
  const bool speeding_up = std::abs(target) > std::abs(current) && target * current >= 0.0;
  const double step = (speeding_up ? up : down) * dt;
  if (std::abs(target - current) <= step) return target;
  return current + std::copysign(step, target - current);
}

}  // namespace

bool DriveModelOptions::IsValid(std::string* error) const { return limits.IsValid(error); }

DriveModel::DriveModel(const Drift& drift, const Noise& noise, std::uint64_t seed,
                       DriveModelOptions options)
    : options_(options), noise_(noise), rng_(seed ^ 0x0D0E7E4ull) {
  // Table 4.1 units (cm of deviation per cm driven) to metres: c_i · 0.01 / 0.01^i.
  drift_m_.coefficients.resize(drift.coefficients_cm.size());
  for (std::size_t i = 0; i < drift.coefficients_cm.size(); ++i) {
    drift_m_.coefficients[i] =
        drift.coefficients_cm[i] * 0.01 / std::pow(0.01, static_cast<double>(i));
  }
}

void DriveModel::SetTarget(const robot::VelocityCommand& command) {
  const robot::DriveLimits& l = options_.limits;
  emergency_ = command.emergency_stop;
  target_.linear = emergency_ ? 0.0 : std::clamp(command.linear, -l.max_linear, l.max_linear);
  target_.angular = emergency_ ? 0.0 : std::clamp(command.angular, -l.max_angular, l.max_angular);
}

void DriveModel::EndStraightRun() {
  in_run_ = false;
  run_distance_ = 0.0;
}

void DriveModel::Step(double dt) {
  const robot::DriveLimits& l = options_.limits;
  const double deceleration = emergency_ ? l.emergency_deceleration : l.deceleration;
  velocity_.linear = Approach(velocity_.linear, target_.linear, l.acceleration, deceleration, dt);
  velocity_.angular = Approach(velocity_.angular, target_.angular, l.angular_acceleration,
                               l.angular_acceleration, dt);
  const double ds = velocity_.linear * dt, dtheta = velocity_.angular * dt;
  const bool moving = std::abs(ds) > 0.0;
  const bool straight = std::abs(velocity_.angular) < options_.straight_threshold;

  // Odometry: what the encoders say, with zero-mean random error per metre.
  std::normal_distribution<double> unit(0.0, 1.0);
  // Random walks whose standard deviation grows as the square root of the distance driven and
  // of the angle turned: σ = fraction · √(1 m) after 1 m, σ = fraction · √(1 rad) after 1 rad.
  const double ds_odometry = ds + noise_.odometry_distance * std::sqrt(std::abs(ds)) * unit(rng_);
  const double heading_error_step =
      noise_.odometry_heading * std::sqrt(std::abs(dtheta)) * unit(rng_);
  heading_error_ += heading_error_step;
  const double mid_yaw = odometry_pose_.yaw + 0.5 * dtheta;
  odometry_pose_.x += ds_odometry * std::cos(mid_yaw);
  odometry_pose_.y += ds_odometry * std::sin(mid_yaw);
  odometry_pose_.yaw = WrapAngle(odometry_pose_.yaw + dtheta);
  distance_ += std::abs(ds);
  odometry_distance_ += std::abs(ds_odometry);

  // Truth (Table 4.1): on a straight run the vehicle drifts left by y(s) − y(0) after s metres.
  // Its slope y'(s) has two parts: y'(0), a constant crab angle (the path runs at atan y'(0)
  // to the body while driving straight), and the growth atan y'(s) − atan y'(0), a real turn
  // of the body that stays after the run. Integrating the motion along that direction gives
  // the lateral drift y(s) − y(0) and keeps slow steering (below the straight threshold)
  // moving the robot as it should. The random heading error adds on top.
  double crab = 0.0;
  if (straight && moving) {
    if (!in_run_) {
      in_run_ = true;
      run_distance_ = 0.0;
    }
    run_distance_ += std::abs(ds);
    const double sign = velocity_.linear >= 0.0 ? 1.0 : -1.0;
    const double slope0 = std::atan(drift_m_.Derivative(0.0));
    run_drift_heading_ = sign * (std::atan(drift_m_.Derivative(run_distance_)) - slope0);
    crab = sign * slope0;
  } else if (in_run_) {
    committed_drift_heading_ += run_drift_heading_;
    run_drift_heading_ = 0.0;
    EndStraightRun();
  }
  const double true_yaw = WrapAngle(odometry_pose_.yaw + heading_error_ + committed_drift_heading_ +
                                    run_drift_heading_);
  const double true_mid = true_pose_.yaw + 0.5 * WrapAngle(true_yaw - true_pose_.yaw) + crab;
  true_pose_.x += ds * std::cos(true_mid);
  true_pose_.y += ds * std::sin(true_mid);
  true_pose_.yaw = true_yaw;
}

}  // namespace omniguide::sim
