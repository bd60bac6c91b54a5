// The guide phase (thesis Ch. 6): a person walks behind the robot along a taught route. One
// cycle (every cycle_period) runs named stages: sense (odometry, frame, guide line) → person
// (speed sync from rear sonars 9–14, Alg. 6.1, Table 6.1) → estimate (the odometer model,
// Table 4.1, anchored on the taught curb) → obstacles (§6.2.2–6.2.4) → the mode step (curb
// following at each node's taught d_node2line, blind stretches on the corrected estimate,
// turns in place at turning nodes, stepping around an obstacle or waiting at a blocked
// sidewalk; Alg. 6.2–6.5) → gate (safety supervisor and collision monitor) → drive. What the
// mission does is a stream of GuidanceEvents (guidance_event.h).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "omniguide/calib/odometer_model.h"
#include "omniguide/core/expected.h"
#include "omniguide/mission/guidance_event.h"
#include "omniguide/nav/avoidance.h"
#include "omniguide/nav/collision_monitor.h"
#include "omniguide/nav/curb_anchor.h"
#include "omniguide/nav/path_map.h"
#include "omniguide/nav/route_tracker.h"
#include "omniguide/nav/speed_sync.h"
#include "omniguide/nav/teach_control.h"
#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/robot/interfaces.h"
#include "omniguide/vision/obstacle_detection.h"
#include "omniguide/vision/overhead_detection.h"
#include "omniguide/vision/perception.h"

