#include "omniguide/mission/dead_reckoning.h"

#include <cmath>

namespace omniguide::mission {

DeadReckoner::DeadReckoner(const calib::OdometerDriftModel& model, double straight_threshold,
                           const nav::CurbAnchorOptions& anchor, CurbSide curb_side,
                           const Pose2& start)
    : model_(model),
      straight_threshold_(straight_threshold),
      estimate_(start),
      anchor_(anchor, curb_side) {}

Pose2 DeadReckoner::Correct(const robot::Odometry& odometry) {
  if (!started_) {
    // The map frame's start is `estimate_`; odometry is relative to where it started.
    previous_ = odometry.pose;
    previous_distance_ = odometry.distance;
    started_ = true;
    return estimate_;
  }
  const Pose2 motion = previous_.inverse() * odometry.pose;
  const double ds = std::max(0.0, odometry.distance - previous_distance_);
  const double yaw_before = estimate_.yaw;
  estimate_ = estimate_ * motion;
  pending_travelled_ += ds;
  pending_turned_ += std::abs(WrapAngle(motion.yaw));
  // The reading's measured turn rate is that of the cycle just driven.
  if (std::abs(odometry.velocity.angular) < straight_threshold_ && ds > 0.0) {
    estimate_ = model_.CorrectStraightStep(estimate_, yaw_before, run_distance_, ds);
    run_distance_ += ds;
  } else {
    run_distance_ = 0.0;
  }
  previous_ = odometry.pose;
  previous_distance_ = odometry.distance;
  return estimate_;
}

Pose2 DeadReckoner::Anchor(const nav::GuideObservation& observation, bool following) {
  estimate_ =
      anchor_.Update(estimate_, pending_travelled_, pending_turned_, observation, following);
  pending_travelled_ = pending_turned_ = 0.0;
  return estimate_;
}

}  // namespace omniguide::mission
