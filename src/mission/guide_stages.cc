#include "mission/guide_stages.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace omniguide::mission::guide_stages {
namespace {

// The newest firing among the transducers speed sync listens to.
std::optional<robot::Time> NewestRearReading(const robot::SonarScan& scan,
                                             const nav::SpeedSyncOptions& sync) {
  std::optional<robot::Time> newest;
  for (int i = sync.first_transducer; i <= sync.last_transducer; ++i) {
    if (scan.stamps[i] > 0.0 && (!newest || scan.stamps[i] > *newest)) newest = scan.stamps[i];
  }
  return newest;
}

}  // namespace

// ---- events ---------------------------------------------------------------------------------

GuidanceEvent& EventStream::Emit(GuidanceEventKind kind, std::string text) {
  GuidanceEvent& e = events_.emplace_back();
  e.time = clock_.Now();
  e.kind = kind;
  e.text = std::move(text);
  return e;
}

std::vector<GuidanceEvent> EventStream::TakeNew() {
  std::vector<GuidanceEvent> fresh(events_.begin() + static_cast<std::ptrdiff_t>(delivered_),
                                   events_.end());
  delivered_ = events_.size();
  return fresh;
}

// ---- estimate -------------------------------------------------------------------------------

Estimator::Estimator(const calib::OdometerDriftModel& odometer, const GuideOptions& options,
                     CurbSide curb_side, const nav::RouteTracker& tracker, const Pose2& start)
    : options_(options),
      tracker_(tracker),
      reckoner_(odometer, options.estimate.straight_threshold, options.anchor, curb_side, start) {}

void Estimator::Correct(const SensedCycle& sensed) {
  if (sensed.odometry_ok) (void)reckoner_.Correct(sensed.odometry);
}

void Estimator::AnchorToSegment(double offset_sigma, double heading_sigma) {
  if (tracker_.arrived() || tracker_.kind() != nav::SegmentKind::kCurb) return;
  reckoner_.anchor().AnchorTo(tracker_.CurbLineOf(tracker_.segment()), offset_sigma, heading_sigma);
}

void Estimator::Reacquire() {
  AnchorToSegment(options_.estimate.reacquire_offset_sigma,
                  options_.estimate.reacquire_heading_sigma);
}

void Estimator::NextCurbSegment(bool previous_was_curb) {
  if (previous_was_curb && reckoner_.anchor().state() == nav::CurbAnchor::State::kAnchored) {
    reckoner_.anchor().SwitchLine(tracker_.CurbLineOf(tracker_.segment()));
  } else {
    Reacquire();
  }
}

bool Estimator::Anchor(const SensedCycle& sensed, Anchoring how) {
  bool anchored = false;
  if (how != Anchoring::kNone && sensed.odometry_ok) {
    // Without the reading the anchor moves no pose, only grows its uncertainty.
    (void)reckoner_.Anchor(sensed.guide, how == Anchoring::kFollowCurb);
    anchored = how == Anchoring::kFollowCurb &&
               reckoner_.anchor().state() == nav::CurbAnchor::State::kAnchored;
  }
  if (reacquire_after_) {
    Reacquire();
    reacquire_after_ = false;
  }
  return anchored;
}

// ---- person ---------------------------------------------------------------------------------

