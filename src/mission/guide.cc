#include "omniguide/mission/guide.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "mission/guide_modes.h"
#include "mission/guide_stages.h"
#include "omniguide/mission/perception_step.h"
#include "omniguide/vision/pixel_reads.h"

namespace omniguide::mission {

const char* ToString(GuideMode mode) {
  switch (mode) {
    case GuideMode::kCurb:
      return "curb";
    case GuideMode::kBlind:
      return "blind";
    case GuideMode::kTurning:
      return "turning";
    case GuideMode::kAvoiding:
      return "avoiding";
    case GuideMode::kBlocked:
      return "blocked";
    case GuideMode::kArrived:
      return "arrived";
  }
  return "?";
}

namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = "guide: " + message;
  return false;
}

}  // namespace

bool GuideTimingOptions::IsValid(std::string* error) const {
  if (!(cycle_period > 0.0 && cycle_period <= 1.0)) {
    return Fail(error, "cycle_period must be in (0, 1] s");
  }
  if (!(monitor_period > 0.0 && monitor_period <= cycle_period)) {
    return Fail(error, "monitor_period must be in (0, cycle_period] s");
  }
  if (!(max_time > 0.0)) return Fail(error, "max_time must be > 0 s");
  return true;
}

bool GuideStartOptions::IsValid(std::string* error) const {
  if (frame_attempts < 1) return Fail(error, "start frame_attempts must be >= 1");
  if (!(offset_sigma > 0.0 && heading_sigma > 0.0)) {
    return Fail(error, "start offset_sigma and heading_sigma must be > 0");
  }
  return true;
}

bool GuideEstimateOptions::IsValid(std::string* error) const {
  if (!(straight_threshold > 0.0)) return Fail(error, "straight_threshold must be > 0 rad/s");
  if (!(reacquire_offset_sigma > 0.0 && reacquire_heading_sigma > 0.0)) {
    return Fail(error, "reacquire_offset_sigma and reacquire_heading_sigma must be > 0");
  }
  return true;
}

bool GuidePassingOptions::IsValid(std::string* error) const {
  if (!(sidewalk_width >= 2.0 && sidewalk_width <= 6.0)) {
    return Fail(error, "sidewalk_width must be 2-6 m");
  }
  if (!(avoid_distance > 0.0 && speed > 0.0 && reach_radius > 0.0 && return_lookahead > 0.0 &&
        return_settled > 0.0)) {
    return Fail(error,
                "avoid_distance, speed, reach_radius, return_lookahead and return_settled "
                "must be > 0");
  }
  if (!(merge_gap >= 0.0)) return Fail(error, "merge_gap must be >= 0 m");
  if (!(clear_time > 0.0 && blocked_timeout > 0.0)) {
    return Fail(error, "clear_time and blocked_timeout must be > 0 s");
  }
  return true;
}

bool GuideApproachOptions::IsValid(std::string* error) const {
  if (!(steer_full_speed > 0.0 && arrival_deceleration > 0.0 && arrival_creep_speed > 0.0)) {
    return Fail(error,
                "steer_full_speed, arrival_deceleration and arrival_creep_speed must be > 0");
  }
  if (!(corner_zone >= 0.0 && turn_clearance >= 0.0 && held_turn_reach >= 0.0)) {
    return Fail(error, "corner_zone, turn_clearance and held_turn_reach must be >= 0 m");
  }
  return true;
}

bool GuideOptions::IsValid(std::string* error) const {
  return perception.IsValid(error) && follower.IsValid(error) && sync.IsValid(error) &&
         route.IsValid(error) && safety.IsValid(error) && anchor.IsValid(error) &&
         collision.IsValid(error) && obstacles.IsValid(error) && obstacle_memory.IsValid(error) &&
         overhead.IsValid(error) && avoidance.IsValid(error) && timing.IsValid(error) &&
         start.IsValid(error) && estimate.IsValid(error) && passing.IsValid(error) &&
         approach.IsValid(error);
}

