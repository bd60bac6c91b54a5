// The teach phase's decisions (thesis §5.3.6, Alg. 5.5 Steps 10–11, Tables 5.1–5.2): follow
// the curb's guide line at a set distance with the heading parallel to it, slow down in the
// damage zones (Fig. 5.11), turn at corners; or, once the user's hand has taken over, drive
// blind on their commands. Every command passes the SafetySupervisor. nav sees perception
// results only (docs/design.md), never images.
#pragma once

#include <optional>
#include <string>

#include "omniguide/core/curb_side.h"
#include "omniguide/core/pose.h"
#include "omniguide/robot/interfaces.h"

namespace omniguide::nav {

/// What perception said about the guide line this cycle (base frame).
struct GuideObservation {
  bool found = false;
  double gamma = 0.0;           ///< rad, the line's direction relative to the heading (Eq. 5.11)
  double distance = 0.0;        ///< m from the axle centre (Eq. 5.12)
  bool ahead = false;           ///< the frontal window sees a curb across the path
  double ahead_distance = 0.0;  ///< m along the heading to it
};

struct CurbFollowerOptions {
  CurbSide curb_side = CurbSide::kRight;
  double set_distance = 1.0;   ///< m from the axle centre to the guide line
  double cruise_speed = 0.45;  ///< m/s
  /// Fig. 5.11's damage zones: closer to the curb than set − near, or farther than set + far.
  double damage_near = 0.2, damage_far = 0.3;  ///< m
  double damage_speed = 0.2;                   ///< m/s inside them
  double lookahead = 1.5;          ///< m: the lateral error is closed over this distance
  double max_approach = 0.35;      ///< rad: steepest approach to the set distance
  double heading_gain = 1.5;       ///< 1/s
  double max_angular = 0.8;        ///< rad/s
  double corner_margin = 0.3;      ///< m: turn when the curb ahead is within set + this
  double corner_turn_rate = 0.6;   ///< rad/s, turning in place at a corner
  double corner_tolerance = 0.05;  ///< rad: the turn is done within this of its target
  bool IsValid(std::string* error) const;
};

enum class FollowerState { kFollowing, kTurningCorner, kLost };
const char* ToString(FollowerState state);  ///< "following", "turning", "lost"

struct FollowerDecision {
  robot::VelocityCommand command;
  FollowerState state = FollowerState::kFollowing;
  bool in_damage_zone = false;
  bool turning_point = false;  ///< this cycle began a corner turn (record a turning node)
};

/// Alg. 5.5's control: an outer corner (the curb across the path ahead) is turned in place
/// by 90° away from the curb; a lost line stops the robot (the user takes over by hand).
class CurbFollower {
 public:
  explicit CurbFollower(const CurbFollowerOptions& options) : options_(options) {}
  /// `heading` is the odometer's (rad), used only to complete a corner turn.
  FollowerDecision Update(const GuideObservation& observation, double heading);
  void Reset() { turning_ = false; }
  const CurbFollowerOptions& options() const { return options_; }

 private:
  CurbFollowerOptions options_;
  bool turning_ = false;
  double turn_target_ = 0.0;
};

/// Table 5.1's commands as blind navigation acts on them.
enum class BlindCommand { kStop, kForward, kTurnLeft, kTurnRight };

struct BlindNavigatorOptions {
  double forward_speed = 0.35;             ///< m/s
  double turn_angle = 1.5707963267948966;  ///< rad per LEFT / RIGHT command (a corner)
  double turn_rate = 0.6;                  ///< rad/s
  double heading_gain = 1.5;               ///< 1/s, holding the line while going forward
  double tolerance = 0.03;                 ///< rad
  /// m over which a sideways offset from the line is closed, and the steepest approach (rad).
  double lookahead = 1.5, max_approach = 0.35;
  bool IsValid(std::string* error) const;
};

/// Drives on the user's commands: stop, go forward along a line, turn in place by a set angle
/// (then stop and wait). It steers on the dead-reckoned estimate (odometry corrected by the
/// odometer model, Table 4.1), not the raw odometer: the model's predicted drift is in the
/// estimate, so holding the estimate on the line holds the robot on it — holding the odometer's
/// heading lets it veer left as Table 4.1 measured (0.43 m over 10 m).
class BlindNavigator {
 public:
  explicit BlindNavigator(const BlindNavigatorOptions& options) : options_(options) {}
  /// `estimate`: T_map_base. Forward holds the line through it along `direction` (rad, map
  /// frame; the curb just followed, where known) or else along its heading.
  void Apply(BlindCommand command, const Pose2& estimate,
             std::optional<double> direction = std::nullopt);
  robot::VelocityCommand Update(const Pose2& estimate);
  bool turning() const { return mode_ == Mode::kTurning; }
  bool moving() const { return mode_ != Mode::kStopped; }

 private:
  enum class Mode { kStopped, kForward, kTurning };
  BlindNavigatorOptions options_;
  Mode mode_ = Mode::kStopped;
  double target_heading_ = 0.0;
  Eigen::Vector2d line_point_ = Eigen::Vector2d::Zero();
};

struct SafetyOptions {
  double max_frame_age = 0.5;     ///< s: an older frame stops the robot
  double max_odometry_age = 0.5;  ///< s
  /// s: a newest sonar reading older than this stops the robot (0: not checked). The rear
  /// array fires each transducer every 0.32 s, so 1 s is three missed rounds.
  double max_sonar_age = 0.0;
  bool IsValid(std::string* error) const;
};

/// Gates every command: a stale or missing frame, stale odometry or a non-finite reading give
/// a stop with the reason.
class SafetySupervisor {
 public:
  explicit SafetySupervisor(const SafetyOptions& options) : options_(options) {}
  struct Verdict {
    robot::VelocityCommand command;
    bool stopped = false;
    std::string reason;  ///< why it stopped (empty if it let the command through)
  };
  /// `sonar_stamp`: the newest sonar reading's firing time, where sonar matters (guide).
  Verdict Gate(const robot::VelocityCommand& wanted, robot::Time now,
               std::optional<robot::Time> frame_stamp, const robot::Odometry& odometry,
               std::optional<robot::Time> sonar_stamp = std::nullopt) const;

 private:
  SafetyOptions options_;
};

}  // namespace omniguide::nav
