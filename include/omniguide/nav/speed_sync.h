// Speed synchronisation with the person walking behind (thesis §6.1.1, Algorithm 6.1 as
// ERRATA 15 reads it — its Steps 4–6 repeat Steps 1–3 — and Table 6.1).
//
// Alg. 6.1: each rear sonar (no. 9–14) is "detected" when its echo is in the detectable range;
// d is the average of the detected readings; Table 6.1 maps d's region to a command: near →
// accelerate, middle → the default speed, far → slow down, too far → stop. Made good enough for
// a real person (docs/guide.md says why each piece is there):
// - a reading counts only if its echo lies in the lane behind the robot (the side-looking
//   transducers 9 and 14 otherwise report the curb or a wall), and its gap is measured along
//   the robot's axis from the rear edge;
// - d is the median of the readings of the last `window` seconds, a step or more of the walker:
//   a swinging shank hides the other one and each step moves the nearer leg by half a step;
// - the regions have hysteresis, a confirmation time and a dwell time, so the command does
//   not chatter;
// - the middle region's "default speed" starts at `default_speed` and then adapts to the
//   person (an integral term on the gap): with a fixed default the gap drifts out of the middle
//   for anyone who does not walk at exactly that speed;
// - the speed command is limited in acceleration and jerk;
// - nobody behind for longer than `lost_timeout` stops the robot ("person lost"); it starts
//   again only when the person is back in the middle region.
#pragma once

#include <deque>
#include <optional>
#include <string>

#include "omniguide/robot/interfaces.h"

namespace omniguide::nav {

enum class GapRegion { kNear, kMiddle, kFar, kTooFar };
const char* ToString(GapRegion region);  ///< "near", "middle", "far", "too far"

/// Table 6.1's command for a region.
enum class SyncCommand { kAccelerate, kDefaultSpeed, kSlowDown, kStop };
const char* ToString(SyncCommand command);  ///< "accelerate", "default speed", "slow down", "stop"
SyncCommand CommandFor(GapRegion region);   ///< Table 6.1, row by row

struct SpeedSyncOptions {
  /// The rear transducers that watch the person (reference/pioneer3dx.md numbering).
  int first_transducer = 9, last_transducer = 14;
  /// Alg. 6.1's detectable range (m of sonar range); beyond it a reading is "un-detected".
  double min_range = 0.1, detect_range = 2.5;
  /// m either side of the robot's axis: echoes outside this lane are not the person.
  double lane_half_width = 0.55;
  /// A reading older than this (s) is not used (the rear array fires each sonar every 0.32 s).
  double max_reading_age = 0.5;
  /// s of readings in the median: a step or more of a walker (0.55–0.75 m at 0.8–1.2 m/s).
  double window = 0.8;
  /// Region bounds on d (m from the robot's rear edge to the nearer leg). A walker's legs are
  /// 0.10–0.20 m apart and each step swings the front leg ≈ 0.3 m ahead of the body: "near"
  /// means the front foot is about to reach the robot; a guided person holding a 0.6–0.8 m
  /// handle walks 0.5–1.1 m behind; past 1.6 m they have let go or stopped.
  double near_below = 0.45, far_above = 1.1, too_far_above = 1.6;
  double hysteresis = 0.08;  ///< m past a bound before the region changes
  /// s a new region must hold before the command changes, and s since the last change
  /// (only "too far" acts at once: a stop never waits).
  double confirm = 0.4, dwell = 1.0;
  /// The fast check: when even the nearest echo of the last `fast_window` s (≥ 2 readings)
  /// lies in a farther region than the median's, the farther region applies at once — a
  /// swinging leg only ever brings an echo nearer, so this cannot be the gait. In the far
  /// region a gap growing faster than `growing_rate` (m/s over the fast window) means the
  /// person has stopped or fallen back: "slow down" then goes all the way to a stop.
  double fast_window = 0.35, growing_rate = 0.25;
  /// Speeds (m/s): the middle region's starting default (guided blind walkers 0.8–1.2 m/s),
  /// the range it may adapt over, and the fastest the robot guides at.
  double default_speed = 0.8, min_speed = 0.3, max_speed = 1.2;
  /// Middle region: the gap it steers toward (m), its proportional gain (1/s) and the rate the
  /// default adapts to the person ((m/s)/(m·s)).
  double gap_target = 0.75, gap_gain = 0.8, adapt_rate = 0.15;
  /// Near: how much faster than the default (m/s). Far: the fraction of the default.
  double accelerate_by = 0.25, slow_fraction = 0.6;
  /// Comfort limits on the command the person feels (m/s², m/s³); the drive's own limits cap
  /// them too.
  double max_acceleration = 0.3, max_deceleration = 0.6, max_jerk = 2.0;
  /// s with no reading before the person counts as lost; s back in the middle to resume.
  double lost_timeout = 1.0, resume_after = 0.6;
  bool IsValid(std::string* error) const;
};

struct SpeedSyncState {
  std::optional<double> gap;       ///< d (m), when someone is behind
  std::optional<double> gap_fast;  ///< the nearest echo of the fast window (m)
  double gap_rate = 0.0;           ///< m/s the fast gap grows (+) or shrinks
  int readings = 0;                ///< readings in the window
  GapRegion region = GapRegion::kMiddle;
  SyncCommand command = SyncCommand::kStop;
  bool person_lost = false;     ///< nobody behind for longer than lost_timeout
  bool waiting = true;          ///< stopped until the person is in the middle region
  double target_speed = 0.0;    ///< m/s, what the region asks for
  double speed = 0.0;           ///< m/s, the limited command
  double acceleration = 0.0;    ///< m/s², of the limited command
  double default_speed = 0.0;   ///< m/s, the middle region's (adapted) default
  bool region_changed = false;  ///< this update changed the region
};

class SpeedSync {
 public:
  explicit SpeedSync(
      const SpeedSyncOptions& options,
      const std::array<robot::SonarMount, robot::kSonarCount>& ring = robot::PioneerSonarRing(),
      double rear_offset = robot::kPioneerRearOffset);

  /// One cycle at `now` (s): the latest scan, and dt (s) since the last update. Returns the
  /// speed to drive at (before steering and safety). Starts waiting for the person.
  const SpeedSyncState& Update(const robot::SonarScan& scan, robot::Time now, double dt);
  /// Stops where the route ends (or the safety supervisor stopped the robot): the command
  /// restarts from the speed the robot really has.
  void HoldSpeed(double speed);
  const SpeedSyncState& state() const { return state_; }
  const SpeedSyncOptions& options() const { return options_; }

 private:
  struct Reading {
    robot::Time stamp;
    double gap;
  };
  GapRegion Classify(double gap) const;

  SpeedSyncOptions options_;
  std::array<robot::SonarMount, robot::kSonarCount> ring_;
  double rear_offset_;
  std::deque<Reading> window_;
  std::array<robot::Time, robot::kSonarCount> used_stamp_{};
  std::optional<robot::Time> last_seen_;
  std::deque<std::pair<robot::Time, double>> fast_history_;  // (time, gap_fast)
  robot::Time region_since_ = 0.0, middle_since_ = 0.0, candidate_since_ = 0.0;
  GapRegion candidate_ = GapRegion::kMiddle;
  bool in_middle_ = false;
  SpeedSyncState state_;
};

}  // namespace omniguide::nav
