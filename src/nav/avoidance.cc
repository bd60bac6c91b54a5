#include "omniguide/nav/avoidance.h"

#include <fmt/format.h>

#include <cmath>

namespace omniguide::nav {

bool AvoidanceOptions::IsValid(std::string* error) const {
  if (!(passer_half_width > 0.0 && passer_half_width < 1.0) || !(clearance >= 0.0) ||
      !(edge_margin >= 0.0) || !(min_depth >= 0.0) || !(hold_past >= 0.0) ||
      !(return_angle > 0.0 && return_angle < 1.2)) {
    if (error) {
      *error =
          "avoidance: passer half-width in (0, 1) m, clearance, margin, depths >= 0, return "
          "angle in (0, 1.2) rad";
    }
    return false;
  }
  return true;
}

const char* ToString(AvoidSide side) {
  switch (side) {
    case AvoidSide::kNone:
      return "none";
    case AvoidSide::kLeft:
      return "left";
    case AvoidSide::kRight:
      return "right";
  }
  return "?";
}

AvoidancePlan PlanAvoidance(const ObstacleSighting& obstacle, const RouteContext& route,
                            const AvoidanceOptions& options) {
  AvoidancePlan plan;
  const Pose2& T = obstacle.T_map_base;
  const Eigen::Vector2d position = T.translation();
  // The obstacle's near face corners in the map frame.
  plan.o_left = T * Eigen::Vector2d(obstacle.nearest_distance, obstacle.y_left);
  plan.o_right = T * Eigen::Vector2d(obstacle.nearest_distance, obstacle.y_right);
  // Eq. 6.3–6.5 (Alg. 6.5 Step 3): x_u from O_R to O_L; AP beside each corner, the passer's
  // half-width plus the clearance out (ERRATA 20: not the vehicle's full width).
  Eigen::Vector2d across = plan.o_left - plan.o_right;
  if (across.norm() < 1e-6) {  // a point-like obstacle: across the robot's heading
    across = Eigen::Vector2d(-std::sin(T.yaw), std::cos(T.yaw));
  }
  const Eigen::Vector2d x_u = across.normalized();
  const double offset = options.passer_half_width + options.clearance;
  plan.ap1 = plan.o_left + offset * x_u;
  plan.ap2 = plan.o_right - offset * x_u;

  // Eq. 6.3–6.4 as ERRATA 21: N_VD is d = 2·D₀ + DEPTH along V = NODE_D − NODE_F from the
  // vehicle's projection onto the segment.
  const Eigen::Vector2d segment = route.to - route.from;
  const double length = segment.norm();
  const Eigen::Vector2d v = length > 1e-9 ? Eigen::Vector2d(segment / length)
                                          : Eigen::Vector2d(std::cos(T.yaw), std::sin(T.yaw));
  const Eigen::Vector2d left_normal(-v.y(), v.x());
  const double along = (position - route.from).dot(v);
  const double d = 2.0 * obstacle.nearest_distance + obstacle.depth;
  plan.virtual_node = route.from + (along + d) * v;
  plan.aim = plan.virtual_node;
  // ERRATA 20 (Fig. 6.12b): past a turning NODE_D, N_VD would leave the sidewalk: aim for
  // NODE_{D+1}, the node after the turn.
  if (route.to_is_turning && along + d > length && route.after) {
    plan.aims_past_turn = true;
    plan.aim = *route.after;
  }

  // Alg. 6.3 Steps 3–4 as ERRATA 20: an AP fits where the passer, centred on it, keeps its
  // side edge_margin inside the curb and the other edge.
  const auto fits = [&](const Eigen::Vector2d& ap, std::string* why) {
    const double lateral = (ap - route.from).dot(left_normal);
    const double lowest = std::min(route.curb_offset, route.far_offset);
    const double highest = std::max(route.curb_offset, route.far_offset);
    const double lo = lowest + options.edge_margin + options.passer_half_width;
    const double hi = highest - options.edge_margin - options.passer_half_width;
    if (lateral < lo) {
      *why = fmt::format("{:.2f} m short of room on the right", lo - lateral);
      return false;
    }
    if (lateral > hi) {
      *why = fmt::format("{:.2f} m short of room on the left", lateral - hi);
      return false;
    }
    return true;
  };
  std::string why1, why2;
  plan.ap1_fits = fits(plan.ap1, &why1);
  plan.ap2_fits = fits(plan.ap2, &why2);
  // Alg. 6.5 Steps 5–6: the shorter path to where it goes next, among the sides that fit.
  plan.d1 = (plan.ap1 - position).norm() + (plan.aim - plan.ap1).norm();
  plan.d2 = (plan.ap2 - position).norm() + (plan.aim - plan.ap2).norm();
  // AP₁ is beside O_L: on the robot's left when O_L is (x_u points left of the heading).
  const bool ap1_is_left = x_u.dot(Eigen::Vector2d(-std::sin(T.yaw), std::cos(T.yaw))) >= 0.0;
  const AvoidSide side1 = ap1_is_left ? AvoidSide::kLeft : AvoidSide::kRight;
  const AvoidSide side2 = ap1_is_left ? AvoidSide::kRight : AvoidSide::kLeft;
  // The pass point, and N_VD far enough past it to come back to the line.
  const auto finish = [&](const Eigen::Vector2d& ap) {
    const double hold = std::max(obstacle.depth, options.min_depth) + options.hold_past;
    plan.pass = ap + hold * v;
    const double pass_along = (plan.pass - route.from).dot(v);
    const double lateral = std::abs((plan.pass - route.from).dot(left_normal));
    const double needed = pass_along + lateral / std::tan(options.return_angle);
    if (!plan.aims_past_turn && (plan.virtual_node - route.from).dot(v) < needed) {
      plan.virtual_node = route.from + needed * v;
      plan.aim = plan.virtual_node;
    }
  };
  if (plan.ap1_fits && (!plan.ap2_fits || plan.d1 <= plan.d2)) {
    plan.side = side1;
    plan.chosen = plan.ap1;
    finish(plan.ap1);
    if (!plan.ap2_fits) plan.reason = fmt::format("{} side refused: {}", ToString(side2), why2);
  } else if (plan.ap2_fits) {
    plan.side = side2;
    plan.chosen = plan.ap2;
    finish(plan.ap2);
    if (!plan.ap1_fits) plan.reason = fmt::format("{} side refused: {}", ToString(side1), why1);
  } else {
    plan.blocked = true;
    plan.reason = fmt::format("sidewalk blocked: {} side {}; {} side {}", ToString(side1), why1,
                              ToString(side2), why2);
  }
  return plan;
}

}  // namespace omniguide::nav
