#include "app/guide_truth.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "omniguide/core/statistics.h"
#include "omniguide/sim/clearance.h"

namespace omniguide::app {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The guided person's body: a 0.25 m half-width disc, and the height below which an overhang
// is at their head (m).
constexpr double kPersonHalfWidth = 0.25, kPersonHeadroom = 1.9;
// m: "back on the taught path" after passing an obstacle.
constexpr double kBackWithin = 0.05;
// Detection truth: what stands within this window ahead of the axle (m) and this far beyond
// the sidewalk's half width counts as ahead.
constexpr double kAheadFrom = 0.5, kAheadTo = 4.5, kAheadBeyondSidewalk = 1.0;
// Simulator steps between two points of the true tracks (0.1 s at the 10 ms step).
constexpr int kTrackEvery = 10;

const char* const kTraceHeader =
    "time_s,mode,segment,estimate_x,estimate_y,estimate_yaw,anchored,true_x,true_y,true_yaw,"
    "lateral_error,guide_found,guide_gamma,guide_distance,gap_m,region,command,target_mps,"
    "speed_mps,person_x,person_y,person_gap_true_m,person_speed_mps,person_activity,"
    "curb_clearance_m,stop,person_speed_estimated_mps,person_leg_gap_true_m\n";

}  // namespace

double HorizontalReach(const sim::Obstacle& o) { return 0.5 * o.size.head<2>().norm(); }

GuideRecorder::GuideRecorder(sim::Simulator& sim, const sim::World& world, const nav::PathMap& map,
                             bool trace)
    : sim_(sim),
      world_(world),
      taught_(map.truth_path),
      tracing_(trace),
      route_truth_(sim.scene(), world) {
  truth_.trace = kTraceHeader;
  truth_.min_obstacle_clearance = truth_.min_person_obstacle_clearance = kInf;
  truth_.robot_clearance_of.assign(world.obstacles.size(), kInf);
  truth_.person_clearance_of.assign(world.obstacles.size(), kInf);
  truth_.robot_clearance_of_pedestrian.assign(world.pedestrians.size(), kInf);
  truth_.person_clearance_of_pedestrian.assign(world.pedestrians.size(), kInf);
}

void GuideRecorder::ObserveCycle(const mission::GuideCycle& r) {
  const Pose2& pose = sim_.true_pose();
  route_truth_.ObserveBody(pose);
  const double lateral =
      taught_.size() >= 2 ? DistanceToPath(taught_, pose.translation(), hint_) : 0.0;
  const sim::RouteLocation at = sim_.scene().route().Locate(pose.translation());
  if (r.mode == mission::GuideMode::kCurb && route_truth_.StraightCurbAt(at.s)) {
    truth_.curb_lateral.push_back(lateral);
  }
  if (r.mode == mission::GuideMode::kBlind) {
    truth_.blind_lateral_max = std::max(truth_.blind_lateral_max, lateral);
  }
  const sim::GuidedPersonModel& person = *sim_.guided_person();
  GuideSample sample;
  sample.time = r.time;
  sample.gap_measured = r.sync.gap.value_or(std::nan(""));
  sample.gap_true = person.gap();
  sample.robot_speed = r.odometry.velocity.linear;
  sample.person_speed = person.speed();
  sample.target_speed = r.sync.target_speed;
  sample.lateral = lateral;
  sample.region = r.sync.region;
  sample.person_walking = person.activity() == sim::PersonActivity::kWalking;
  sample.person_paused = person.activity() == sim::PersonActivity::kPaused;
  sample.waiting = r.sync.waiting;
  sample.region_changed = r.sync.region_changed;
  sample.mode = r.mode;
  sample.position = pose.translation();
  truth_.samples.push_back(sample);
  if (r.obstacles_checked) ObserveDetection(r, pose);
  if (tracing_) AppendTrace(r, pose, lateral);
}