nav::SpeedSyncState PersonStage::Update(const SensedCycle& sensed, const robot::SonarScan& scan,
                                        double dt, GuideMode mode, EventStream& events) {
  nav::SpeedSyncState state;
  if (mode == GuideMode::kTurning) {
    state = sync_.state();
    state.region_changed = false;
  } else {
    // Without usable odometry the filter predicts from a standing robot.
    state = sync_.Update(scan, sensed.time, dt,
                         sensed.odometry_ok ? sensed.odometry.velocity.linear : 0.0);
  }
  if (state.region_changed) events.Emit(GuidanceEventKind::kRegionChanged);
  const double gap = state.gap.value_or(0.0);
  const auto back = [&] {
    events
        .Emit(GuidanceEventKind::kPersonBack, fmt::format("person back at {:.2f} m: going on", gap))
        .distance = gap;
  };
  if (state.person_lost && !lost_logged_) {
    events.Emit(GuidanceEventKind::kPersonLost, "nobody behind for " +
                                                    fmt::format("{:.1f}", options_.lost_timeout) +
                                                    " s: stopped, waiting for the person");
    lost_logged_ = true;
    waiting_logged_ = true;
  } else if (!state.person_lost && lost_logged_ && !state.waiting) {
    back();
    lost_logged_ = false;
    waiting_logged_ = false;
  }
  // (While the sidewalk is blocked the route holds the robot: no room is made then.)
  const bool making_room = state.making_room && mode != GuideMode::kBlocked;
  if (making_room && !making_room_logged_) {
    events
        .Emit(GuidanceEventKind::kMakingRoom,
              fmt::format("person standing {:.2f} m behind for {:.1f} s: moving off slowly to "
                          "make room",
                          gap, options_.make_room_after))
        .distance = gap;
  }
  making_room_logged_ = making_room;
  if (!lost_logged_) {
    if (state.waiting && state.region == nav::GapRegion::kTooFar && !waiting_logged_) {
      events
          .Emit(GuidanceEventKind::kPersonTooFar,
                fmt::format("person too far ({:.2f} m): stopped, waiting", gap))
          .distance = gap;
      waiting_logged_ = true;
    } else if (!state.waiting && waiting_logged_) {
      back();
      waiting_logged_ = false;
    }
  }
  return state;
}

// ---- obstacles ------------------------------------------------------------------------------

Expected<ObstacleStage> ObstacleStage::Create(const optics::TwoMirrorCamera& camera_model,
                                              const GuideOptions& options,
                                              const vision::CurbColours& colours,
                                              const nav::PathMap& map, CurbSide curb_side) {
  Expected<vision::ObstacleDetector> detector =
      vision::ObstacleDetector::Create(camera_model, options.obstacles);
  if (!detector) return detector.error();
  vision::PavingColours paving = vision::PavingColours::Build(colours.sidewalk);
  Expected<vision::ObstacleMemory> memory =
      vision::ObstacleMemory::Create(*detector, options.obstacle_memory);
  if (!memory) return memory.error();
  Expected<vision::OverheadDetector> overhead =
      vision::OverheadDetector::Create(camera_model, options.overhead);
  if (!overhead) return overhead.error();
  return ObstacleStage(options, std::move(*detector), std::move(paving), std::move(*memory),
                       std::move(*overhead), map, curb_side);
}

ObstacleStage::ObstacleStage(const GuideOptions& options, vision::ObstacleDetector detector,
                             vision::PavingColours paving, vision::ObstacleMemory memory,
                             vision::OverheadDetector overhead, const nav::PathMap& map,
                             CurbSide curb_side)
    : options_(options),
      detector_(std::move(detector)),
      paving_(std::move(paving)),
      memory_(std::move(memory)),
      overhead_(std::move(overhead)),
      map_(map),
      curb_side_(curb_side) {}

