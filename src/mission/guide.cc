#include "omniguide/mission/guide.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "omniguide/core/units.h"
#include "omniguide/mission/dead_reckoning.h"
#include "omniguide/mission/perception_step.h"

namespace omniguide::mission {
namespace {

bool Finite(const robot::Odometry& o) {
  return std::isfinite(o.pose.x) && std::isfinite(o.pose.y) && std::isfinite(o.pose.yaw) &&
         std::isfinite(o.distance);
}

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

bool GuideOptions::IsValid(std::string* error) const {
  if (!perception.IsValid(error) || !follower.IsValid(error) || !sync.IsValid(error) ||
      !route.IsValid(error) || !safety.IsValid(error) || !anchor.IsValid(error) ||
      !collision.IsValid(error) || !obstacles.IsValid(error) || !obstacle_memory.IsValid(error) ||
      !overhead.IsValid(error) || !avoidance.IsValid(error)) {
    return false;
  }
  if (start_frame_attempts < 1) {
    if (error) *error = "guide: start_frame_attempts must be >= 1";
    return false;
  }
  if (!(cycle_period > 0.0 && cycle_period <= 1.0 && max_time > 0.0 && arrival_deceleration > 0.0 &&
        arrival_creep_speed > 0.0 && corner_zone >= 0.0 && turn_clearance >= 0.0 &&
        straight_threshold > 0.0 && merge_gap >= 0.0 && return_lookahead > 0.0 &&
        held_turn_reach >= 0.0 && return_settled > 0.0 && start_offset_sigma > 0.0 &&
        start_heading_sigma > 0.0 && monitor_period > 0.0 && monitor_period <= cycle_period &&
        reacquire_offset_sigma > 0.0 && reacquire_heading_sigma > 0.0 && steer_full_speed > 0.0)) {
    if (error) {
      *error =
          "guide: cycle period in (0, 1] s, monitor period in (0, cycle period]; max time, "
          "sigmas and speeds > 0; sidewalk width 2-6 m; avoidance distances and times > 0";
    }
    return false;
  }
  return true;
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

Expected<GuideResult> GuideMission::Run(const std::function<void(double)>& advance,
                                        const std::function<void(const GuideCycle&)>& observer) {
  std::string reason;
  if (!options_.IsValid(&reason)) return Error::InvalidInput(reason);
  if (map_.planned.size() < 2) {
    return Error::InvalidInput("the map has no planned nodes (T): plan it before guiding");
  }
  GuideResult result;
  const auto log = [&](const std::string& line) {
    result.log.push_back(fmt::format("{:8.2f} s  {}", clock_.Now(), line));
  };
  const nav::PathNode& start = map_.planned.front();
  const double start_curb_distance = start.guide_distance.value_or(map_.set_distance);
  const bool curb_on_right = start.curb_side == nav::CurbSide::kRight;

  // Calibration at the start, as in teach (§5.3.2–5.3.3): the robot stands beside the curb.
  Expected<robot::OmniFrame> first = CaptureWithRetries(camera_, options_.start_frame_attempts);
  if (!first) return Error::Runtime("no camera frame at the start: " + first.error().message);
  const std::function<Expected<cv::Mat>(double)> grab =
      ExposureGrabber(camera_, options_.calibrate_exposure, options_.start_frame_attempts);
  vision::PerceptionOptions perception_options = options_.perception;
  perception_options.guide_line.curb_on_right = curb_on_right;
  // The robot is put down by hand near the taught start: where the curb is not at the taught
  // distance, the curb colour is looked for nearer and farther, in steps (up to the start
  // uncertainty's 3 σ). A calibration counts when it then finds the guide line in the frame
  // it was made on (a band trained off the curb finds none).
  const auto sees_the_curb = [&](const vision::TeachPerception& p) {
    Expected<robot::OmniFrame> now = CaptureWithRetries(camera_, options_.start_frame_attempts);
    return now && p.Perceive(now->image, now->exposure).guide_line.found;
  };
  Expected<vision::TeachPerception> calibrated = Error::Runtime("not calibrated");
  Error first_error = Error::Runtime("no calibration tried");
  for (int k = 0; k <= 6; ++k) {
    const double offset = (k % 2 ? 1.0 : -1.0) * ((k + 1) / 2) * 0.5 * options_.start_offset_sigma;
    if (start_curb_distance + offset <= 0.3) continue;
    Expected<vision::TeachPerception> attempt = vision::TeachPerception::Calibrate(
        first->image, camera_model_, start_curb_distance + offset, perception_options, grab);
    if (!attempt) {
      if (k == 0) first_error = attempt.error();
      continue;
    }
    if (!sees_the_curb(*attempt)) continue;
    if (k > 0)
      log(fmt::format("calibrated with the curb {:+.2f} m off the taught distance", offset));
    calibrated = std::move(attempt);
    break;
  }
  if (!calibrated) {
    return Error::Runtime(
        "no guide line at the start pose (the curb's colour was not found "
        "within ±0.45 m of the taught distance): " +
        first_error.message);
  }
  const vision::TeachPerception& perception = *calibrated;
  if (perception.exposure()) {
    (void)camera_.SetExposure(perception.exposure()->calibration().exposure);
  }
  log(fmt::format("calibrated: base intensity {:.1f}, exposure {:.3f}; route of {} nodes",
                  perception.base_intensity(), camera_.exposure(), map_.planned.size()));

  // Obstacles (§6.2.2): the scans are fixed by the camera, the paving's colours by calibration.
  Expected<vision::ObstacleDetector> detector =
      vision::ObstacleDetector::Create(camera_model_, options_.obstacles);
  if (!detector) return detector.error();
  const vision::PavingColours paving = vision::PavingColours::Build(perception.colours().sidewalk);
  Expected<vision::ObstacleMemory> obstacle_memory =
      vision::ObstacleMemory::Create(*detector, options_.obstacle_memory);
  if (!obstacle_memory) return obstacle_memory.error();
  Expected<vision::OverheadDetector> overhead =
      vision::OverheadDetector::Create(camera_model_, options_.overhead);
  if (!overhead) return overhead.error();
  std::optional<nav::AvoidancePlan> plan;
  int avoid_leg = 0;  // 0: to the avoidance point, 1: alongside to the pass point, 2: to N_VD
  double blocked_since = 0.0;
  double clear_since = -1.0;  // s: when the blocked sidewalk was first seen clear (< 0: not)
  bool gave_up = false;
  double monitor_stop_since = -1.0;  // s: since when the collision monitor holds the robot

  nav::CurbFollowerOptions follower_options = options_.follower;
  follower_options.curb_on_right = curb_on_right;
  nav::SpeedSync sync(options_.sync);
  nav::RouteTracker tracker(map_.planned, options_.route);
  // Where the route bends: turning nodes, and any node the tracker turns in place at.
  std::vector<Eigen::Vector2d> corners;
  for (std::size_t i = 0; i < map_.planned.size(); ++i) {
    if (map_.planned[i].type == nav::NodeType::kTurning || tracker.TurnsAt(static_cast<int>(i))) {
      corners.push_back(map_.planned[i].position);
    }
  }
  const nav::SafetySupervisor supervisor(options_.safety);
  nav::CollisionMonitor monitor(options_.collision, drive_.limits());
  nav::CollisionZone last_zone = nav::CollisionZone::kClear;
  // The collision monitor's stop, between cycles too; logs and counts each new stop.
  const auto monitor_gate = [&](const robot::VelocityCommand& wanted, const robot::SonarScan& scan,
                                double speed) {
    const nav::CollisionVerdict v = monitor.Gate(wanted, scan, clock_.Now(), speed);
    if (v.zone == nav::CollisionZone::kStop && last_zone != nav::CollisionZone::kStop) {
      ++result.obstacle_stops;
      log(fmt::format("obstacle stop: {} at {:.2f} m ahead of the front edge", v.source,
                      v.nearest_ahead));
    } else if (v.zone != nav::CollisionZone::kStop && last_zone == nav::CollisionZone::kStop) {
      log("obstacle stop: clear, going on");
      sync.StartOff(clock_.Now());
    }
    last_zone = v.zone;
    return v;
  };
  // The map frame is the taught start: the robot believes it stands on the start node.
  DeadReckoner reckoner(odometer_, options_.straight_threshold, options_.anchor, curb_on_right,
                        Pose2{start.position.x(), start.position.y(), start.heading});
  const auto anchor_segment = [&](double offset_sigma, double heading_sigma) {
    if (tracker.arrived() || tracker.kind() != nav::SegmentKind::kCurb) return;
    reckoner.anchor().AnchorTo(tracker.CurbLineOf(tracker.segment()), offset_sigma, heading_sigma);
  };
  anchor_segment(options_.start_offset_sigma, options_.start_heading_sigma);

  robot::Odometry odometry = drive_.ReadOdometry();
  Pose2 estimate = reckoner.Correct(odometry);
  GuideMode mode = tracker.kind() == nav::SegmentKind::kCurb ? GuideMode::kCurb : GuideMode::kBlind;
  std::optional<robot::Time> last_frame_stamp;
  RepeatedFrameDetector repeated_frames;
  std::string last_stop;
  bool lost_logged = false, waiting_logged = false, making_room_logged = false;
  const double t0 = clock_.Now();
  double last_time = t0;
  while (clock_.Now() - t0 < options_.max_time) {
    GuideCycle record;
    record.time = clock_.Now();
    const double dt = record.time - last_time;
    last_time = record.time;
    odometry = drive_.ReadOdometry();
    record.odometry = odometry;
    Expected<robot::OmniFrame> frame = camera_.Capture();
    if (frame && repeated_frames.Repeated(frame->image)) {
      frame = Error::Runtime("the frame repeats the previous one byte for byte: camera frozen");
    }
    std::optional<vision::PerceptionResult> seen;
    if (frame) {
      last_frame_stamp = frame->stamp;
      seen = PerceiveFrame(perception, camera_, *frame);
      record.guide = ToObservation(seen->guide_line);
    } else {
      log("no frame: " + frame.error().message);
    }
    const robot::SonarScan scan = sonar_.Read();
    const bool odometry_ok = Finite(odometry);
    if (odometry_ok) estimate = reckoner.Correct(odometry);

    // Speed synchronisation (Alg. 6.1): the pace the person sets.
    // While the robot turns in place the person stands and the rear array sweeps round them:
    // the sync holds (it restarts after the turn, StartOff).
    if (mode == GuideMode::kTurning) {
      record.sync = sync.state();
      record.sync.region_changed = false;
    } else {
      record.sync = sync.Update(scan, record.time, dt,
                                odometry_ok ? odometry.velocity.linear : record.sync.speed);
    }
    if (record.sync.region_changed) ++result.region_changes;
    if (record.sync.person_lost && !lost_logged) {
      ++result.person_lost_events;
      log("nobody behind for " + fmt::format("{:.1f}", options_.sync.lost_timeout) +
          " s: stopped, waiting for the person");
      lost_logged = true;
      waiting_logged = true;
    } else if (!record.sync.person_lost && lost_logged && !record.sync.waiting) {
      log(fmt::format("person back at {:.2f} m: going on", record.sync.gap.value_or(0.0)));
      lost_logged = false;
      waiting_logged = false;
    }
    // (While the sidewalk is blocked the route holds the robot: no room is made then.)
    const bool making_room = record.sync.making_room && mode != GuideMode::kBlocked;
    if (making_room && !making_room_logged) {
      log(fmt::format(
          "person standing {:.2f} m behind for {:.1f} s: moving off slowly to make room",
          record.sync.gap.value_or(0.0), options_.sync.make_room_after));
    }
    making_room_logged = making_room;
    if (!lost_logged) {
      if (record.sync.waiting && record.sync.region == nav::GapRegion::kTooFar && !waiting_logged) {
        log(fmt::format("person too far ({:.2f} m): stopped, waiting",
                        record.sync.gap.value_or(0.0)));
        waiting_logged = true;
      } else if (!record.sync.waiting && waiting_logged) {
        log(fmt::format("person back at {:.2f} m: going on", record.sync.gap.value_or(0.0)));
        waiting_logged = false;
      }
    }

    // Overhead obstacles: every frame adds to what motion stereo on Mirror 1 knows (the
    // robot sees a sign from 5-10 m, drives under Mirror 1's view of it, and remembers it).
    // Its poses are the odometer model's estimate, not the raw odometer: the raw heading
    // drifts by degrees over the 5 m a sign is remembered (26 m over obstacles.yaml's 93 m).
    if (options_.avoid_obstacles && frame && odometry_ok) {
      Expected<vision::OverheadResult> above =
          overhead->Update(frame->image, estimate, record.time);
      if (!above) {
        log("overhead detection: " + above.error().message);
      } else {
        record.overhead = std::move(above->obstacles);
      }
    }

    // Obstacles ahead (§6.2.2, Alg. 6.4): looked for in every curb or blind cycle, and while
    // waiting at a blocked sidewalk; the nearest blocking one within avoid_distance is planned
    // around (Alg. 6.5).
    std::optional<nav::AvoidancePlan> fresh;
    vision::ObstacleMeasurement fresh_measure;
    // m ahead of the axle: the nearest blocking obstacle this frame, however far (the approach
    // speed below).
    std::optional<double> blocking_ahead;
    bool fresh_overhead = false;
    // Not near a turning node: the strip is drawn straight along the heading, and there the
    // sidewalk bends (the corner's curb and its far side would be obstacles).
    // A taught corner is often several nodes where the route bends (campus: an inserted node
    // turned 28.6° before the turning node), so: not within corner_zone + 0.5 m of any.
    bool leaving_turn = false;
    for (const Eigen::Vector2d& corner : corners) {
      if ((corner - estimate.translation()).norm() < options_.corner_zone + 0.5) {
        leaving_turn = true;
        break;
      }
    }
    if (options_.avoid_obstacles && frame && !leaving_turn &&
        (mode == GuideMode::kCurb || mode == GuideMode::kBlind || mode == GuideMode::kBlocked)) {
      const double set = tracker.SetDistance(estimate);
      const vision::SidewalkStrip strip = vision::StripFromGuideLine(
          mode == GuideMode::kCurb && record.guide.found, record.guide.gamma, record.guide.distance,
          curb_on_right, set, options_.sidewalk_width);
      Expected<vision::ObstacleDetectionResult> detected =
          detector->Detect(frame->image, paving, strip);
      if (!detected) {
        log("obstacle detection: " + detected.error().message);
      } else {
        // Same frame as the overhead detector: the odometer model's estimate.
        if (odometry_ok) {
          if (Status s = obstacle_memory->Update(estimate, record.time, &*detected); !s) {
            log("obstacle memory: " + s.error().message);
          }
        }
        record.obstacles_checked = true;
        record.obstacles = std::move(detected->obstacles);
        // The blocking ones within reach, on the sidewalk or overhead.
        std::vector<std::pair<vision::ObstacleMeasurement, bool>> candidates;  // (m, overhead)
        const auto consider = [&](const vision::ObstacleMeasurement& m, bool is_overhead) {
          // Past a turning node at the segment's end the strip is not the sidewalk any more:
          // the corner's curb crosses it the node's guide distance beyond the node (campus
          // corners read as obstacles 1.5-1.7 m ahead), so half that is the limit.
          if (tracker.TurnAtEnd() && m.nearest_distance > tracker.Remaining(estimate) + 0.5 * set) {
            return;
          }
          if (!blocking_ahead || m.nearest_distance < *blocking_ahead) {
            blocking_ahead = m.nearest_distance;
          }
          if (m.nearest_distance > options_.avoid_distance) return;
          candidates.emplace_back(m, is_overhead);
        };
        for (const vision::DetectedObstacle& d : record.obstacles) {
          if (d.blocking) consider(d.measurement, false);
        }
        for (const vision::OverheadObstacle& o : record.overhead) {
          if (!o.blocking) continue;
          vision::ObstacleMeasurement m;
          m.nearest_distance = o.nearest_distance;
          m.depth = o.depth;
          m.y_right = o.y_right;
          m.y_left = o.y_left;
          m.height = o.bottom;  // the underside: what the person would walk into
          consider(m, true);
        }
        // The nearest, with everything that overlaps it along the route merged in (one
        // barrier: a tall thing's top seen overhead and its foot seen in stereo, or two
        // obstacles side by side, are passed as one, never between).
        std::optional<vision::ObstacleMeasurement> nearest;
        std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
          return a.first.nearest_distance < b.first.nearest_distance;
        });
        for (const auto& [m, is_overhead] : candidates) {
          if (!nearest) {
            nearest = m;
            fresh_overhead = is_overhead;
            continue;
          }
          const double end = nearest->nearest_distance + nearest->depth;
          if (m.nearest_distance > end + options_.merge_gap) continue;
          nearest->y_right = std::min(nearest->y_right, m.y_right);
          nearest->y_left = std::max(nearest->y_left, m.y_left);
          nearest->depth = std::max(end, m.nearest_distance + m.depth) - nearest->nearest_distance;
          if (!is_overhead) fresh_overhead = false;
        }
        if (nearest) {
          nav::RouteContext context;
          context.from = tracker.from().position;
          context.to = tracker.to().position;
          const std::size_t after = static_cast<std::size_t>(tracker.segment()) + 2;
          if (after < map_.planned.size()) context.after = map_.planned[after].position;
          context.to_is_turning = tracker.TurnAtEnd();
          context.curb_offset = curb_on_right ? -set : set;
          context.far_offset =
              curb_on_right ? options_.sidewalk_width - set : -(options_.sidewalk_width - set);
          const vision::ObstacleMeasurement& m = *nearest;
          fresh_measure = m;
          fresh = nav::PlanAvoidance({estimate, m.nearest_distance, m.depth, m.y_right, m.y_left},
                                     context, options_.avoidance);
        }
      }
    }
    const auto back_to_route = [&] {
      mode = tracker.kind() == nav::SegmentKind::kCurb ? GuideMode::kCurb : GuideMode::kBlind;
      anchor_segment(options_.reacquire_offset_sigma, options_.reacquire_heading_sigma);
    };
    const auto start_avoiding = [&](const nav::AvoidancePlan& p) {
      plan = p;
      avoid_leg = 0;
      mode = GuideMode::kAvoiding;
      log(fmt::format(
          "{} {:.2f} m ahead, y {:+.2f} to {:+.2f} m: passing on the {}{}{}",
          fresh_overhead ? fmt::format("overhead obstacle ({:.2f} m up)", fresh_measure.height)
                         : std::string("obstacle"),
          fresh_measure.nearest_distance, fresh_measure.y_right, fresh_measure.y_left,
          nav::ToString(p.side), p.aims_past_turn ? ", on to the node after the turn" : "",
          p.reason.empty() ? "" : " (" + p.reason + ")"));
    };
    if (mode == GuideMode::kBlocked) {
      // Leaving a blocked wait, the overhead detector forgets its views (not its points): they
      // show what blocked the sidewalk, and a sign behind it would be matched against them.
      if (fresh && !fresh->blocked) {
        overhead->ForgetViews();
        start_avoiding(*fresh);
      } else if (!fresh) {
        if (clear_since < 0.0) clear_since = record.time;
        if (record.time - clear_since >= options_.clear_time) {
          log(fmt::format("sidewalk clear after {:.1f} s: going on", record.time - blocked_since));
          overhead->ForgetViews();
          back_to_route();
          sync.StartOff(record.time);
        }
      } else {
        clear_since = -1.0;
        if (record.time - blocked_since > options_.blocked_timeout) {
          result.reason = fmt::format("sidewalk blocked for {:.0f} s, gave up: {}",
                                      options_.blocked_timeout, fresh->reason);
          log(result.reason);
          gave_up = true;
        }
      }
    } else if (fresh) {
      ++result.obstacles_seen;
      if (fresh->blocked) {
        mode = GuideMode::kBlocked;
        blocked_since = record.time;
        clear_since = -1.0;
        ++result.blocked_waits;
        log(fmt::format("obstacle {:.2f} m ahead, y {:+.2f} to {:+.2f} m: {}: stopped, waiting",
                        fresh_measure.nearest_distance, fresh_measure.y_right, fresh_measure.y_left,
                        fresh->reason));
      } else {
        start_avoiding(*fresh);
      }
    }
    if (gave_up) break;

    // Route (Alg. 6.2) and steering.
    robot::VelocityCommand wanted;
    bool anchored = false;
    if (mode == GuideMode::kAvoiding) {
      // To the avoidance point, then on to N_VD (or NODE_{D+1}): steering at the target, off
      // the taught distance, so the curb does not anchor the estimate meanwhile.
      if (odometry_ok) {
        estimate = reckoner.Anchor(record.guide, false);
        if (!plan->aims_past_turn) tracker.Advance(estimate);
      }
      const double direction = tracker.Direction(tracker.segment());
      const Eigen::Vector2d along(std::cos(direction), std::sin(direction));
      const auto target_of = [&](int leg) {
        return leg == 0 ? plan->chosen : leg == 1 ? plan->pass : plan->aim;
      };
      // The last leg, back to the line through N_VD along the segment: the lateral offset.
      const Eigen::Vector2d normal(-along.y(), along.x());
      const double off_line = (estimate.translation() - plan->aim).dot(normal);
      const bool merging = !plan->aims_past_turn;
      for (int leg = avoid_leg; leg < 3; ++leg) {
        const Eigen::Vector2d target = target_of(leg);
        const Eigen::Vector2d to_target = target - estimate.translation();
        if (leg == 2 && merging) {
          // Done when back on the line, or (never back) return_lookahead past N_VD; before a
          // turn, at N_VD itself (merging on past it drove into the next stretch's curb).
          // Not ended at the corner zone: a box 2 m before a turn left the robot 0.8 m off
          // the line there, and it turned early, off the taught corner (5.5 m to get back).
          const double slack = tracker.TurnAtEnd() ? 0.0 : options_.return_lookahead;
          if (std::abs(off_line) > options_.return_settled && to_target.dot(along) > -slack) {
            break;
          }
        } else if (to_target.norm() > options_.reach_radius && to_target.dot(along) > 0.0) {
          break;
        }
        avoid_leg = leg + 1;
      }
      if (avoid_leg >= 3) {
        ++result.obstacles_avoided;
        result.avoidances.push_back(*plan);
        if (plan->aims_past_turn && tracker.TurnAtEnd()) tracker.FinishTurn();
        if (odometry_ok) tracker.Advance(estimate);
        log(fmt::format("passed the obstacle on the {}: back to the route",
                        nav::ToString(plan->side)));
        plan.reset();
        back_to_route();
        if (tracker.arrived()) mode = GuideMode::kArrived;
      } else {
        // Back to the line (the last leg, merging) by pure pursuit: at the point
        // return_lookahead ahead of the robot's foot on the line, the heading at most the
        // avoidance's return angle off the segment. It meets the line tangentially; steering
        // straight at N_VD crossed it at the return angle and the curb follower overshot
        // (8.5 cm past a 1.2 m sign).
        const bool merge_leg = avoid_leg == 2 && merging;
        const Eigen::Vector2d target =
            merge_leg ? Eigen::Vector2d(estimate.translation() - off_line * normal +
                                        options_.return_lookahead * along)
                      : target_of(avoid_leg);
        const Eigen::Vector2d to_target = target - estimate.translation();
        double bearing = std::atan2(to_target.y(), to_target.x());
        if (merge_leg) {
          const double limit = options_.avoidance.return_angle;
          bearing = direction + std::clamp(WrapAngle(bearing - direction), -limit, limit);
        }
        const double error = WrapAngle(bearing - estimate.yaw);
        wanted.angular = std::clamp(options_.route.heading_gain * error,
                                    -options_.route.max_angular, options_.route.max_angular);
        const double cap = options_.avoid_speed * std::max(0.0, std::cos(error));
        wanted.linear = std::min(record.sync.speed, cap);
        if (record.sync.speed > cap) sync.HoldSpeed(cap);
        wanted.angular *= std::min(1.0, wanted.linear / options_.steer_full_speed);
      }
    } else if (mode == GuideMode::kBlocked) {
      wanted = {};
      sync.HoldSpeed(0.0);
      if (odometry_ok) estimate = reckoner.Anchor(record.guide, false);
    } else if (mode == GuideMode::kTurning) {
      wanted = tracker.TurnCommand(estimate.yaw);
      if (odometry_ok) estimate = reckoner.Anchor(record.guide, false);
      if (tracker.TurnDone(estimate.yaw)) {
        tracker.FinishTurn();
        log(fmt::format("turned to {:.1f} deg at node {}", RadToDeg(estimate.yaw),
                        tracker.segment()));
        mode = tracker.arrived()                           ? GuideMode::kArrived
               : tracker.kind() == nav::SegmentKind::kCurb ? GuideMode::kCurb
                                                           : GuideMode::kBlind;
        anchor_segment(options_.reacquire_offset_sigma, options_.reacquire_heading_sigma);
        wanted = {};
        sync.StartOff(record.time);  // the person stood while the robot turned: off together
      }
      sync.HoldSpeed(std::max(0.0, odometry.velocity.linear));
    } else {
      const nav::SegmentKind kind_before = tracker.kind();
      const int passed = odometry_ok ? tracker.Advance(estimate) : 0;
      if (passed > 0 && !tracker.arrived()) {
        if (tracker.kind() == nav::SegmentKind::kCurb) {
          if (kind_before == nav::SegmentKind::kCurb &&
              reckoner.anchor().state() == nav::CurbAnchor::State::kAnchored) {
            reckoner.anchor().SwitchLine(tracker.CurbLineOf(tracker.segment()));
          } else {
            anchor_segment(options_.reacquire_offset_sigma, options_.reacquire_heading_sigma);
          }
        }
        if (tracker.kind() != kind_before) {
          log(fmt::format("node {}: {} stretch", tracker.segment(), ToString(tracker.kind())));
        }
      }
      if (tracker.arrived()) {
        mode = GuideMode::kArrived;
      } else {
        mode = tracker.kind() == nav::SegmentKind::kCurb ? GuideMode::kCurb : GuideMode::kBlind;
        // A turn at the end of this segment: at the projection test, or earlier where the
        // frontal window sees the taught corner's curb across the path (a fix along the
        // route: the robot is where the teacher's robot was when it saw it).
        if (tracker.TurnAtEnd()) {
          const double remaining = tracker.Remaining(estimate);
          const bool in_window = remaining <= options_.route.corner_window;
          const bool corner_seen =
              in_window && record.guide.found && record.guide.ahead &&
              record.guide.ahead_distance <=
                  follower_options.set_distance + follower_options.corner_margin;
          // Or where going on would bring the body nearer the curb than turn_clearance while
          // it turns (a taught corner cut on a diagonal ends pointing at the next curb).
          const bool sweep_tight =
              in_window && tracker.TurnSweepClearance(estimate) <= options_.turn_clearance;
          // Or where the collision monitor holds the robot within held_turn_reach of the
          // node: the next stretch's curb in front (a taught corner node can lie 0.6 m from
          // it; the robot stood 2.6 cm short of one for good, obstacles.yaml seed 5). The
          // turn in place is gated by its own sweep.
          const bool held =
              last_zone == nav::CollisionZone::kStop && remaining <= options_.held_turn_reach;
          if (corner_seen || sweep_tight || held || remaining <= 0.0) {
            if (corner_seen) {
              const double direction = tracker.Direction(tracker.segment());
              const Eigen::Vector2d fixed =
                  estimate.translation() +
                  remaining * Eigen::Vector2d(std::cos(direction), std::sin(direction));
              estimate = {fixed.x(), fixed.y(), estimate.yaw};
              reckoner.SetEstimate(estimate);
            }
            log(fmt::format("turning node {}{}: turning to {:.1f} deg", tracker.segment() + 1,
                            corner_seen   ? " (curb seen ahead)"
                            : sweep_tight ? " (turning here keeps clear of the curb)"
                            : held        ? " (held by the collision monitor at the node)"
                                          : "",
                            RadToDeg(tracker.TurnHeading())));
            mode = GuideMode::kTurning;
          }
        }
      }
      if (mode == GuideMode::kCurb) {
        follower_options.set_distance = tracker.SetDistance(estimate);
        nav::CurbFollower follower(follower_options);
        nav::GuideObservation steer_on = record.guide;
        steer_on.ahead = false;  // corners come from the map here
        const double speed = record.sync.speed;
        // Near a corner the lateral window sees the curb bend: the taught segment steers there.
        const bool near_corner = (tracker.from().type == nav::NodeType::kTurning &&
                                  tracker.Along(estimate) < options_.corner_zone) ||
                                 (tracker.to().type == nav::NodeType::kTurning &&
                                  tracker.Remaining(estimate) < options_.corner_zone);
        if (record.guide.found && !near_corner) {
          const nav::FollowerDecision d = follower.Update(steer_on, estimate.yaw);
          wanted.angular = d.command.angular;
          wanted.linear = d.in_damage_zone ? std::min(speed, follower_options.damage_speed) : speed;
          if (odometry_ok) {
            estimate = reckoner.Anchor(record.guide, true);
            anchored = reckoner.anchor().state() == nav::CurbAnchor::State::kAnchored;
          }
        } else {
          // The line is out of view (a shadow, a parked bicycle) or bends at a corner: keep to
          // the taught segment.
          wanted.angular = tracker.SteerAlongSegment(estimate);
          wanted.linear = speed;
          if (odometry_ok) estimate = reckoner.Anchor(record.guide, false);
        }
      } else if (mode == GuideMode::kBlind) {
        // Node to node on the corrected estimate: the odometer model's predicted drift is in
        // the estimate, so steering it back onto the segment compensates the drift.
        wanted.angular = tracker.SteerAlongSegment(estimate);
        wanted.linear = record.sync.speed;
        if (odometry_ok) estimate = reckoner.Anchor(record.guide, false);
      } else if (mode == GuideMode::kTurning) {
        wanted = {};
        sync.HoldSpeed(std::max(0.0, odometry.velocity.linear));
      }
      // v ≤ √(2·a·room): the speed it stops from within `room` m at the arrival deceleration;
      // a cap is also the speed sync's, so its ramp goes on from there.
      const auto stopping_speed = [&](double room) {
        return std::sqrt(2.0 * options_.arrival_deceleration * std::max(0.0, room));
      };
      const auto cap_speed = [&](double cap) {
        if (wanted.linear > cap) {
          wanted.linear = cap;
          sync.HoldSpeed(cap);
        }
      };
      const bool driving = mode == GuideMode::kCurb || mode == GuideMode::kBlind;
      // Where the robot must stand at the segment's end (a turn in place, the end node), it
      // comes in at a speed it can stop from there.
      if (driving &&
          (tracker.TurnAtEnd() || tracker.segment() + 2 >= static_cast<int>(map_.planned.size()))) {
        cap_speed(
            std::max(options_.arrival_creep_speed, stopping_speed(tracker.Remaining(estimate))));
      }
      // A blocking obstacle ahead: the robot comes in at a speed it can stop from before the
      // stereo's ground band begins (obstacles.near), so that, if it must wait, it still sees
      // what it waits for. Stopping inside the band's near end, the camera saw the sidewalk
      // clear and drove on into the collision monitor: a robot doing 1.14 m/s behind a
      // person the sonars misjudged (rear transducer 12 dead) stopped 0.9 m from a barrier.
      if (driving && blocking_ahead) {
        cap_speed(stopping_speed(*blocking_ahead - options_.obstacles.near));
      }
      // Steering fades out with speed: a waiting robot does not swing round on the spot.
      if (driving) {
        wanted.angular *= std::min(1.0, wanted.linear / options_.steer_full_speed);
      }
    }
    record.mode = mode;
    record.avoidance = plan;
    record.estimate = estimate;
    record.anchored = anchored;
    record.segment = tracker.segment();
    if (mode == GuideMode::kArrived) {
      (void)drive_.Command({});
      result.completed = true;
      log(fmt::format("arrived at the end node ({:.1f} m driven)", odometry.distance));
      if (observer) observer(record);
      ++result.cycles;
      break;
    }

    // Safety gate, then the drive. (An obstacle stage, issue 11, acts on `wanted` here.)
    // Before the rear array's first round, the start counts as its last reading.
    const nav::SafetySupervisor::Verdict verdict =
        supervisor.Gate(wanted, clock_.Now(), frame ? last_frame_stamp : std::nullopt, odometry,
                        NewestRearReading(scan, options_.sync).value_or(t0));
    if (verdict.stopped) {
      record.stop_reason = verdict.reason;
      if (verdict.reason != last_stop) {
        log("safety stop: " + verdict.reason);
        ++result.safety_stops;
      }
      sync.HoldSpeed(0.0);
    } else if (!last_stop.empty()) {
      log("safety: clear (" + last_stop + " over), going on");
      sync.StartOff(record.time);
    }
    last_stop = verdict.reason;
    // The collision monitor overrides every other command (close range: the front sonars).
    const nav::CollisionVerdict collision = monitor_gate(
        verdict.command, scan, odometry_ok ? odometry.velocity.linear : record.sync.speed);
    if (collision.zone == nav::CollisionZone::kStop) sync.HoldSpeed(0.0);
    // Held by the monitor as long as a blocked sidewalk may be waited at: something stands
    // still in front (a wall, a curb across the way); stop with the reason instead of
    // waiting out max_time in silence.
    if (collision.zone == nav::CollisionZone::kStop) {
      if (monitor_stop_since < 0.0) monitor_stop_since = record.time;
      if (record.time - monitor_stop_since > options_.blocked_timeout) {
        result.reason =
            fmt::format("stopped by the collision monitor for {:.0f} s: {} at {:.2f} m",
                        options_.blocked_timeout, collision.source, collision.nearest_ahead);
        log(result.reason);
        (void)drive_.Command({});
        break;
      }
    } else {
      monitor_stop_since = -1.0;
    }
    record.collision = collision.zone;
    record.nearest_ahead = collision.nearest_ahead;
    record.sent = collision.command;
    if (Status s = drive_.Command(record.sent); !s) log("drive refused: " + s.error().message);
    if (observer) observer(record);
    ++result.cycles;
    // Until the next cycle, the monitor runs on each firing; it can only stop the robot.
    double waited = 0.0;
    while (waited < options_.cycle_period - 1e-9) {
      const double step = std::min(options_.monitor_period, options_.cycle_period - waited);
      advance(step);
      waited += step;
      if (waited >= options_.cycle_period - 1e-9) break;
      const robot::Odometry now = drive_.ReadOdometry();
      const nav::CollisionVerdict between = monitor_gate(
          record.sent, sonar_.Read(), Finite(now) ? now.velocity.linear : record.sent.linear);
      if (between.zone == nav::CollisionZone::kStop && !record.sent.emergency_stop &&
          (record.sent.linear != 0.0 || record.sent.angular != 0.0)) {
        record.sent = between.command;
        sync.HoldSpeed(0.0);
        if (Status s = drive_.Command(record.sent); !s) {
          log("drive refused: " + s.error().message);
        }
      }
    }
  }
  (void)drive_.Command({});
  odometry = drive_.ReadOdometry();
  result.sim_time = clock_.Now() - t0;
  result.distance = odometry.distance;
  result.end_estimate = estimate;
  if (!result.completed && result.reason.empty()) {
    result.reason = fmt::format("not at the end node after {:.0f} s (segment {} of {})",
                                options_.max_time, tracker.segment() + 1, map_.planned.size() - 1);
  }
  return result;
}

}  // namespace omniguide::mission
