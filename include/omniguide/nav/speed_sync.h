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
// - instead of averaging one round, d comes from a two-state Kalman filter on (gap, the
//   person's walking speed), fed every reading at its firing time and the robot's own speed:
//   the legs' swing is the readings' noise, a swing or a hidden shank cannot flip the region,
//   and the filter sees the person slow down before the gap has grown much (a robot at
//   0.9 m/s needs 1.5 s to stop at the reference 0.6 m/s²);
// - the middle region's "default speed" is the person's estimated walking speed (the thesis's
//   initial default seeds it whenever the robot starts off), with a pull toward the target gap:
//   a fixed default makes the gap drift out of the middle for anyone who does not walk at it;
// - the regions have hysteresis, a confirmation time and a dwell time, so the command does
//   not chatter;
// - the speed command is limited in acceleration and jerk;
// - nobody in view for longer than `lost_timeout` stops the robot ("person lost"); it starts
//   again only when the person is back within the middle region's far bound.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "omniguide/robot/interfaces.h"

namespace omniguide::nav {

enum class GapRegion { kNear, kMiddle, kFar, kTooFar };
const char* ToString(GapRegion region);  ///< "near", "middle", "far", "too far"

/// Table 6.1's command for a region.
enum class SyncCommand { kAccelerate, kDefaultSpeed, kSlowDown, kStop };
const char* ToString(SyncCommand command);  ///< "accelerate", "default speed", "slow down", "stop"
SyncCommand CommandFor(GapRegion region);   ///< Table 6.1, row by row

struct SpeedSyncOptions {
  /// The rear transducers that watch the person (docs/reference/pioneer3dx.md numbering).
  int first_transducer = 9, last_transducer = 14;
  /// Alg. 6.1's detectable range (m of sonar range); beyond it a reading is "un-detected".
  double min_range = 0.1, detect_range = 2.5;
  /// m either side of the robot's axis: echoes outside this lane are not the person.
  double lane_half_width = 0.55;
  /// A reading older than this (s) is not used (the rear array fires each sonar every 0.32 s).
  double max_reading_age = 0.5;
  /// The filter: 1-σ of one reading about the legs' mean (m; the front foot swings ≈ 0.3 m
  /// ahead of the body and back each step), the person's speed changes (m/s² per √s: a
  /// walker stops from 1 m/s in about a step), and the innovation gate (σ) for readings that
  /// are not the person.
  double reading_sigma = 0.3, person_acceleration_sigma = 1.0, gate_sigmas = 4.0;
  /// m a reading may differ from the track at most (a swing is ≈ 0.3 m), and the readings in
  /// a row that, all refused, start a new track (one more than max_jump nearer counts twice:
  /// the person is the nearest thing behind the robot).
  double max_jump = 0.7;
  int reseed_after = 4;
  /// Region bounds on d (m from the robot's rear edge to the legs: each reading is one shank,
  /// either, so d rides on their mean, about the body's gap less a shank's radius; campus
  /// seed 1: d − body gap −0.06 ± 0.07 m while walking, the nearer shank's truth 0.2 m nearer
  /// on average, swinging). A walker's legs are 0.10–0.20 m apart and each step swings the
  /// front leg ≈ 0.3 m ahead of the body: "near" means the front foot is about to reach the
  /// robot; a guided person holding a 0.6–0.8 m
  /// handle walks 0.5–1.1 m behind; past 1.6 m they have let go or stopped (and the ±170°
  /// transducers, whose beams miss the axis behind the robot, lose them beyond ≈ 2 m).
  double near_below = 0.4, far_above = 1.1, too_far_above = 1.6;
  double hysteresis = 0.08;  ///< m past a bound before the region changes
  /// s the gap must stay out of the present region before the region changes (to the one
  /// it is in then), and s since the last change
  /// ("too far" needs only the confirmation, losing the person acts at once).
  double confirm = 0.4, dwell = 1.0;
  /// Speeds (m/s): the default the robot starts off at (guided blind walkers 0.8–1.2 m/s;
  /// the filter then learns the person's own), and the fastest the robot guides at. A person
  /// estimated slower than `standing_below` is standing, and stays so until estimated faster
  /// than `walking_above` (hysteresis: a person who stops mid-stride stands with the feet
  /// 0.6 m apart, the two straight-back sonars see different feet, and the filter's speed
  /// estimate of someone standing wanders up to ≈ 0.38 m/s; without it the robot, braking,
  /// picked up speed again away from them).
  double default_speed = 0.8, max_speed = 1.2, standing_below = 0.15, walking_above = 0.4;
  /// m/s: the slowest the robot guides at; a slower target is a stand. Nobody walks at a
  /// crawl, and a robot landing on the far region's 0.07-0.1 m/s behind a person who has
  /// stopped (the filter still sees them creep) took 0.8 s more to stand.
  double min_speed = 0.15;
  /// m/s: a person seen closing the gap to a waiting robot at this pace or faster is back
  /// before they reach the middle region (half a slow walker's 0.8 m/s).
  double resume_walking_speed = 0.4;
  /// Middle region: the gap it steers toward (m) and the pull toward it (1/s).
  double gap_target = 0.7, gap_gain = 0.5;
  /// Near: how much faster than the person (m/s). Far: the fraction of the person's speed.
  double accelerate_by = 0.25, slow_fraction = 0.6;
  /// Comfort limits on the command the person feels (m/s², m/s³); the drive's own limits cap
  /// them too.
  double max_acceleration = 0.3, max_deceleration = 0.6, max_jerk = 2.0;
  /// s with no reading before the person is out of view (stop: slow down to a stand), and
  /// before they count as lost; s back within the middle's far bound to resume.
  double view_timeout = 0.6, lost_timeout = 1.0, resume_after = 0.4;
  /// s after starting off in which a person not yet walking does not stop the robot again.
  double start_grace = 2.0;
  /// s a person estimated standing short of the target gap (the middle's pull asks for room)
  /// may stay there before the robot moves off at min_speed to make that room. The pull alone
  /// stays below min_speed, and a person who stopped because the robot did stands at their
  /// comfort gap: without this both waited for ever (the fault campaign's obstacles run with
  /// rear transducer 12 dead, where the sonars saw only the rear foot, 0.4 m behind the front
  /// one). Someone who really stands still loses only the room up to the target gap.
  double make_room_after = 1.0;
  bool IsValid(std::string* error) const;
};

struct SpeedSyncState {
  std::optional<double> gap;  ///< d (m, the filter's gap to the legs), once seen
  double person_speed = 0.0;  ///< m/s, the filter's walking speed of the person
  int readings = 0;           ///< readings used this update
  bool in_view = false;       ///< a reading within view_timeout
  GapRegion region = GapRegion::kMiddle;
  SyncCommand command = SyncCommand::kStop;
  bool person_standing = false;  ///< estimated standing (below standing_below, not yet back
                                 ///< above walking_above)
  bool person_lost = false;      ///< nobody behind for longer than lost_timeout
  bool waiting = true;           ///< stopped until the person is back within the middle
  double target_speed = 0.0;     ///< m/s, what the region asks for
  double speed = 0.0;            ///< m/s, the limited command
  double acceleration = 0.0;     ///< m/s², of the limited command
  bool region_changed = false;   ///< this update changed the region
  bool making_room = false;      ///< moving off at min_speed from a person standing close
};

/// The speed holds one cycle's stages ask for (the route stopping the robot, a cap where it
/// must be able to stop): collected during the cycle and applied once, the lowest winning
/// (SpeedSync::Apply).
class SpeedCaps {
 public:
  /// Holds the command at no more than `speed` (m/s) from here on.
  void Hold(double speed) { lowest_ = lowest_ ? std::min(*lowest_, speed) : speed; }
  std::optional<double> lowest() const { return lowest_; }

