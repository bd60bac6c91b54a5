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
  target_.linear = std::clamp(command.linear, -l.max_linear, l.max_linear);
  target_.angular = std::clamp(command.angular, -l.max_angular, l.max_angular);
}

void DriveModel::EndStraightRun() {
  in_run_ = false;
  run_distance_ = 0.0;
}

void DriveModel::Step(double dt) {
  const robot::DriveLimits& l = options_.limits;
  velocity_.linear = Approach(velocity_.linear, target_.linear, l.acceleration, l.deceleration, dt);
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

  // Truth: during a straight run, the odometry's displacement along the run, plus the
  // systematic left drift y(s) − y(0) and heading error atan(y'(s)) (Table 4.1); elsewhere the
  // true pose integrates the same wheel motion with the heading error it has accumulated.
  if (straight && moving) {
    if (!in_run_) {
      in_run_ = true;
      run_true_start_ = true_pose_;
      run_odometry_start_ = odometry_pose_;
      run_heading_error_start_ = heading_error_;
      run_distance_ = 0.0;
      run_signed_ = 0.0;
      run_random_lateral_ = 0.0;
    }
    run_distance_ += std::abs(ds);
    run_signed_ += ds;
    // The random heading error moves the true path sideways too.
    run_random_lateral_ += std::sin(heading_error_ - run_heading_error_start_) * ds;
    const double s = run_distance_;
    const double lateral = drift_m_(s) - drift_m_(0.0);
    const double heading = std::atan(drift_m_.Derivative(s));
    const double sign = velocity_.linear >= 0.0 ? 1.0 : -1.0;
    const Eigen::Vector2d in_run(run_signed_, sign * lateral + run_random_lateral_);  // run frame
    const Eigen::Vector2d position = run_true_start_ * in_run;
    true_pose_ = {position.x(), position.y(),
                  WrapAngle(run_true_start_.yaw + (odometry_pose_.yaw - run_odometry_start_.yaw) +
                            sign * heading + (heading_error_ - run_heading_error_start_))};
  } else {
    if (in_run_) EndStraightRun();
    const double true_mid = true_pose_.yaw + 0.5 * dtheta;
    true_pose_.x += ds * std::cos(true_mid);
    true_pose_.y += ds * std::sin(true_mid);
    true_pose_.yaw = WrapAngle(true_pose_.yaw + dtheta + heading_error_step);
  }
}

}  // namespace omniguide::sim