GuideMission::GuideMission(robot::OmniCamera& camera, robot::DriveBase& drive,
                           robot::SonarRing& sonar, robot::Clock& clock,
                           const optics::TwoMirrorCamera& camera_model,
                           const calib::OdometerDriftModel& odometer, const nav::PathMap& map,
                           const GuideOptions& options)
    : camera_(camera),
      drive_(drive),
      sonar_(sonar),
      clock_(clock),
      camera_model_(camera_model),
      odometer_(odometer),
      map_(map),
      options_(options) {}

namespace {

using guide_stages::EventStream;

// Calibration at the start, as in teach (§5.3.2–5.3.3): the robot stands beside the curb, put
// down by hand near the taught start. Where the curb is not at the taught distance, its colour
// is looked for nearer and farther, in steps (up to the start uncertainty's 3 σ). A
// calibration counts when it then finds the guide line in the frame it was made on (a band
// trained off the curb finds none).
Expected<vision::TeachPerception> CalibrateAtStart(robot::OmniCamera& camera,
                                                   const optics::TwoMirrorCamera& camera_model,
                                                   const GuideOptions& options,
                                                   double start_curb_distance, CurbSide curb_side,
                                                   EventStream& events) {
  Expected<robot::OmniFrame> first = CaptureWithRetries(camera, options.start.frame_attempts);
  if (!first) return Error::Runtime("no camera frame at the start: " + first.error().message);
  const std::function<Expected<cv::Mat>(double)> grab =
      ExposureGrabber(camera, options.start.calibrate_exposure, options.start.frame_attempts);
  vision::PerceptionOptions perception_options = options.perception;
  perception_options.guide_line.curb_side = curb_side;
  const auto sees_the_curb = [&](const vision::TeachPerception& p) {
    Expected<robot::OmniFrame> now = CaptureWithRetries(camera, options.start.frame_attempts);
    return now && p.Perceive(now->image, now->exposure, false).guide_line.found;
  };
  Error first_error = Error::Runtime("no calibration tried");
  for (int k = 0; k <= 6; ++k) {
    const double offset = (k % 2 ? 1.0 : -1.0) * ((k + 1) / 2) * 0.5 * options.start.offset_sigma;
    if (start_curb_distance + offset <= 0.3) continue;
    Expected<vision::TeachPerception> attempt = vision::TeachPerception::Calibrate(
        first->image, camera_model, start_curb_distance + offset, perception_options, grab);
    if (!attempt) {
      if (k == 0) first_error = attempt.error();
      continue;
    }
    if (!sees_the_curb(*attempt)) continue;
    if (k > 0) {
      events.Emit(
          GuidanceEventKind::kNote,
          fmt::format("calibrated with the curb {:+.2f} m off the taught distance", offset));
    }
    return attempt;
  }
  return Error::Runtime(
      "no guide line at the start pose (the curb's colour was not found "
      "within ±0.45 m of the taught distance): " +
      first_error.message);
}

// The counts and the log of a run, from its events.
void Tally(std::vector<GuidanceEvent> events, GuideResult& result) {
  result.log = LogLines(events);
  result.person_lost_events = CountEvents(events, GuidanceEventKind::kPersonLost);
  result.region_changes = CountEvents(events, GuidanceEventKind::kRegionChanged);
  result.safety_stops = CountEvents(events, GuidanceEventKind::kSafetyStop);
  result.obstacle_stops = CountEvents(events, GuidanceEventKind::kObstacleStop);
  result.obstacles_seen = CountEvents(events, GuidanceEventKind::kObstacleSeen);
  result.obstacles_avoided = CountEvents(events, GuidanceEventKind::kObstaclePassed);
  result.blocked_waits = CountEvents(events, GuidanceEventKind::kBlocked);
  result.events = std::move(events);
}

bool Driving(GuideMode mode) { return mode == GuideMode::kCurb || mode == GuideMode::kBlind; }

// One run's stages, once perception is calibrated and the obstacle stage built, and the loop
// body over them.
class GuideLoop {
 public:
  GuideLoop(robot::DriveBase& drive, robot::SonarRing& sonar, robot::OmniCamera& camera,
            robot::Clock& clock, const calib::OdometerDriftModel& odometer, const nav::PathMap& map,
            const GuideOptions& options, const vision::TeachPerception& perception,
            guide_stages::ObstacleStage& obstacles, EventStream& events)
      : drive_(drive),
        sonar_(sonar),
        clock_(clock),
        options_(options),
        events_(events),
        obstacles_(obstacles),
        curb_side_(map.planned.front().curb_side),
        sync_(options.sync),
        tracker_(map.planned, options.route),
        gate_(options, drive.limits(), clock, sync_, events),
        estimator_(odometer, options, curb_side_, tracker_, StartPose(map)),
        sense_(camera, drive, clock, perception, /*detect_hands=*/false),
        person_(options.sync, sync_),
        context_{options,   map,        curb_side_,
                 tracker_,  estimator_, sync_,
                 obstacles, events,     FollowerOptions(options, curb_side_)},
        modes_(context_) {
    estimator_.AnchorToSegment(options.start.offset_sigma, options.start.heading_sigma);
    estimator_.Start(drive.ReadOdometry());
    start_time_ = last_time_ = clock.Now();
    cv::Mat obstacle_reads = vision::EmptyReads(
        cv::Size(perception.camera().config().width, perception.camera().config().height));
    obstacles.MarkReads(obstacle_reads);
    sense_.RequestPixels(obstacle_reads);
  }

