#include "omniguide/nav/teach_control.h"

#include <algorithm>
#include <cmath>

#include "omniguide/core/units.h"

namespace omniguide::nav {

const char* ToString(FollowerState state) {
  switch (state) {
    case FollowerState::kFollowing:
      return "following";
    case FollowerState::kTurningCorner:
      return "turning";
    case FollowerState::kLost:
      return "lost";
  }
  return "?";
}

bool CurbFollowerOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(set_distance > 0.0 && cruise_speed > 0.0 && damage_speed > 0.0 &&
        damage_speed <= cruise_speed)) {
    return fail("curb follower: set distance and speeds > 0, damage speed <= cruise speed");
  }
  if (!(damage_near > 0.0 && damage_near < set_distance && damage_far > 0.0)) {
    return fail("curb follower: damage zones must lie between the curb and the set distance");
  }
  if (!(lookahead > 0.0 && max_approach > 0.0 && max_approach < kPi / 2.0 && heading_gain > 0.0 &&
        max_angular > 0.0 && corner_turn_rate > 0.0 && corner_tolerance > 0.0 &&
        corner_margin >= 0.0)) {
    return fail("curb follower: gains and limits must be > 0");
  }
  return true;
}

FollowerDecision CurbFollower::Update(const GuideObservation& observation, double heading) {
  FollowerDecision decision;
  const double side = SideSign(options_.curb_side);
  if (turning_) {
    const double remaining = WrapAngle(turn_target_ - heading);
    if (std::abs(remaining) > options_.corner_tolerance) {
      decision.state = FollowerState::kTurningCorner;
      decision.command.angular =
          std::copysign(std::min(options_.corner_turn_rate, 2.0 * std::abs(remaining)), remaining);
      return decision;
    }
    turning_ = false;
  }
  if (!observation.found) {
    decision.state = FollowerState::kLost;  // stop; the user takes over by hand
    return decision;
  }
  // An outer corner: the curb crosses the path ahead; turn away from the curb by 90°.
  if (observation.ahead &&
      observation.ahead_distance <= options_.set_distance + options_.corner_margin) {
    turning_ = true;
    turn_target_ = WrapAngle(heading + side * kPi / 2.0);
    decision.turning_point = true;
    decision.state = FollowerState::kTurningCorner;
    decision.command.angular = side * options_.corner_turn_rate;
    return decision;
  }
  // Alg. 5.5 Steps 10–11: heading parallel to the line, closing the distance error over the
  // lookahead (too far from a right-hand curb: aim to the right).
  const double error = observation.distance - options_.set_distance;
  const double approach = std::clamp(-side * std::atan2(error, options_.lookahead),
                                     -options_.max_approach, options_.max_approach);
  // The robot's heading relative to the line is −γ; aim for `approach` relative to it.
  decision.command.angular = std::clamp(options_.heading_gain * (approach + observation.gamma),
                                        -options_.max_angular, options_.max_angular);
  decision.in_damage_zone = error < -options_.damage_near || error > options_.damage_far;
  decision.command.linear = decision.in_damage_zone ? options_.damage_speed : options_.cruise_speed;
  return decision;
}

bool BlindNavigatorOptions::IsValid(std::string* error) const {
  if (!(forward_speed > 0.0 && turn_angle > 0.0 && turn_angle <= kPi && turn_rate > 0.0 &&
        heading_gain > 0.0 && tolerance > 0.0 && lookahead > 0.0 && max_approach > 0.0 &&
        max_approach < kPi / 2.0)) {
    if (error) *error = "blind navigation: speeds, angle and gains must be > 0 (angle <= 180°)";
    return false;
  }
  return true;
}

void BlindNavigator::Apply(BlindCommand command, const Pose2& estimate,
                           std::optional<double> direction) {
  switch (command) {
    case BlindCommand::kStop:
      mode_ = Mode::kStopped;
      break;
    case BlindCommand::kForward:
      mode_ = Mode::kForward;
      target_heading_ = direction.value_or(estimate.yaw);
      line_point_ = estimate.translation();
      break;
    case BlindCommand::kTurnLeft:
    case BlindCommand::kTurnRight:
      mode_ = Mode::kTurning;
      target_heading_ = WrapAngle(estimate.yaw + (command == BlindCommand::kTurnLeft ? 1.0 : -1.0) *
                                                     options_.turn_angle);
      break;
  }
}

robot::VelocityCommand BlindNavigator::Update(const Pose2& estimate) {
  robot::VelocityCommand c;
  const double error = WrapAngle(target_heading_ - estimate.yaw);
  switch (mode_) {
    case Mode::kStopped:
      break;
    case Mode::kForward: {
      // Back onto the line over the lookahead (left of it: aim right).
      const Eigen::Vector2d left(-std::sin(target_heading_), std::cos(target_heading_));
      const double offset = (estimate.translation() - line_point_).dot(left);
      const double approach = std::clamp(-std::atan2(offset, options_.lookahead),
                                         -options_.max_approach, options_.max_approach);
      c.linear = options_.forward_speed;
      c.angular = options_.heading_gain * WrapAngle(error + approach);
      break;
    }
    case Mode::kTurning:
      if (std::abs(error) <= options_.tolerance) {
        mode_ = Mode::kStopped;  // done: wait for the next command
        break;
      }
      c.angular = std::copysign(std::min(options_.turn_rate, 2.0 * std::abs(error)), error);
      break;
  }
  return c;
}

bool SafetyOptions::IsValid(std::string* error) const {
  if (!(max_frame_age > 0.0 && max_odometry_age > 0.0 && max_sonar_age >= 0.0)) {
    if (error) *error = "safety: frame and odometry ages must be > 0 s, sonar age >= 0 s";
    return false;
  }
  return true;
}

SafetySupervisor::Verdict SafetySupervisor::Gate(const robot::VelocityCommand& wanted,
                                                 robot::Time now,
                                                 std::optional<robot::Time> frame_stamp,
                                                 const robot::Odometry& odometry,
                                                 std::optional<robot::Time> sonar_stamp) const {
  Verdict v;
  const auto stop = [&](std::string reason) {
    v.stopped = true;
    v.reason = std::move(reason);
    v.command = {};
    return v;
  };
  if (!std::isfinite(wanted.linear) || !std::isfinite(wanted.angular)) {
    return stop("non-finite velocity command");
  }
  if (!frame_stamp) return stop("no camera frame");
  if (now - *frame_stamp > options_.max_frame_age) return stop("camera frame is stale");
  if (!std::isfinite(odometry.pose.x) || !std::isfinite(odometry.pose.y) ||
      !std::isfinite(odometry.pose.yaw) || !std::isfinite(odometry.distance)) {
    return stop("odometry reading is not finite");
  }
  if (now - odometry.stamp > options_.max_odometry_age) return stop("odometry is stale");
  if (options_.max_sonar_age > 0.0 &&
      (!sonar_stamp || now - *sonar_stamp > options_.max_sonar_age)) {
    return stop("sonar is silent");
  }
  v.command = wanted;
  return v;
}

}  // namespace omniguide::nav