namespace omniguide::mission {

/// When the cycle runs and how long the mission may take.
struct GuideTimingOptions {
  double cycle_period = 0.2;  ///< s (5 Hz, as teach), in (0, 1]
  /// s: the collision monitor also runs between cycles, on every front-array firing (40 ms on a
  /// Pioneer 3-DX), as Nav2's runs on every sensor message; in (0, cycle_period].
  double monitor_period = 0.04;
  double max_time = 900.0;  ///< s: give up (not completed) after this long; > 0
  bool IsValid(std::string* error) const;
};

/// The start: perception calibrated where the robot was put down by hand near the taught start.
struct GuideStartOptions {
  bool calibrate_exposure = true;  ///< run Alg. 5.1's exposure search at the start
  /// Captures tried for each frame the start needs (the calibration's, the exposure grabs)
  /// before the mission gives up: a camera that loses a frame now and then must not fail the
  /// start. ≥ 1.
  int frame_attempts = 10;
  /// 1-σ of the start pose against the taught one (m, rad; > 0): a user puts the robot down
  /// within about 0.2 m and 5°.
  double offset_sigma = 0.15, heading_sigma = 0.09;
  bool IsValid(std::string* error) const;
};

/// The estimate between curb readings.
struct GuideEstimateOptions {
  double straight_threshold = 0.02;  ///< rad/s, as TeachOptions; > 0
  /// 1-σ (m, rad; > 0) assumed when the curb comes back into view after a turn, a blind
  /// stretch or an avoidance.
  double reacquire_offset_sigma = 0.1, reacquire_heading_sigma = 0.05;
  bool IsValid(std::string* error) const;
};

/// Obstacles on the route (§6.2.2–6.2.4): detected in every curb or blind cycle's frame; one
/// that blocks the corridor within avoid_distance (Alg. 6.4 Step 5's "near enough") is stepped
/// around (Alg. 6.5) at no more than speed; a blocked sidewalk is waited at until it has been
/// clear for clear_time, for at most blocked_timeout.
struct GuidePassingOptions {
  bool enabled = true;
  double sidewalk_width = 3.0;  ///< m, in [2, 6]: the map does not learn it
  double avoid_distance = 2.2;  ///< m, > 0
  /// m (≥ 0): obstacles whose near faces lie within this of the nearest one's far face are
  /// passed as one (the avoiding robot and person are 0.5 m wide: no squeezing between them).
  double merge_gap = 0.5;
  double speed = 0.5;                               ///< m/s, > 0
  double clear_time = 1.0, blocked_timeout = 60.0;  ///< s, > 0
  /// m (> 0) within which an avoidance point or the virtual node counts as reached.
  double reach_radius = 0.25;
  /// The last avoidance leg, back to the line: pure pursuit `return_lookahead` (m, > 0) ahead
  /// along the segment, done within return_settled (m, > 0) of the line (or return_lookahead
  /// past N_VD), when the curb follower takes over.
  double return_lookahead = 1.0, return_settled = 0.03;
  bool IsValid(std::string* error) const;
};

/// Coming to where the robot must stand, and the corners.
struct GuideApproachOptions {
  /// m/s (> 0): below this speed steering is scaled down (a robot waiting for its person does
  /// not turn on the spot to chase the line).
  double steer_full_speed = 0.2;
  /// Coming to a turning node or the end: the speed it can stop from at this deceleration
  /// (m/s², > 0; gentler than the drive's 0.6), never below the creep speed (m/s, > 0) so it
  /// gets there. Coming to a blocking obstacle: the speed it can stop from, at this
  /// deceleration, before the obstacle is nearer than the stereo's ground band
  /// (obstacles.near).
  double arrival_deceleration = 0.4, arrival_creep_speed = 0.08;
  /// m (≥ 0) either side of a turning node where the taught segment steers instead of the curb
  /// (the lateral window reaches ≈ 1.5 m along the curb and sees it bend there).
  double corner_zone = 1.5;
  /// m (≥ 0): within the corner window a turn starts early where the body, turning in place
  /// from here, would come nearer the taught curb lines than this (0.3 m of clearance plus the
  /// map's ≈ 0.1 m error along the route at a corner).
  double turn_clearance = 0.4;
  /// m (≥ 0): a turn also starts this near the turning node when the collision monitor holds
  /// the robot there (the next stretch's curb ahead).
  double held_turn_reach = 0.3;
  bool IsValid(std::string* error) const;
};

struct GuideOptions {
  vision::PerceptionOptions perception;
  nav::CurbFollowerOptions follower;  ///< steering on curb stretches; set distance per node
  nav::SpeedSyncOptions sync;
  nav::RouteTrackerOptions route;
  nav::SafetyOptions safety;
  nav::CurbAnchorOptions anchor;
  nav::CollisionMonitorOptions collision;
  vision::ObstacleDetectionOptions obstacles;
  /// Feet of earlier frames that an obstacle hides now widen its extent (a turned box's back
  /// corner, seen from farther out).
  vision::ObstacleMemoryOptions obstacle_memory;
  /// Overhanging things (a sign below the person's height) by motion stereo on Mirror 1 in
  /// every frame the robot drives; they are stepped around as the obstacles above are.
  vision::OverheadDetectionOptions overhead;
  nav::AvoidanceOptions avoidance;
  GuideTimingOptions timing;
  GuideStartOptions start;
  GuideEstimateOptions estimate;
  GuidePassingOptions passing;
  GuideApproachOptions approach;
  /// Every field of every part.
  bool IsValid(std::string* error) const;
};

enum class GuideMode { kCurb, kBlind, kTurning, kAvoiding, kBlocked, kArrived };
/// "curb", "blind", "turning", "avoiding", "blocked", "arrived"
const char* ToString(GuideMode mode);

/// One cycle, for logs, figures and ground-truth checks in simulation.
struct GuideCycle {
  robot::Time time = 0.0;
  GuideMode mode = GuideMode::kCurb;
  robot::Odometry odometry;
  Pose2 T_map_base;       ///< the estimate: odometer model + taught-curb anchor
  bool anchored = false;  ///< the taught curb corrected the estimate this cycle
  nav::GuideObservation guide;
  int segment = 0;  ///< the route segment N_i → N_{i+1}
  nav::SpeedSyncState sync;
  robot::VelocityCommand sent;
  std::string stop_reason;  ///< the supervisor's, when it stopped the robot
  nav::CollisionZone collision = nav::CollisionZone::kClear;  ///< the monitor's zone
  /// The obstacles seen this cycle (base frame) and the avoidance under way, if any.
  std::vector<vision::DetectedObstacle> obstacles;
  bool obstacles_checked = false;  ///< the frontal detection ran on this cycle's frame
  std::vector<vision::OverheadObstacle> overhead;  ///< known overhead obstacles, base frame
  std::optional<nav::AvoidancePlan> avoidance;
  double nearest_ahead = 0.0;  ///< m from the front edge to the nearest thing ahead (∞: none)
  /// What the mission did since the last cycle's record: this cycle's events, and those of the
  /// collision monitor between the two.
  std::vector<GuidanceEvent> events;
};

struct GuideResult {
  bool completed = false;             ///< arrived at the end node
  std::string reason;                 ///< why not
  std::vector<GuidanceEvent> events;  ///< everything the mission did, in order
  std::vector<std::string> log;       ///< LogLines(events)
  int cycles = 0;
  double sim_time = 0.0;
  double distance = 0.0;
  Pose2 T_map_base_end;  ///< the estimate at the end
  // Counts of the events' kinds.
  int person_lost_events = 0;  ///< kPersonLost
  int region_changes = 0;      ///< kRegionChanged
  int safety_stops = 0;        ///< kSafetyStop
  int obstacle_stops = 0;      ///< kObstacleStop: times the collision monitor stopped the robot
  int obstacles_seen = 0;      ///< kObstacleSeen: blocking obstacles within avoid_distance
  int obstacles_avoided = 0;   ///< kObstaclePassed: stepped around and passed
  int blocked_waits = 0;       ///< kBlocked: times the sidewalk was blocked and the robot waited
  std::vector<nav::AvoidancePlan> avoidances;  ///< each plan carried out, for figures
};

class GuideMission {
 public:
  /// `map` must hold planned nodes (T).
  GuideMission(robot::OmniCamera& camera, robot::DriveBase& drive, robot::SonarRing& sonar,
               robot::Clock& clock, const optics::TwoMirrorCamera& camera_model,
               const calib::OdometerDriftModel& odometer, const nav::PathMap& map,
               const GuideOptions& options);
  // The cycle runs at cycle_period; between cycles the collision monitor runs every
  // monitor_period on the newest sonar readings and can only stop the robot.

  /// Calibrates perception at the start (the robot the start node's guide distance from the
  /// curb), then runs cycles until the end node or max_time. `advance(dt)` lets dt pass.
  Expected<GuideResult> Run(const std::function<void(double)>& advance,
                            const std::function<void(const GuideCycle&)>& observer = {});

 private:
  robot::OmniCamera& camera_;
  robot::DriveBase& drive_;
  robot::SonarRing& sonar_;
  robot::Clock& clock_;
  const optics::TwoMirrorCamera& camera_model_;
  calib::OdometerDriftModel odometer_;
  nav::PathMap map_;
  GuideOptions options_;
};

}  // namespace omniguide::mission
