// The guide cycle's stages (GuideMission::Run is the loop over them): sense → person (speed
// sync, Alg. 6.1) → estimate (dead reckoning; the curb anchor once a cycle) → obstacles
// (§6.2.2–6.2.4: detector, memory, overhead detector, merge, avoidance plan) → mode step (one
// class per mode, guide_modes.h) → approach caps → gate (safety supervisor and collision
// monitor). Each stage reads what the ones before it produced this cycle and emits what it did
// as GuidanceEvents; the speed holds they ask for are collected in one SpeedCaps and applied
// to SpeedSync once, at the end of the cycle.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "omniguide/mission/dead_reckoning.h"
#include "omniguide/mission/guidance_event.h"
#include "omniguide/mission/guide.h"
#include "omniguide/mission/perception_step.h"

namespace omniguide::mission::guide_stages {

/// The mission's event stream: every stage emits into it; the cycle's record and the result
/// read from it.
class EventStream {
 public:
  explicit EventStream(robot::Clock& clock) : clock_(clock) {}
  /// Appends an event at the clock's time; the reference is valid until the next Emit.
  GuidanceEvent& Emit(GuidanceEventKind kind, std::string text = {});
  /// The events emitted since the last call (a cycle's, and those between it and the last).
  std::vector<GuidanceEvent> TakeNew();
  const std::vector<GuidanceEvent>& all() const { return events_; }

 private:
  robot::Clock& clock_;
  std::vector<GuidanceEvent> events_;
  std::size_t delivered_ = 0;
};

/// How this cycle's guide line corrects the estimate.
enum class Anchoring {
  kNone,        ///< not at all (the cycle ended in a turn or the arrival)
  kDeadReckon,  ///< the anchor's uncertainty grows with the motion; the line is not used
  kFollowCurb,  ///< the robot follows the taught curb: the line corrects the estimate
};

/// The estimate stage: T_map_base by the odometer model (DeadReckoner), anchored on the taught
/// curb line of the segment being driven. Anchor() is the one place the curb anchor runs.
class Estimator {
 public:
  /// The map frame is the taught start: the robot believes it stands on the start node.
  Estimator(const calib::OdometerDriftModel& odometer, const GuideOptions& options,
            CurbSide curb_side, const nav::RouteTracker& tracker, const Pose2& start);

  /// The first reading: sets the odometry reference.
  void Start(const robot::Odometry& odometry) { (void)reckoner_.Correct(odometry); }
  /// This cycle's odometry, with the model's drift (a cycle without usable odometry keeps
  /// the last estimate).
  void Correct(const SensedCycle& sensed);
  const Pose2& T_map_base() const { return reckoner_.estimate(); }

  /// The anchor takes the present curb segment's taught line with this 1-σ (m, rad); nothing
  /// on a blind segment or after the arrival.
  void AnchorToSegment(double offset_sigma, double heading_sigma);
  /// AnchorToSegment with the reacquire sigmas: the curb comes back into view.
  void Reacquire();
  /// Reacquire once this cycle's anchoring is done (a turn or an avoidance just ended).
  void ReacquireAfterAnchoring() { reacquire_after_ = true; }
  /// A node passed onto a new curb segment: the anchored line switches to it, else reacquire.
  void NextCurbSegment(bool previous_was_curb);
  /// Moves the estimate (a fix along the route: the taught corner seen ahead).
  void Fix(const Pose2& estimate) { reckoner_.SetEstimate(estimate); }
  /// The cycle's anchoring, after the mode step. Returns whether the taught curb corrected the
  /// estimate (the anchor holds a line while the robot follows the curb).
  bool Anchor(const SensedCycle& sensed, Anchoring how);

 private:
  const GuideOptions& options_;
  const nav::RouteTracker& tracker_;
  DeadReckoner reckoner_;
  bool reacquire_after_ = false;
};

/// The person stage: speed synchronisation on the rear sonars (Alg. 6.1) and the events of
/// the person lost, too far, back, or standing close.
class PersonStage {
 public:
  PersonStage(const nav::SpeedSyncOptions& options, nav::SpeedSync& sync)
      : options_(options), sync_(sync) {}
  /// `dt` s since the last cycle. While the robot turns in place the person stands and the rear
  /// array sweeps round them: the sync holds (it restarts after the turn, StartOff).
  nav::SpeedSyncState Update(const SensedCycle& sensed, const robot::SonarScan& scan, double dt,
                             GuideMode mode, EventStream& events);

