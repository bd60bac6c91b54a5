// Stepping around an obstacle on the taught route (thesis §6.2.3–6.2.4, Alg. 6.3–6.5, with
// ERRATA 20–21): two avoidance points AP₁ / AP₂ beside the obstacle's measured extent, a
// virtual node N_VD past it on the current segment, and the shorter side on which the robot
// *and the person behind it* stay on the sidewalk; neither: the sidewalk is blocked.
//
// Frames: the map frame (the taught route's, m). The obstacle comes in the base frame (as
// vision::MeasureObstacle gives it) with the pose it was seen from.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "omniguide/core/pose.h"
#include "omniguide/robot/interfaces.h"

namespace omniguide::nav {

struct AvoidanceOptions {
  /// m: the half-width of what passes the obstacle: the robot's (0.2125 m) or the person's
  /// shoulders behind it (0.25 m), whichever is wider.
  double passer_half_width = 0.25;
  /// m between the obstacle's extent and the passer's side (the person's track must stay
  /// 0.15 m clear; the extent's own uncertainty, ≈ 5 cm, comes on top).
  double clearance = 0.25;
  /// m the passer's side keeps inside the curb's edge and the sidewalk's other edge.
  double edge_margin = 0.1;
  /// The offset is held alongside the obstacle to a pass point: its depth (DEPTH, at least
  /// min_depth: the measured DEPTH is ≈ 0 where the top's far edge is hidden) plus hold_past
  /// (m, the robot's front half) past the AP. The thesis goes from the AP straight to N_VD,
  /// which turns the robot back in alongside the obstacle (its corner then lies in the
  /// collision monitor's stop zone).
  double min_depth = 0.6, hold_past = 0.3;
  /// rad: N_VD lies at least far enough past the pass point to come back to the line at this
  /// approach angle (Eq. 6.4's 2·D₀ + DEPTH can be too short for that); the guide's return
  /// leg steers no steeper than this either (28.6°: a 1.3 m offset past a 1.2 m wide sign is
  /// made up within 4 m).
  double return_angle = 0.5;
  bool IsValid(std::string* error) const;
};

/// The obstacle as measured (base frame at `T_map_base`): the near face D₀ ahead of the axle,
/// DEPTH, the lateral extent [y_right, y_left].
struct ObstacleSighting {
  Pose2 T_map_base;
  double nearest_distance = 0.0, depth = 0.0;
  double y_right = 0.0, y_left = 0.0;
};

/// The route around the robot: the segment it is on (NODE_F → NODE_D), the node after NODE_D
/// and whether NODE_D is a turning node, and the sidewalk across the segment: the curb's edge
/// and the other edge as signed offsets from the segment's line (m, left positive).
struct RouteContext {
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::UnitX();
  std::optional<Eigen::Vector2d> after;  ///< NODE_{D+1}, when there is one
  bool to_is_turning = false;
  double curb_offset = -1.0;  ///< the curb's sidewalk edge (negative: on the right)
  double far_offset = 2.0;    ///< the sidewalk's other edge
};

enum class AvoidSide { kNone, kLeft, kRight };
const char* ToString(AvoidSide side);  ///< "none", "left", "right"

struct AvoidancePlan {
  bool blocked = false;  ///< neither side fits: stop and wait
  AvoidSide side = AvoidSide::kNone;
  Eigen::Vector2d ap1 = Eigen::Vector2d::Zero(), ap2 = Eigen::Vector2d::Zero();  ///< Eq. 6.5
  Eigen::Vector2d virtual_node = Eigen::Vector2d::Zero();  ///< N_VD (Eq. 6.3–6.4, ERRATA 21)
  /// ERRATA 20: N_VD would fall past a turning NODE_D, so the robot aims for NODE_{D+1}.
  bool aims_past_turn = false;
  Eigen::Vector2d pass = Eigen::Vector2d::Zero();    ///< alongside, past the far side
  Eigen::Vector2d aim = Eigen::Vector2d::Zero();     ///< where it goes after the pass point
  Eigen::Vector2d chosen = Eigen::Vector2d::Zero();  ///< the AP of `side`
  double d1 = 0.0, d2 = 0.0;  ///< path lengths through AP₁ and AP₂ (m, Alg. 6.5 Step 5)
  bool ap1_fits = false, ap2_fits = false;
  /// The obstacle's near face corners O_L, O_R (map frame).
  Eigen::Vector2d o_left = Eigen::Vector2d::Zero(), o_right = Eigen::Vector2d::Zero();
  std::string reason;  ///< why a side was refused, or why blocked
};

/// Alg. 6.5 with Alg. 6.3 as ERRATA 20–21 read it.
AvoidancePlan PlanAvoidance(const ObstacleSighting& obstacle, const RouteContext& route,
                            const AvoidanceOptions& options = {});

}  // namespace omniguide::nav
