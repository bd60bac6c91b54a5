#include "mission/guide_modes.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "omniguide/core/units.h"

namespace omniguide::mission::guide_stages {

// ---- curb and blind stretches ---------------------------------------------------------------

GuideMode RouteMode::ModeOf(const nav::RouteTracker& tracker) {
  return tracker.kind() == nav::SegmentKind::kCurb ? GuideMode::kCurb : GuideMode::kBlind;
}

ModeOutput RouteMode::Step(ModeContext& c, const ModeInputs& in, GuideMode& mode,
                           nav::SpeedCaps& caps) {
  nav::RouteTracker& tracker = c.tracker;
  const nav::SegmentKind kind_before = tracker.kind();
  const int passed = in.sensed.odometry_ok ? tracker.Advance(c.estimator.T_map_base()) : 0;
  if (passed > 0 && !tracker.arrived()) {
    if (tracker.kind() == nav::SegmentKind::kCurb) {
      c.estimator.NextCurbSegment(kind_before == nav::SegmentKind::kCurb);
    }
    if (tracker.kind() != kind_before) {
      c.events
          .Emit(GuidanceEventKind::kStretch,
                fmt::format("node {}: {} stretch", tracker.segment(), ToString(tracker.kind())))
          .node = tracker.segment();
    }
  }
  if (tracker.arrived()) {
    mode = GuideMode::kArrived;
    return {};
  }
  mode = ModeOf(tracker);
  if (tracker.TurnAtEnd() && StartsTurn(c, in)) {
    mode = GuideMode::kTurning;
    caps.Hold(std::max(0.0, in.sensed.odometry.velocity.linear));
    return {};
  }
  if (mode == GuideMode::kCurb) return FollowCurb(c, in);
  // Blind: node to node on the corrected estimate. The odometer model's predicted drift is in
  // the estimate, so steering it back onto the segment compensates the drift.
  ModeOutput out;
  out.wanted.angular = tracker.SteerAlongSegment(c.estimator.T_map_base());
  out.wanted.linear = in.sync.speed;
  out.anchoring = Anchoring::kDeadReckon;
  return out;
}

bool RouteMode::StartsTurn(ModeContext& c, const ModeInputs& in) {
  // At the projection test, or earlier where the frontal window sees the taught corner's curb
  // across the path (a fix along the route: the robot is where the teacher's robot was when it
  // saw it).
  const nav::RouteTracker& tracker = c.tracker;
  const Pose2 estimate = c.estimator.T_map_base();
  const nav::GuideObservation& guide = in.sensed.guide;
  const double remaining = tracker.Remaining(estimate);
  const bool in_window = remaining <= c.options.route.corner_window;
  const bool corner_seen =
      in_window && guide.found && guide.ahead &&
      guide.ahead_distance <= c.follower.set_distance + c.follower.corner_margin;
  // Or where going on would bring the body nearer the curb than turn_clearance while it turns
  // (a taught corner cut on a diagonal ends pointing at the next curb).
  const bool sweep_tight =
      in_window && tracker.TurnSweepClearance(estimate) <= c.options.approach.turn_clearance;
  // Or where the collision monitor holds the robot within held_turn_reach of the node: the
  // next stretch's curb in front (a taught corner node can lie closer to it than the monitor
  // lets the robot come). The turn in place is gated by its own sweep.
  const bool held =
      in.last_zone == nav::CollisionZone::kStop && remaining <= c.options.approach.held_turn_reach;
  if (!(corner_seen || sweep_tight || held || remaining <= 0.0)) return false;
  if (corner_seen) {
    const double direction = tracker.Direction(tracker.segment());
    const Eigen::Vector2d fixed =
        estimate.translation() +
        remaining * Eigen::Vector2d(std::cos(direction), std::sin(direction));
    c.estimator.Fix({fixed.x(), fixed.y(), estimate.yaw});
  }
  c.events
      .Emit(GuidanceEventKind::kTurnStarted,
            fmt::format("turning node {}{}: turning to {:.1f} deg", tracker.segment() + 1,
                        corner_seen   ? " (curb seen ahead)"
                        : sweep_tight ? " (turning here keeps clear of the curb)"
                        : held        ? " (held by the collision monitor at the node)"
                                      : "",
                        RadToDeg(tracker.TurnHeading())))
      .node = tracker.segment() + 1;
  return true;
}

ModeOutput RouteMode::FollowCurb(ModeContext& c, const ModeInputs& in) {
  const nav::RouteTracker& tracker = c.tracker;
  const Pose2 estimate = c.estimator.T_map_base();
  ModeOutput out;
  c.follower.set_distance = tracker.SetDistance(estimate);
  const double speed = in.sync.speed;
  // Near a corner the lateral window sees the curb bend: the taught segment steers there.
  if (in.sensed.guide.found && !tracker.InCornerZone(estimate, c.options.approach.corner_zone)) {
    nav::CurbFollower follower(c.follower);
    nav::GuideObservation steer_on = in.sensed.guide;
    steer_on.ahead = false;  // corners come from the map here
    const nav::FollowerDecision d = follower.Update(steer_on, estimate.yaw);
    out.wanted.angular = d.command.angular;
    out.wanted.linear = d.in_damage_zone ? std::min(speed, c.follower.damage_speed) : speed;
    out.anchoring = Anchoring::kFollowCurb;
  } else {
    // The line is out of view (a shadow, a parked bicycle) or bends at a corner: keep to the
    // taught segment.
    out.wanted.angular = tracker.SteerAlongSegment(estimate);
    out.wanted.linear = speed;
    out.anchoring = Anchoring::kDeadReckon;
  }
  return out;
}

// ---- turn in place --------------------------------------------------------------------------

ModeOutput TurnMode::Step(ModeContext& c, const ModeInputs& in, GuideMode& mode,
                          nav::SpeedCaps& caps) {
  nav::RouteTracker& tracker = c.tracker;
  ModeOutput out;
  out.wanted = tracker.TurnCommand(c.estimator.T_map_base().yaw);
  out.anchoring = Anchoring::kDeadReckon;
  if (tracker.TurnDone(c.estimator.T_map_base().yaw)) {
    tracker.FinishTurn();
    c.events
        .Emit(GuidanceEventKind::kTurnDone,
              fmt::format("turned to {:.1f} deg at node {}", RadToDeg(c.estimator.T_map_base().yaw),
                          tracker.segment()))
        .node = tracker.segment();
    mode = tracker.arrived() ? GuideMode::kArrived : RouteMode::ModeOf(tracker);
    c.estimator.ReacquireAfterAnchoring();
    out.wanted = {};
    c.sync.StartOff(in.sensed.time);  // the person stood while the robot turned: off together
  }
  caps.Hold(std::max(0.0, in.sensed.odometry.velocity.linear));
  return out;
}

// ---- stepping around an obstacle ------------------------------------------------------------

void AvoidMode::Enter(ModeContext& c, const nav::AvoidancePlan& plan, const ObstacleView& view) {
  plan_ = plan;
  leg_ = 0;
  const vision::ObstacleMeasurement& m = view.nearest;
  GuidanceEvent& e = c.events.Emit(
      GuidanceEventKind::kAvoiding,
      fmt::format("{} {:.2f} m ahead, y {:+.2f} to {:+.2f} m: passing on the {}{}{}",
                  view.nearest_overhead ? fmt::format("overhead obstacle ({:.2f} m up)", m.height)
                                        : std::string("obstacle"),
                  m.nearest_distance, m.y_right, m.y_left, nav::ToString(plan.side),
                  plan.aims_past_turn ? ", on to the node after the turn" : "",
                  plan.reason.empty() ? "" : " (" + plan.reason + ")"));
  e.distance = m.nearest_distance;
  e.side = nav::ToString(plan.side);
  e.reason = plan.reason;
}

Eigen::Vector2d AvoidMode::TargetOf(int leg) const {
  return leg == 0 ? plan_->chosen : leg == 1 ? plan_->pass : plan_->aim;
}

ModeOutput AvoidMode::Step(ModeContext& c, const ModeInputs& in, GuideMode& mode,
                           nav::SpeedCaps& caps) {
  nav::RouteTracker& tracker = c.tracker;
  // Steering at the target, off the taught distance: the curb does not anchor meanwhile.
  ModeOutput out;
  out.anchoring = Anchoring::kDeadReckon;
  const Pose2 estimate = c.estimator.T_map_base();
  if (in.sensed.odometry_ok && !plan_->aims_past_turn) tracker.Advance(estimate);
  const double direction = tracker.Direction(tracker.segment());
  const Eigen::Vector2d along(std::cos(direction), std::sin(direction));
  // The last leg, back to the line through N_VD along the segment: the lateral offset.
  const Eigen::Vector2d normal(-along.y(), along.x());
  const double off_line = (estimate.translation() - plan_->aim).dot(normal);
  const bool merging = !plan_->aims_past_turn;
  for (int leg = leg_; leg < 3; ++leg) {
    const Eigen::Vector2d to_target = TargetOf(leg) - estimate.translation();
    if (leg == 2 && merging) {
      // Done when back on the line, or (never back) return_lookahead past N_VD; before a turn,
      // at N_VD itself (merging on past it drives into the next stretch's curb). Not ended at
      // the corner zone: a robot still off the line there would turn off the taught corner.
      const double slack = tracker.TurnAtEnd() ? 0.0 : c.options.passing.return_lookahead;
      if (std::abs(off_line) > c.options.passing.return_settled && to_target.dot(along) > -slack)
        break;
    } else if (to_target.norm() > c.options.passing.reach_radius && to_target.dot(along) > 0.0) {
      break;
    }
    leg_ = leg + 1;
  }
  if (leg_ >= 3) {
    passed_.push_back(*plan_);
    if (plan_->aims_past_turn && tracker.TurnAtEnd()) tracker.FinishTurn();
    if (in.sensed.odometry_ok) tracker.Advance(estimate);
    c.events
        .Emit(GuidanceEventKind::kObstaclePassed,
              fmt::format("passed the obstacle on the {}: back to the route",
                          nav::ToString(plan_->side)))
        .side = nav::ToString(plan_->side);
    plan_.reset();
    mode = tracker.arrived() ? GuideMode::kArrived : RouteMode::ModeOf(tracker);
    c.estimator.ReacquireAfterAnchoring();
    return out;
  }
  // Back to the line (the last leg, merging) by pure pursuit: at the point return_lookahead
  // ahead of the robot's foot on the line, the heading at most the avoidance's return angle off
  // the segment. It meets the line tangentially; steering straight at N_VD would cross it at
  // the return angle and the curb follower overshoot.
  const bool merge_leg = leg_ == 2 && merging;
  const Eigen::Vector2d target = merge_leg
                                     ? Eigen::Vector2d(estimate.translation() - off_line * normal +
                                                       c.options.passing.return_lookahead * along)
                                     : TargetOf(leg_);
  const Eigen::Vector2d to_target = target - estimate.translation();
  double bearing = std::atan2(to_target.y(), to_target.x());
  if (merge_leg) {
    const double limit = c.options.avoidance.return_angle;
    bearing = direction + std::clamp(WrapAngle(bearing - direction), -limit, limit);
  }
  const double error = WrapAngle(bearing - estimate.yaw);
  out.wanted.angular = std::clamp(c.options.route.heading_gain * error,
                                  -c.options.route.max_angular, c.options.route.max_angular);
  const double cap = c.options.passing.speed * std::max(0.0, std::cos(error));
  out.wanted.linear = std::min(in.sync.speed, cap);
  if (in.sync.speed > cap) caps.Hold(cap);
  out.wanted.angular *= std::min(1.0, out.wanted.linear / c.options.approach.steer_full_speed);
  return out;
}

// ---- a blocked sidewalk ---------------------------------------------------------------------

void BlockedMode::Enter(ModeContext& c, const ObstacleView& view, robot::Time now) {
  since_ = now;
  clear_since_ = -1.0;
  const vision::ObstacleMeasurement& m = view.nearest;
  GuidanceEvent& e = c.events.Emit(
      GuidanceEventKind::kBlocked,
      fmt::format("obstacle {:.2f} m ahead, y {:+.2f} to {:+.2f} m: {}: stopped, waiting",
                  m.nearest_distance, m.y_right, m.y_left, view.plan->reason));
  e.distance = m.nearest_distance;
  e.reason = view.plan->reason;
}

bool BlockedMode::Decide(ModeContext& c, const ObstacleView& view, robot::Time now, GuideMode& mode,
                         AvoidMode& avoid, std::string* gave_up) {
  if (view.plan && !view.plan->blocked) {
    c.obstacles.ForgetOverheadViews();
    avoid.Enter(c, *view.plan, view);
    mode = GuideMode::kAvoiding;
  } else if (!view.plan) {
    if (clear_since_ < 0.0) clear_since_ = now;
    if (now - clear_since_ >= c.options.passing.clear_time) {
      c.events.Emit(GuidanceEventKind::kSidewalkClear,
                    fmt::format("sidewalk clear after {:.1f} s: going on", now - since_));
      c.obstacles.ForgetOverheadViews();
      mode = RouteMode::ModeOf(c.tracker);
      c.estimator.Reacquire();
      c.sync.StartOff(now);
    }
  } else {
    clear_since_ = -1.0;
    if (now - since_ > c.options.passing.blocked_timeout) {
      *gave_up = fmt::format("sidewalk blocked for {:.0f} s, gave up: {}",
                             c.options.passing.blocked_timeout, view.plan->reason);
      c.events.Emit(GuidanceEventKind::kGaveUp, *gave_up).reason = *gave_up;
      return false;
    }
  }
  return true;
}

ModeOutput BlockedMode::Step(ModeContext& /*c*/, nav::SpeedCaps& caps) {
  caps.Hold(0.0);
  ModeOutput out;
  out.anchoring = Anchoring::kDeadReckon;
  return out;
}

// ---- the machine ----------------------------------------------------------------------------

ModeMachine::ModeMachine(ModeContext& context)
    : c_(context), mode_(RouteMode::ModeOf(context.tracker)) {}

bool ModeMachine::Decide(const ObstacleView& view, robot::Time now, std::string* gave_up) {
  if (mode_ == GuideMode::kBlocked) {
    return blocked_.Decide(c_, view, now, mode_, avoid_, gave_up);
  }
  if (!view.plan) return true;
  c_.events.Emit(GuidanceEventKind::kObstacleSeen).distance = view.nearest.nearest_distance;
  if (view.plan->blocked) {
    blocked_.Enter(c_, view, now);
    mode_ = GuideMode::kBlocked;
  } else {
    avoid_.Enter(c_, *view.plan, view);
    mode_ = GuideMode::kAvoiding;
  }
  return true;
}

ModeOutput ModeMachine::Step(const ModeInputs& in, nav::SpeedCaps& caps) {
  switch (mode_) {
    case GuideMode::kAvoiding:
      return avoid_.Step(c_, in, mode_, caps);
    case GuideMode::kBlocked:
      return blocked_.Step(c_, caps);
    case GuideMode::kTurning:
      return turn_.Step(c_, in, mode_, caps);
    case GuideMode::kCurb:
    case GuideMode::kBlind:
    case GuideMode::kArrived:
      break;
  }
  return route_.Step(c_, in, mode_, caps);
}

}  // namespace omniguide::mission::guide_stages