void GuideRecorder::ObserveDetection(const mission::GuideCycle& r, const Pose2& pose) {
  // A blocking obstacle should show on few frames with nothing on the sidewalk, and mats
  // should read flat: a frame is empty when nothing present stands within the window ahead
  // on the sidewalk, a mat frame when only mats do.
  bool blocking = false;
  for (const vision::DetectedObstacle& d : r.obstacles) blocking = blocking || d.blocking;
  const sim::DynamicState now =
      sim_.DynamicAt(pose, sim_.time(), sim_.drive().ReadOdometry().distance, /*live=*/true);
  const auto ahead = [&](const Eigen::Vector2d& p, double reach) {
    const Eigen::Vector2d local = pose.inverse() * p;
    return local.x() > kAheadFrom - reach && local.x() < kAheadTo + reach &&
           std::abs(local.y()) < 0.5 * world_.route.width + kAheadBeyondSidewalk + reach;
  };
  bool standing = false, mat = false;
  for (std::size_t i = 0; i < world_.obstacles.size(); ++i) {
    const sim::Obstacle& o = world_.obstacles[i];
    if (!now.ObstaclePresent(static_cast<int>(i))) continue;
    if (!ahead(o.position, HorizontalReach(o))) continue;
    (o.type == sim::ObstacleType::kMat ? mat : standing) = true;
  }
  for (const sim::VerticalCylinder& solid : now.pedestrians) {
    standing = standing || ahead(solid.centre.cast<double>(), solid.radius);
  }
  if (!standing && !mat) {
    ++truth_.empty_frames;
    truth_.empty_frames_blocking += blocking;
  } else if (!standing) {
    ++truth_.mat_frames;
    truth_.mat_frames_blocking += blocking;
  }
}

void GuideRecorder::AppendTrace(const mission::GuideCycle& r, const Pose2& pose, double lateral) {
  const sim::GuidedPersonModel& person = *sim_.guided_person();
  const Eigen::Vector2d pp = person.position();
  truth_.trace += fmt::format(
      "{:.2f},{},{},{:.5f},{:.5f},{:.6f},{},{:.5f},{:.5f},{:.6f},{:.4f},{},{:.6f},{:.5f},{},{},"
      "{},{:.3f},{:.3f},{:.4f},{:.4f},{:.4f},{:.3f},{},{:.4f},{},{:.3f},{:.4f}\n",
      r.time, ToString(r.mode), r.segment, r.T_map_base.x, r.T_map_base.y, r.T_map_base.yaw,
      r.anchored ? 1 : 0, pose.x, pose.y, pose.yaw, lateral, r.guide.found ? 1 : 0, r.guide.gamma,
      r.guide.distance, r.sync.gap ? fmt::format("{:.3f}", *r.sync.gap) : "",
      nav::ToString(r.sync.region), nav::ToString(r.sync.command), r.sync.target_speed,
      r.sync.speed, pp.x(), pp.y(), person.gap(), person.speed(), sim::ToString(person.activity()),
      route_truth_.curb_clearance(), r.stop_reason, r.sync.person_speed, person.LegGap(pose));
}

void GuideRecorder::ObserveStep() {
  const Eigen::Vector2d person = sim_.guided_person()->position();
  // The person's centre off the sidewalk (beyond the curb's edge or the far edge).
  if (std::abs(sim_.scene().route().Locate(person).lateral) > 0.5 * world_.route.width) {
    truth_.person_left_sidewalk = true;
  }
  if (!world_.obstacles.empty() || !world_.pedestrians.empty()) {
    ObserveClearances(sim_.true_pose(), person);
  }
  if (track_step_++ % kTrackEvery == 0) {
    truth_.robot_track.push_back(sim_.true_pose().translation());
    truth_.person_track.push_back(sim_.guided_person()->position());
  }
}