ObstacleView ObstacleStage::Look(const SensedCycle& sensed, const Pose2& estimate, GuideMode mode,
                                 const nav::RouteTracker& tracker, EventStream& events) {
  ObstacleView view;
  if (!options_.passing.enabled || !sensed.frame) return view;
  // Overhead obstacles: every frame adds to what motion stereo on Mirror 1 knows (the robot
  // sees a sign from 5-10 m, drives under Mirror 1's view of it, and remembers it). Its poses
  // are the odometer model's estimate, not the raw odometer: the raw heading drifts by
  // degrees over the 5 m a sign is remembered.
  if (sensed.odometry_ok) {
    Expected<vision::OverheadResult> above =
        overhead_.Update(sensed.frame->image, estimate, sensed.time);
    if (!above) {
      events.Emit(GuidanceEventKind::kNote, "overhead detection: " + above.error().message);
    } else {
      view.overhead = std::move(above->obstacles);
    }
  }
  // Obstacles ahead (Alg. 6.4): in every curb or blind cycle, and while waiting at a blocked
  // sidewalk. Not near a corner: the strip is drawn straight along the heading, and there the
  // sidewalk bends (the corner's curb and its far side would be obstacles).
  const bool leaving_turn = tracker.NearCorner(estimate, options_.approach.corner_zone + 0.5);
  if (!leaving_turn &&
      (mode == GuideMode::kCurb || mode == GuideMode::kBlind || mode == GuideMode::kBlocked)) {
    Detect(sensed, estimate, mode, tracker, events, view);
  }
  return view;
}

void ObstacleStage::Detect(const SensedCycle& sensed, const Pose2& estimate, GuideMode mode,
                           const nav::RouteTracker& tracker, EventStream& events,
                           ObstacleView& view) {
  const double set = tracker.SetDistance(estimate);
  const nav::GuideObservation& guide = sensed.guide;
  const vision::SidewalkStrip strip =
      vision::StripFromGuideLine(mode == GuideMode::kCurb && guide.found, guide.gamma,
                                 guide.distance, curb_side_, set, options_.passing.sidewalk_width);
  Expected<vision::ObstacleDetectionResult> detected =
      detector_.Detect(sensed.frame->image, paving_, strip);
  if (!detected) {
    events.Emit(GuidanceEventKind::kNote, "obstacle detection: " + detected.error().message);
    return;
  }
  // Same frame as the overhead detector: the odometer model's estimate.
  if (sensed.odometry_ok) {
    if (Status s = memory_.Update(estimate, sensed.time, &*detected); !s) {
      events.Emit(GuidanceEventKind::kNote, "obstacle memory: " + s.error().message);
    }
  }
  view.checked = true;
  view.obstacles = std::move(detected->obstacles);
  PlanAround(estimate, set, tracker, view);
}

void ObstacleStage::PlanAround(const Pose2& estimate, double set, const nav::RouteTracker& tracker,
                               ObstacleView& view) const {
  // The blocking ones within reach, on the sidewalk or overhead: (measurement, overhead).
  std::vector<std::pair<vision::ObstacleMeasurement, bool>> candidates;
  const auto consider = [&](const vision::ObstacleMeasurement& m, bool is_overhead) {
    // Past a turning node at the segment's end the strip is not the sidewalk any more: the
    // corner's curb crosses it the node's guide distance beyond the node, so half that is the
    // limit.
    if (tracker.TurnAtEnd() && m.nearest_distance > tracker.Remaining(estimate) + 0.5 * set) {
      return;
    }
    if (!view.blocking_ahead || m.nearest_distance < *view.blocking_ahead) {
      view.blocking_ahead = m.nearest_distance;
    }
    if (m.nearest_distance > options_.passing.avoid_distance) return;
    candidates.emplace_back(m, is_overhead);
  };
  for (const vision::DetectedObstacle& d : view.obstacles) {
    if (d.blocking) consider(d.measurement, false);
  }
  for (const vision::OverheadObstacle& o : view.overhead) {
    if (!o.blocking) continue;
    vision::ObstacleMeasurement m;
    m.nearest_distance = o.nearest_distance;
    m.depth = o.depth;
    m.y_right = o.y_right;
    m.y_left = o.y_left;
    m.height = o.bottom;  // the underside: what the person would walk into
    consider(m, true);
  }
  // The nearest, with everything that overlaps it along the route merged in (one barrier: a
  // tall thing's top seen overhead and its foot seen in stereo, or two obstacles side by side,
  // are passed as one, never between).
  std::optional<vision::ObstacleMeasurement> nearest;
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    return a.first.nearest_distance < b.first.nearest_distance;
  });
  for (const auto& [m, is_overhead] : candidates) {
    if (!nearest) {
      nearest = m;
      view.nearest_overhead = is_overhead;
      continue;
    }
    const double end = nearest->nearest_distance + nearest->depth;
    if (m.nearest_distance > end + options_.passing.merge_gap) continue;
    nearest->y_right = std::min(nearest->y_right, m.y_right);
    nearest->y_left = std::max(nearest->y_left, m.y_left);
    nearest->depth = std::max(end, m.nearest_distance + m.depth) - nearest->nearest_distance;
    if (!is_overhead) view.nearest_overhead = false;
  }
  if (!nearest) return;
  nav::RouteContext context;
  context.from = tracker.from().position;
  context.to = tracker.to().position;
  const std::size_t after = static_cast<std::size_t>(tracker.segment()) + 2;
  if (after < map_.planned.size()) context.after = map_.planned[after].position;
  context.to_is_turning = tracker.TurnAtEnd();
  const bool right = curb_side_ == CurbSide::kRight;
  context.curb_offset = right ? -set : set;
  context.far_offset =
      right ? options_.passing.sidewalk_width - set : -(options_.passing.sidewalk_width - set);
  const vision::ObstacleMeasurement& m = *nearest;
  view.nearest = m;
  view.plan = nav::PlanAvoidance({estimate, m.nearest_distance, m.depth, m.y_right, m.y_left},
                                 context, options_.avoidance);
}

