// The guide cycle's mode step: one small class per mode (follow the curb, blind, turn, avoid,
// wait at a blocked sidewalk; arrived ends the run), each deciding this cycle's command and
// the next mode. ModeMachine holds them, makes the transitions and runs their entry actions,
// as the repeat states of a teach-and-repeat system or a navigation stack's behaviours do.
#pragma once

#include <optional>
#include <vector>

#include "mission/guide_stages.h"

namespace omniguide::mission::guide_stages {

/// What every mode reads and changes for one run.
struct ModeContext {
  const GuideOptions& options;
  const nav::PathMap& map;
  CurbSide curb_side;
  nav::RouteTracker& tracker;
  Estimator& estimator;
  nav::SpeedSync& sync;
  ObstacleStage& obstacles;
  EventStream& events;
  nav::CurbFollowerOptions follower;  ///< steering on curb stretches; set distance per node
};

/// What one cycle hands the mode step.
struct ModeInputs {
  const SensedCycle& sensed;
  const nav::SpeedSyncState& sync;  ///< this cycle's speed sync
  const ObstacleView& view;
  nav::CollisionZone last_zone;  ///< the collision monitor's, at the last gate
};

/// What the mode step decided.
struct ModeOutput {
  robot::VelocityCommand wanted;
  Anchoring anchoring = Anchoring::kNone;
};

/// Curb and blind stretches (Alg. 6.2): node to node, on the curb where the map has one (the
/// taught d_node2line, which also anchors the estimate), and on the drift-compensated
/// estimate where it has none; a turning node ahead starts the turn.
class RouteMode {
 public:
  /// The mode a segment's kind drives in: curb or blind.
  static GuideMode ModeOf(const nav::RouteTracker& tracker);
  ModeOutput Step(ModeContext& c, const ModeInputs& in, GuideMode& mode, nav::SpeedCaps& caps);

 private:
  /// Whether the turn at the end of the segment starts now (and the fix along the route).
  bool StartsTurn(ModeContext& c, const ModeInputs& in);
  ModeOutput FollowCurb(ModeContext& c, const ModeInputs& in);
};

/// A turn in place at a turning node; the person stands meanwhile.
class TurnMode {
 public:
  ModeOutput Step(ModeContext& c, const ModeInputs& in, GuideMode& mode, nav::SpeedCaps& caps);
};

/// Stepping around an obstacle (Alg. 6.5): to the avoidance point, alongside to the pass
/// point, then back to the line through N_VD (or on to the node after a turn).
class AvoidMode {
 public:
  void Enter(ModeContext& c, const nav::AvoidancePlan& plan, const ObstacleView& view);
  ModeOutput Step(ModeContext& c, const ModeInputs& in, GuideMode& mode, nav::SpeedCaps& caps);
  const std::optional<nav::AvoidancePlan>& plan() const { return plan_; }
  /// Each plan carried out, for figures.
  const std::vector<nav::AvoidancePlan>& passed() const { return passed_; }

 private:
  Eigen::Vector2d TargetOf(int leg) const;
  std::optional<nav::AvoidancePlan> plan_;
  int leg_ = 0;  ///< 0: to the avoidance point, 1: alongside to the pass point, 2: to N_VD
  std::vector<nav::AvoidancePlan> passed_;
};

/// A sidewalk blocked all across: stopped, waiting until it has been clear for clear_time, for
/// at most blocked_timeout.
class BlockedMode {
 public:
  void Enter(ModeContext& c, const ObstacleView& view, robot::Time now);
  /// The wait's decision on this cycle's view: stay, go on (clear), pass (an opening), or give
  /// up (returns false, with the reason).
  bool Decide(ModeContext& c, const ObstacleView& view, robot::Time now, GuideMode& mode,
              AvoidMode& avoid, std::string* gave_up);
  ModeOutput Step(ModeContext& c, nav::SpeedCaps& caps);

 private:
  double since_ = 0.0;
  double clear_since_ = -1.0;  ///< s: when the sidewalk was first seen clear (< 0: not)
};

/// The modes and their transitions.
class ModeMachine {
 public:
  explicit ModeMachine(ModeContext& context);
  GuideMode mode() const { return mode_; }
  const std::optional<nav::AvoidancePlan>& avoidance() const { return avoid_.plan(); }
  const std::vector<nav::AvoidancePlan>& passed() const { return avoid_.passed(); }
  /// The obstacle decisions, before the step: an obstacle near enough is passed or waited at.
  /// Returns false when the mission gives up (the reason in `gave_up`).
  bool Decide(const ObstacleView& view, robot::Time now, std::string* gave_up);
  ModeOutput Step(const ModeInputs& in, nav::SpeedCaps& caps);

 private:
  ModeContext& c_;
  GuideMode mode_;
  RouteMode route_;
  TurnMode turn_;
  AvoidMode avoid_;
  BlockedMode blocked_;
};

}  // namespace omniguide::mission::guide_stages