void GuideRecorder::ObserveClearances(const Pose2& pose, const Eigen::Vector2d& person) {
  // The robot's footprint to what stands on the sidewalk (not mats, which it drives over, nor
  // overhangs, which it passes under); the person's body to all but mats (an overhang below
  // the headroom is at their head); both to other pedestrians' bodies. A contact is 0.
  const sim::DynamicState now =
      sim_.DynamicAt(pose, sim_.time(), sim_.drive().ReadOdometry().distance, /*live=*/true);
  const auto footprint = sim::RobotFootprint(pose);
  GuideTruth& t = truth_;
  for (std::size_t i = 0; i < world_.obstacles.size(); ++i) {
    const sim::Obstacle& o = world_.obstacles[i];
    if (!now.ObstaclePresent(static_cast<int>(i)) || o.type == sim::ObstacleType::kMat) continue;
    if (o.type != sim::ObstacleType::kOverhang) {
      t.robot_clearance_of[i] =
          std::min(t.robot_clearance_of[i], sim::FootprintClearance(footprint, o));
      t.min_obstacle_clearance = std::min(t.min_obstacle_clearance, t.robot_clearance_of[i]);
    }
    if (o.type != sim::ObstacleType::kOverhang || o.bottom < kPersonHeadroom) {
      t.person_clearance_of[i] =
          std::min(t.person_clearance_of[i], sim::DiscClearance(person, kPersonHalfWidth, o));
      t.min_person_obstacle_clearance =
          std::min(t.min_person_obstacle_clearance, t.person_clearance_of[i]);
    }
  }
  for (std::size_t k = 0; k < now.pedestrians.size(); ++k) {
    const sim::VerticalCylinder& solid = now.pedestrians[k];
    const auto who = static_cast<std::size_t>(now.pedestrian_of[k]);
    const Eigen::Vector2d centre = solid.centre.cast<double>();
    const double robot_clear = sim::FootprintDiscClearance(footprint, centre, solid.radius);
    const double person_clear =
        std::max(0.0, (centre - person).norm() - solid.radius - kPersonHalfWidth);
    t.min_obstacle_clearance = std::min(t.min_obstacle_clearance, robot_clear);
    t.min_person_obstacle_clearance = std::min(t.min_person_obstacle_clearance, person_clear);
    if (who < world_.pedestrians.size()) {
      t.robot_clearance_of_pedestrian[who] =
          std::min(t.robot_clearance_of_pedestrian[who], robot_clear);
      t.person_clearance_of_pedestrian[who] =
          std::min(t.person_clearance_of_pedestrian[who], person_clear);
    }
  }
}

std::vector<double> GuideRecorder::BackWithinAfter() const {
  const std::vector<GuideSample>& samples = truth_.samples;
  std::vector<double> back_after(world_.obstacles.size(), std::nan(""));
  for (std::size_t i = 0; i < world_.obstacles.size(); ++i) {
    const sim::Obstacle& o = world_.obstacles[i];
    const double far_side = sim_.scene().route().Locate(o.position).s + HorizontalReach(o);
    double driven = 0.0;
    bool passed = false;
    for (std::size_t k = 1; k < samples.size(); ++k) {
      if (!passed) {
        passed = sim_.scene().route().Locate(samples[k].position).s > far_side;
        continue;
      }
      driven += (samples[k].position - samples[k - 1].position).norm();
      if (samples[k].lateral <= kBackWithin) {
        back_after[i] = driven;
        break;
      }
    }
  }
  return back_after;
}

GuideTruth GuideRecorder::Finish() {
  GuideTruth& t = truth_;
  // Speed synchronisation: the share of walking time in the middle region, how fast the robot
  // stopped after the person did, chatter, accelerations. Recovery from an off-start: the
  // distance driven until the lateral error stays under 5 cm.
  t.sync = MeasureSpeedSync(t.samples);
  t.start_settle_distance = StartSettleDistance(t.samples);
  t.arrival_error =
      taught_.empty() ? std::nan("") : (sim_.true_pose().translation() - taught_.back()).norm();
  t.lateral_rms = t.curb_lateral.empty()
                      ? 0.0
                      : std::sqrt(std::accumulate(t.curb_lateral.begin(), t.curb_lateral.end(), 0.0,
                                                  [](double a, double b) { return a + b * b; }) /
                                  t.curb_lateral.size());
  t.lateral_p95 = Percentile(t.curb_lateral, 0.95, PercentileRule::kNearestRank, 0.0);
  t.back_after = BackWithinAfter();
  return t;
}

}  // namespace omniguide::app