// ---- approach -------------------------------------------------------------------------------

void CapApproach(const GuideOptions& options, const nav::RouteTracker& tracker,
                 const Pose2& estimate, const ObstacleView& view, robot::VelocityCommand& wanted,
                 nav::SpeedCaps& caps) {
  // v ≤ √(2·a·room): the speed it stops from within `room` m at the arrival deceleration; a
  // cap is also the speed sync's, so its ramp goes on from there.
  const auto stopping_speed = [&](double room) {
    return std::sqrt(2.0 * options.approach.arrival_deceleration * std::max(0.0, room));
  };
  const auto cap_speed = [&](double cap) {
    if (wanted.linear > cap) {
      wanted.linear = cap;
      caps.Hold(cap);
    }
  };
  // Where the robot must stand at the segment's end (a turn in place, the end node).
  if (tracker.TurnAtEnd() || tracker.segment() + 2 >= static_cast<int>(tracker.nodes().size())) {
    cap_speed(std::max(options.approach.arrival_creep_speed,
                       stopping_speed(tracker.Remaining(estimate))));
  }
  // A blocking obstacle ahead: stopped before the stereo's ground band begins
  // (obstacles.near), so that, if it must wait, it still sees what it waits for (stopping
  // inside the band's near end, the camera sees the sidewalk clear and drives on into the
  // collision monitor).
  if (view.blocking_ahead) cap_speed(stopping_speed(*view.blocking_ahead - options.obstacles.near));
  wanted.angular *= std::min(1.0, wanted.linear / options.approach.steer_full_speed);
}

// ---- gate -----------------------------------------------------------------------------------

GateStage::GateStage(const GuideOptions& options, const robot::DriveLimits& limits,
                     robot::Clock& clock, nav::SpeedSync& sync, EventStream& events)
    : options_(options),
      clock_(clock),
      sync_(sync),
      events_(events),
      supervisor_(options.safety),
      monitor_(options.collision, limits) {}

nav::CollisionVerdict GateStage::Monitor(const robot::VelocityCommand& wanted,
                                         const robot::SonarScan& scan, double speed) {
  const nav::CollisionVerdict v = monitor_.Gate(wanted, scan, clock_.Now(), speed);
  if (v.zone == nav::CollisionZone::kStop && last_zone_ != nav::CollisionZone::kStop) {
    GuidanceEvent& e =
        events_.Emit(GuidanceEventKind::kObstacleStop,
                     fmt::format("obstacle stop: {} at {:.2f} m ahead of the front edge", v.source,
                                 v.nearest_ahead));
    e.reason = v.source;
    e.distance = v.nearest_ahead;
  } else if (v.zone != nav::CollisionZone::kStop && last_zone_ == nav::CollisionZone::kStop) {
    events_.Emit(GuidanceEventKind::kObstacleClear, "obstacle stop: clear, going on");
    sync_.StartOff(clock_.Now());
  }
  last_zone_ = v.zone;
  return v;
}