 private:
  std::optional<double> lowest_;
};

class SpeedSync {
 public:
  explicit SpeedSync(
      const SpeedSyncOptions& options,
      const std::array<robot::SonarMount, robot::kSonarCount>& ring = robot::PioneerSonarRing(),
      double rear_offset = robot::kPioneerFootprint.rear);

  /// One cycle at `now` (s): the latest scan, dt (s) since the last update and the robot's
  /// measured speed (m/s). Returns the speed to drive at (before steering and safety). Starts
  /// waiting for the person.
  const SpeedSyncState& Update(const robot::SonarScan& scan, robot::Time now, double dt,
                               double robot_speed);
  /// The route stopped the robot (a turn in place, a safety stop): the command restarts from
  /// the speed the robot really has.
  void HoldSpeed(double speed);
  /// The cycle's holds, if any: HoldSpeed(the lowest).
  void Apply(const SpeedCaps& caps) {
    if (caps.lowest()) HoldSpeed(*caps.lowest());
  }
  /// The route lets the robot go again after it stopped it (at `now`, s): a person standing
  /// behind or beside it (they stopped because the robot did) walks off with it at the
  /// default speed for start_grace, while the filter learns their pace.
  void StartOff(robot::Time now);
  const SpeedSyncState& state() const { return state_; }
  const SpeedSyncOptions& options() const { return options_; }

 private:
  // Update's steps (Alg. 6.1 and Table 6.1), in order.
  std::vector<std::pair<robot::Time, double>> ReadingsBehind(const robot::SonarScan& scan,
                                                             robot::Time now);
  void Track(std::vector<std::pair<robot::Time, double>> readings, robot::Time now,
             double robot_speed);
  void UpdatePerson(robot::Time now);
  GapRegion UpdateRegion(robot::Time now, bool getting_going);
  void UpdateWaiting(robot::Time now, double robot_speed, GapRegion before, GapRegion region);
  double TargetSpeed(robot::Time now, double robot_speed, bool getting_going);
  void RampTo(double target, double dt);
  GapRegion Classify(double gap) const;
  void Predict(robot::Time to, double robot_speed);
  void Seed(double gap, double person_speed);
  void Resume(robot::Time now);

  SpeedSyncOptions options_;
  std::array<robot::SonarMount, robot::kSonarCount> ring_;
  double rear_offset_;
  std::array<robot::Time, robot::kSonarCount> used_stamp_{};
  std::optional<robot::Time> last_seen_;
  // The filter: x = (gap, person speed), its covariance, and the time it stands at.
  bool tracking_ = false;
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d P_ = Eigen::Matrix2d::Identity();
  robot::Time filter_time_ = 0.0;
  int rejected_in_row_ = 0;
  robot::Time region_since_ = 0.0, middle_since_ = 0.0;
  // Since when the gap has classified outside the present region (none: it is inside).
  std::optional<robot::Time> away_since_;
  bool in_middle_ = false;
  std::optional<robot::Time> started_off_at_;
  // Since when a standing person has stood short of the target gap (none: they do not).
  std::optional<robot::Time> crowded_since_;
  SpeedSyncState state_;
};

}  // namespace omniguide::nav