  robot::Time start_time() const { return start_time_; }
  /// One cycle; false when the run ends (arrived or gave up).
  bool Cycle(const std::function<void(double)>& advance,
             const std::function<void(const GuideCycle&)>& observer, GuideResult& result);
  /// The run's result once the loop has ended.
  void Finish(GuideResult& result);

 private:
  static Pose2 StartPose(const nav::PathMap& map) {
    const nav::PathNode& start = map.planned.front();
    return {start.position.x(), start.position.y(), start.heading};
  }
  static nav::CurbFollowerOptions FollowerOptions(const GuideOptions& options, CurbSide side) {
    nav::CurbFollowerOptions follower = options.follower;
    follower.curb_side = side;
    return follower;
  }

  robot::DriveBase& drive_;
  robot::SonarRing& sonar_;
  robot::Clock& clock_;
  const GuideOptions& options_;
  EventStream& events_;
  guide_stages::ObstacleStage& obstacles_;
  CurbSide curb_side_;
  nav::SpeedSync sync_;
  nav::RouteTracker tracker_;
  guide_stages::GateStage gate_;
  guide_stages::Estimator estimator_;
  SenseStage sense_;
  guide_stages::PersonStage person_;
  guide_stages::ModeContext context_;
  guide_stages::ModeMachine modes_;
  robot::Time start_time_ = 0.0, last_time_ = 0.0;
};

bool GuideLoop::Cycle(const std::function<void(double)>& advance,
                      const std::function<void(const GuideCycle&)>& observer, GuideResult& result) {
  using namespace guide_stages;
  const SensedCycle sensed = sense_.Sense();
  if (!sensed.frame) events_.Emit(GuidanceEventKind::kFault, "no frame: " + sensed.frame_error);
  const robot::SonarScan scan = sonar_.Read();
  estimator_.Correct(sensed);
  GuideCycle record;
  record.time = sensed.time;
  record.odometry = sensed.odometry;
  record.guide = sensed.guide;
  record.sync = person_.Update(sensed, scan, sensed.time - last_time_, modes_.mode(), events_);
  last_time_ = sensed.time;
  ObstacleView view =
      obstacles_.Look(sensed, estimator_.T_map_base(), modes_.mode(), tracker_, events_);
  if (!modes_.Decide(view, sensed.time, &result.reason)) return false;
  nav::SpeedCaps caps;
  ModeOutput step = modes_.Step({sensed, record.sync, view, gate_.last_zone()}, caps);
  record.anchored = estimator_.Anchor(sensed, step.anchoring);
  if (Driving(modes_.mode())) {
    CapApproach(options_, tracker_, estimator_.T_map_base(), view, step.wanted, caps);
  }
  record.mode = modes_.mode();
  record.avoidance = modes_.avoidance();
  record.T_map_base = estimator_.T_map_base();
  record.segment = tracker_.segment();
  record.obstacles_checked = view.checked;
  record.obstacles = std::move(view.obstacles);
  record.overhead = std::move(view.overhead);
  if (record.mode == GuideMode::kArrived) {
    (void)drive_.Command({});
    result.completed = true;
    events_
        .Emit(GuidanceEventKind::kArrived,
              fmt::format("arrived at the end node ({:.1f} m driven)", sensed.odometry.distance))
        .distance = sensed.odometry.distance;
  } else {
    const GateOutcome gated =
        gate_.Gate(step.wanted, sensed, scan, record.sync.speed, start_time_, caps);
    sync_.Apply(caps);
    if (!gated.gave_up.empty()) {
      result.reason = gated.gave_up;
      (void)drive_.Command({});
      return false;
    }
    record.stop_reason = gated.stop_reason;
    record.collision = gated.zone;
    record.nearest_ahead = gated.nearest_ahead;
    record.sent = gated.sent;
    if (Status s = drive_.Command(record.sent); !s) {
      events_.Emit(GuidanceEventKind::kFault, "drive refused: " + s.error().message);
    }
  }
  record.events = events_.TakeNew();
  if (observer) observer(record);
  ++result.cycles;
  if (result.completed) return false;
  gate_.BetweenCycles(advance, drive_, sonar_, record.sent);
  return true;
}

void GuideLoop::Finish(GuideResult& result) {
  (void)drive_.Command({});
  result.sim_time = clock_.Now() - start_time_;
  result.distance = drive_.ReadOdometry().distance;
  result.T_map_base_end = estimator_.T_map_base();
  result.avoidances = modes_.passed();
  if (!result.completed && result.reason.empty()) {
    result.reason =
        fmt::format("not at the end node after {:.0f} s (segment {} of {})",
                    options_.timing.max_time, tracker_.segment() + 1, tracker_.nodes().size() - 1);
  }
  Tally(events_.all(), result);
}

}  // namespace

