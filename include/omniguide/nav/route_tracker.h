// Following a taught route (thesis §6.2.1, Algorithm 6.2): the robot is on the segment from
// N_i to N_{i+1} of the planned nodes T; it has arrived at N_{i+1} when the projection of
// W = P − N_i onto V = N_{i+1} − N_i is at least |V|. Each segment is a curb stretch (both
// ends recorded while following the curb: they carry d_node2line) or a blind one (recorded
// while the user guided the robot by hand); turning nodes are where the robot turns in place
// to the next segment's direction. nav sees poses and perception results only.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "omniguide/core/pose.h"
#include "omniguide/nav/curb_anchor.h"
#include "omniguide/nav/path_map.h"
#include "omniguide/robot/interfaces.h"

namespace omniguide::nav {

struct RouteTrackerOptions {
  /// Blind stretches: the cross-track error is closed over this distance (m), steering with
  /// this gain (1/s) up to max_angular (rad/s).
  double lookahead = 1.5;
  double heading_gain = 1.5;
  double max_angular = 0.8;
  double max_approach = 0.35;  ///< rad, steepest approach to the segment line
  /// A turning node whose next segment turns by more than this (rad) is turned in place at
  /// turn_rate (rad/s) to within turn_tolerance (rad); a smaller bend is followed.
  double turn_threshold = 0.35;
  double turn_rate = 0.6;
  double turn_tolerance = 0.03;
  /// m before a turning node inside which a frontal "curb ahead" reading at the taught
  /// corner distance starts the turn (and fixes the position along the route).
  double corner_window = 1.5;
  bool IsValid(std::string* error) const;
};

enum class SegmentKind { kCurb, kBlind };
const char* ToString(SegmentKind kind);  ///< "curb", "blind"

class RouteTracker {
 public:
  /// `planned`: the map's T (validated: ≥ 2 nodes, start first, end last).
  RouteTracker(std::vector<PathNode> planned, const RouteTrackerOptions& options);

  /// Alg. 6.2 Steps 2–4 for the estimate P: advances over every node whose projection test
  /// passes (a turning node that needs a turn in place is not passed until the turn is done).
  /// Returns the number of nodes passed this call.
  int Advance(const Pose2& estimate);
  /// The present segment N_i → N_{i+1}; valid while !arrived().
  int segment() const { return segment_; }
  const PathNode& from() const { return nodes_[segment_]; }
  const PathNode& to() const { return nodes_[segment_ + 1]; }
  bool arrived() const { return arrived_; }
  SegmentKind kind() const { return KindOf(segment_); }
  SegmentKind KindOf(int segment) const;
  /// Alg. 6.2 Step 4's L_wv and L_v for the estimate on the present segment (m).
  double Along(const Pose2& estimate) const;
  double length() const;
  /// m the present segment's end still lies ahead (L_v − L_wv).
  double Remaining(const Pose2& estimate) const { return length() - Along(estimate); }
  /// The signed offset (m, left positive) of the estimate from the line the robot keeps to on
  /// the present segment (Reference()).
  double CrossTrack(const Pose2& estimate) const;
  /// Direction of a segment (rad, map frame).
  double Direction(int segment) const;
  /// The guide distance to keep at the estimate, interpolated along a curb segment; after a
  /// turning node, the next node's (see Reference()).
  double SetDistance(const Pose2& estimate) const;
  /// The taught curb line of a curb segment (point on the guide line, direction of travel);
  /// after a turning node, the line of the straight segment beyond (see Reference()).
  CurbLine CurbLineOf(int segment) const;
  /// The segment whose line the robot keeps to on `segment`: itself, or, for a curb segment
  /// leaving a turning node, the straight curb segment that continues it. The teacher's robot
  /// followed the curb round the corner, so the turning node lies on its curve and the chord
  /// from it to the next node cuts inside the taught path (corner world: ≈ 0.1 m, 1.5 m past
  /// the corner), and its d_node2line was measured mid-curve (0.80 m against 1.01 m either
  /// side): the straight segment beyond is the taught line.
  int Reference(int segment) const;
  /// Whether reaching the present segment's end needs a turn in place, and to which heading.
  bool TurnAtEnd() const;
  /// Whether the route turns in place at planned node `node` (its segments' directions differ
  /// by more than turn_threshold); never at the start or the end node.
  bool TurnsAt(int node) const;
  double TurnHeading() const { return Direction(segment_ + 1); }
  /// Marks the turn at the end of the present segment done: passes its end node.
  void FinishTurn();
  /// Steering along the present segment's line (Reference()) from the estimate (blind
  /// stretches, or a curb stretch whose line is not in view or bends at a corner): pure
  /// pursuit toward the line over the lookahead.
  double SteerAlongSegment(const Pose2& estimate) const;
  /// The least distance (m) the body's corners (robot:: Pioneer footprint) come to the curb
  /// of this segment and the next (their taught curb lines, meeting at an outer or an inner
  /// corner) while turning in place from the estimate to TurnHeading(); +∞ where neither is
  /// a curb segment, or an inner corner has only one.
  double TurnSweepClearance(const Pose2& estimate) const;
  /// In-place turn command toward TurnHeading().
  robot::VelocityCommand TurnCommand(double heading) const;
  bool TurnDone(double heading) const;
  /// Whether the estimate lies within `radius` (m) of a corner: a turning node, or a node the
  /// route turns in place at. A taught corner is often several nodes where the route bends
  /// (an inserted node turned by a fraction of the corner before the turning node), so every
  /// one of them counts.
  bool NearCorner(const Pose2& estimate, double radius) const;
  /// Whether the present segment leaves a turning node less than `zone` (m) behind the
  /// estimate, or comes to one less than `zone` ahead: there the lateral view sees the curb
  /// bend.
  bool InCornerZone(const Pose2& estimate, double zone) const;
  const std::vector<PathNode>& nodes() const { return nodes_; }
  const RouteTrackerOptions& options() const { return options_; }

 private:
  std::vector<PathNode> nodes_;
  RouteTrackerOptions options_;
  std::vector<Eigen::Vector2d> corners_;  ///< map frame, see NearCorner()
  int segment_ = 0;
  bool arrived_ = false;
};

}  // namespace omniguide::nav