GateOutcome GateStage::Gate(const robot::VelocityCommand& wanted, const SensedCycle& sensed,
                            const robot::SonarScan& scan, double sync_speed, robot::Time start,
                            nav::SpeedCaps& caps) {
  GateOutcome out;
  const nav::SafetySupervisor::Verdict verdict =
      supervisor_.Gate(wanted, clock_.Now(), sensed.frame_stamp(), sensed.odometry,
                       NewestRearReading(scan, options_.sync).value_or(start));
  if (verdict.stopped) {
    out.stop_reason = verdict.reason;
    if (verdict.reason != last_stop_) {
      events_.Emit(GuidanceEventKind::kSafetyStop, "safety stop: " + verdict.reason).reason =
          verdict.reason;
    }
    caps.Hold(0.0);
  } else if (!last_stop_.empty()) {
    events_.Emit(GuidanceEventKind::kSafetyClear,
                 "safety: clear (" + last_stop_ + " over), going on");
    sync_.StartOff(sensed.time);
  }
  last_stop_ = verdict.reason;
  // The collision monitor overrides every other command (close range: the front sonars).
  const nav::CollisionVerdict collision = Monitor(
      verdict.command, scan, sensed.odometry_ok ? sensed.odometry.velocity.linear : sync_speed);
  out.zone = collision.zone;
  out.nearest_ahead = collision.nearest_ahead;
  out.sent = collision.command;
  // Held by the monitor as long as a blocked sidewalk may be waited at: something stands still
  // in front (a wall, a curb across the way); stop with the reason instead of waiting out
  // max_time in silence.
  if (collision.zone == nav::CollisionZone::kStop) {
    caps.Hold(0.0);
    if (monitor_stop_since_ < 0.0) monitor_stop_since_ = sensed.time;
    if (sensed.time - monitor_stop_since_ > options_.passing.blocked_timeout) {
      out.gave_up =
          fmt::format("stopped by the collision monitor for {:.0f} s: {} at {:.2f} m",
                      options_.passing.blocked_timeout, collision.source, collision.nearest_ahead);
      events_.Emit(GuidanceEventKind::kGaveUp, out.gave_up).reason = out.gave_up;
    }
  } else {
    monitor_stop_since_ = -1.0;
  }
  return out;
}

void GateStage::BetweenCycles(const std::function<void(double)>& advance, robot::DriveBase& drive,
                              robot::SonarRing& sonar, robot::VelocityCommand& sent) {
  double waited = 0.0;
  while (waited < options_.timing.cycle_period - 1e-9) {
    const double step =
        std::min(options_.timing.monitor_period, options_.timing.cycle_period - waited);
    advance(step);
    waited += step;
    if (waited >= options_.timing.cycle_period - 1e-9) break;
    const robot::Odometry now = drive.ReadOdometry();
    const nav::CollisionVerdict between =
        Monitor(sent, sonar.Read(), IsFinite(now) ? now.velocity.linear : sent.linear);
    if (between.zone == nav::CollisionZone::kStop && !sent.emergency_stop &&
        (sent.linear != 0.0 || sent.angular != 0.0)) {
      sent = between.command;
      sync_.HoldSpeed(0.0);
      if (Status s = drive.Command(sent); !s) {
        events_.Emit(GuidanceEventKind::kFault, "drive refused: " + s.error().message);
      }
    }
  }
}

}  // namespace omniguide::mission::guide_stages