Expected<GuideResult> GuideMission::Run(const std::function<void(double)>& advance,
                                        const std::function<void(const GuideCycle&)>& observer) {
  std::string invalid;
  if (!options_.IsValid(&invalid)) return Error::InvalidInput(invalid);
  if (map_.planned.size() < 2) {
    return Error::InvalidInput("the map has no planned nodes (T): plan it before guiding");
  }
  EventStream events(clock_);
  const nav::PathNode& start = map_.planned.front();
  const CurbSide curb_side = start.curb_side;
  Expected<vision::TeachPerception> perception =
      CalibrateAtStart(camera_, camera_model_, options_,
                       start.guide_distance.value_or(map_.set_distance), curb_side, events);
  if (!perception) return perception.error();
  if (perception->exposure()) {
    (void)camera_.SetExposure(perception->exposure()->calibration().exposure);
  }
  events.Emit(GuidanceEventKind::kCalibrated,
              fmt::format("calibrated: base intensity {:.1f}, exposure {:.3f}; route of {} nodes",
                          perception->base_intensity(), camera_.exposure(), map_.planned.size()));
  Expected<guide_stages::ObstacleStage> obstacles = guide_stages::ObstacleStage::Create(
      camera_model_, options_, perception->colours(), map_, curb_side);
  if (!obstacles) return obstacles.error();

  GuideLoop loop(drive_, sonar_, camera_, clock_, odometer_, map_, options_, *perception,
                 *obstacles, events);
  GuideResult result;
  while (clock_.Now() - loop.start_time() < options_.timing.max_time) {
    if (!loop.Cycle(advance, observer, result)) break;
  }
  loop.Finish(result);
  return result;
}

}  // namespace omniguide::mission