 private:
  const nav::SpeedSyncOptions& options_;
  nav::SpeedSync& sync_;
  bool lost_logged_ = false, waiting_logged_ = false, making_room_logged_ = false;
};

/// What the obstacle stage found this cycle.
struct ObstacleView {
  bool checked = false;  ///< the frontal detection ran on this cycle's frame
  std::vector<vision::DetectedObstacle> obstacles;  ///< base frame
  std::vector<vision::OverheadObstacle> overhead;   ///< known overhead obstacles, base frame
  /// The nearest blocking obstacle within avoid_distance (with what overlaps it merged in),
  /// and the plan around it (Alg. 6.5).
  std::optional<nav::AvoidancePlan> plan;
  vision::ObstacleMeasurement nearest;
  bool nearest_overhead = false;  ///< seen overhead only (no foot in stereo)
  /// m ahead of the axle: the nearest blocking obstacle however far (the approach speed).
  std::optional<double> blocking_ahead;
};

/// The obstacle stage: the frontal detector (§6.2.2) in curb, blind and blocked cycles away
/// from corners, the memory of earlier feet, the overhead detector on every driven frame, the
/// merge into one barrier, and the avoidance plan.
class ObstacleStage {
 public:
  /// The scans are fixed by the camera, the paving's colours by the start's calibration.
  static Expected<ObstacleStage> Create(const optics::TwoMirrorCamera& camera_model,
                                        const GuideOptions& options,
                                        const vision::CurbColours& colours, const nav::PathMap& map,
                                        CurbSide curb_side);
  ObstacleView Look(const SensedCycle& sensed, const Pose2& estimate, GuideMode mode,
                    const nav::RouteTracker& tracker, EventStream& events);
  /// Leaving a blocked wait: the overhead views (not its points) showed what blocked the
  /// sidewalk, and a sign behind it would be matched against them.
  void ForgetOverheadViews() { overhead_.ForgetViews(); }
  /// Marks the pixels the detectors read (fixed by the camera and options).
  void MarkReads(cv::Mat& reads) const {
    detector_.MarkReads(reads);
    overhead_.MarkReads(reads);
  }

 private:
  ObstacleStage(const GuideOptions& options, vision::ObstacleDetector detector,
                vision::PavingColours paving, vision::ObstacleMemory memory,
                vision::OverheadDetector overhead, const nav::PathMap& map, CurbSide curb_side);
  void Detect(const SensedCycle& sensed, const Pose2& estimate, GuideMode mode,
              const nav::RouteTracker& tracker, EventStream& events, ObstacleView& view);
  void PlanAround(const Pose2& estimate, double set_distance, const nav::RouteTracker& tracker,
                  ObstacleView& view) const;

  const GuideOptions& options_;
  vision::ObstacleDetector detector_;
  vision::PavingColours paving_;
  vision::ObstacleMemory memory_;
  vision::OverheadDetector overhead_;
  const nav::PathMap& map_;
  CurbSide curb_side_;
};

/// What the gate let through this cycle.
struct GateOutcome {
  robot::VelocityCommand sent;
  nav::CollisionZone zone = nav::CollisionZone::kClear;
  double nearest_ahead = 0.0;  ///< m from the front edge (∞: nothing)
  std::string stop_reason;     ///< the supervisor's, when it stopped the robot
  /// Why the mission gives up: held by the collision monitor for too long (empty: it goes on).
  std::string gave_up;
};

/// The gate stage: the safety supervisor, then the collision monitor (Nav2's collision
/// monitor is the model), which overrides every other command; between cycles the monitor runs
/// on each front firing and can only stop the robot.
class GateStage {
 public:
  GateStage(const GuideOptions& options, const robot::DriveLimits& limits, robot::Clock& clock,
            nav::SpeedSync& sync, EventStream& events);
  /// `start` (s): before the rear array's first round, the start counts as its last reading.
  GateOutcome Gate(const robot::VelocityCommand& wanted, const SensedCycle& sensed,
                   const robot::SonarScan& scan, double sync_speed, robot::Time start,
                   nav::SpeedCaps& caps);
  /// Lets one cycle period pass in monitor-period steps, the monitor gating `sent` (the
  /// cycle's command, replaced by the monitor's stop when it stops the robot) on each.
  void BetweenCycles(const std::function<void(double)>& advance, robot::DriveBase& drive,
                     robot::SonarRing& sonar, robot::VelocityCommand& sent);
  /// The monitor's zone at its last gate.
  nav::CollisionZone last_zone() const { return last_zone_; }

 private:
  nav::CollisionVerdict Monitor(const robot::VelocityCommand& wanted, const robot::SonarScan& scan,
                                double speed);

  const GuideOptions& options_;
  robot::Clock& clock_;
  nav::SpeedSync& sync_;
  EventStream& events_;
  const nav::SafetySupervisor supervisor_;
  nav::CollisionMonitor monitor_;
  nav::CollisionZone last_zone_ = nav::CollisionZone::kClear;
  std::string last_stop_;
  double monitor_stop_since_ = -1.0;  ///< s: since when the monitor holds the robot (< 0: not)
};

/// Where the robot must stand or stop ahead, it comes in at a speed it can stop from: the end
/// of a segment it turns at or the route's end, and a blocking obstacle before the stereo's
/// ground band. Steering fades out with speed (a waiting robot does not swing round).
void CapApproach(const GuideOptions& options, const nav::RouteTracker& tracker,
                 const Pose2& estimate, const ObstacleView& view, robot::VelocityCommand& wanted,
                 nav::SpeedCaps& caps);

}  // namespace omniguide::mission::guide_stages
