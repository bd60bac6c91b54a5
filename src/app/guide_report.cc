#include "app/guide_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "omniguide/app/support.h"
#include "omniguide/core/units.h"
#include "omniguide/report/error_figure.h"
#include "omniguide/report/map_figure.h"

namespace omniguide::app {
namespace {

using Polylines = std::vector<std::vector<Eigen::Vector2d>>;

Status WriteFigure(const std::string& dir, const std::string& name, const cv::Mat& image) {
  return support::WriteImage((std::filesystem::path(dir) / name).string(), image);
}

// m either side of an avoidance's obstacle that its figure shows, and the step (m) at which
// polylines are sampled to be cut to that window.
constexpr double kAvoidanceHalfWindow = 3.0, kClipStep = 0.05;

// The polylines' parts inside the square window of half side `half` (m) around `centre`.
Polylines Clip(const Polylines& lines, const Eigen::Vector2d& centre, double half) {
  const auto inside = [&](const Eigen::Vector2d& p) {
    return (p - centre).cwiseAbs().maxCoeff() <= half;
  };
  Polylines out;
  for (const auto& line : lines) {
    std::vector<Eigen::Vector2d> run;
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      const double length = (line[i + 1] - line[i]).norm();
      const int n = std::max(1, static_cast<int>(length / kClipStep));
      for (int j = 0; j <= n; ++j) {
        const Eigen::Vector2d p = line[i] + (line[i + 1] - line[i]) * (double(j) / n);
        if (inside(p)) {
          run.push_back(p);
        } else if (!run.empty()) {
          out.push_back(run);
          run.clear();
        }
      }
    }
    if (run.size() > 1) out.push_back(run);
  }
  return out;
}

// An obstacle's ground outline (a cylinder's circle, a box's rectangle), closed.
std::vector<Eigen::Vector2d> GroundOutline(const sim::Obstacle& o) {
  std::vector<Eigen::Vector2d> outline;
  if (o.type == sim::ObstacleType::kCylinder) {
    for (int a = 0; a <= 24; ++a) {
      outline.push_back(o.position +
                        0.5 * o.size.x() *
                            Eigen::Vector2d(std::cos(a * kPi / 12), std::sin(a * kPi / 12)));
    }
    return outline;
  }
  const Eigen::Rotation2Dd r(o.yaw);
  for (const auto& c : {Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1), Eigen::Vector2d(-1, -1),
                        Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 1)}) {
    outline.push_back(o.position + r * (0.5 * o.size.head<2>().cwiseProduct(c)));
  }
  return outline;
}

// One avoidance, top-down (world frame = the map frame of a run started on the taught start):
// the tracks, the obstacles' truth, the measured near face O_R–O_L, AP₁, AP₂, the pass point
// and where it went next, the sidewalk's edges and the curb, around the obstacle.
cv::Mat AvoidanceFigure(std::size_t k, const nav::AvoidancePlan& plan, const nav::PathMap& map,
                        const sim::World& world, const RouteTruth& route, const GuideTruth& truth) {
  const Eigen::Vector2d centre = 0.5 * (plan.o_left + plan.o_right);
  const double half = kAvoidanceHalfWindow;
  report::MapFigureScene scene;
  scene.outlines = Clip(route.FigureScene().outlines, centre, half);
  scene.curbs = Clip(route.FigureScene().curbs, centre, half);
  const auto add = [&](const std::vector<Eigen::Vector2d>& points, const cv::Scalar& colour,
                       int thickness, const std::string& label) {
    for (const auto& run : Clip({points}, centre, half)) {
      scene.paths.push_back({run, colour, thickness, label});
    }
  };
  add(truth.person_track, cv::Scalar(200, 120, 0), 4, "person (truth)");
  add(truth.robot_track, cv::Scalar(40, 40, 40), 1, "robot (truth)");
  for (const sim::Obstacle& o : world.obstacles) {
    if (o.type != sim::ObstacleType::kMat) {
      add(GroundOutline(o), cv::Scalar(0, 140, 255), 2, "obstacle (truth)");
    }
  }
  add({plan.o_right, plan.o_left}, cv::Scalar(0, 0, 255), 3, "measured near face");
  const auto mark = [&](const Eigen::Vector2d& p, const cv::Scalar& colour,
                        const std::string& label) {
    const double r = 0.08;
    add({p + Eigen::Vector2d(r, 0), p + Eigen::Vector2d(0, r), p + Eigen::Vector2d(-r, 0),
         p + Eigen::Vector2d(0, -r), p + Eigen::Vector2d(r, 0)},
        colour, 2, label);
  };
  mark(plan.ap1, cv::Scalar(255, 0, 255), "AP1");
  mark(plan.ap2, cv::Scalar(255, 0, 128), "AP2");
  mark(plan.pass, cv::Scalar(0, 160, 0), "pass point");
  mark(plan.aim, cv::Scalar(0, 200, 200), plan.aims_past_turn ? "NODE_D+1" : "N_VD");
  report::MapFigureOptions options;
  options.title = fmt::format("avoidance {}: passed on the {}", k + 1, nav::ToString(plan.side));
  options.margin_m = 0.3;
  std::vector<nav::PathNode> nodes;
  for (const nav::PathNode& n : map.planned) {
    if ((n.position - centre).cwiseAbs().maxCoeff() <= half) nodes.push_back(n);
  }
  return report::RenderMapFigure(nodes, scene, options);
}

// The gap to the person against time, over the speed sync's regions, with its region changes.
cv::Mat GapFigure(const GuideTruth& truth, const nav::SpeedSyncOptions& so, double minutes) {
  report::ErrorSeries measured{"gap d (speed sync filter)", {200, 90, 20}, {}, {}};
  report::ErrorSeries body{"person's body (truth)", {150, 150, 150}, {}, {}};
  for (const GuideSample& s : truth.samples) {
    measured.x.push_back(s.time);
    measured.y.push_back(s.gap_measured);
    body.x.push_back(s.time);
    body.y.push_back(s.gap_true);
  }
  report::ErrorFigureOptions figure;
  figure.width_px = 1400;
  figure.title =
      fmt::format("gap to the person: middle {:.0f} % of walking time, {:.1f} region changes/min",
                  100.0 * truth.sync.middle_fraction(), truth.sync.region_changes / minutes);
  figure.x_label = "time (s)";
  figure.y_label = "gap (m) from the robot's rear";
  figure.y_max = so.too_far_above + 0.8;
  figure.bands = {{0.0, so.near_below, {225, 235, 255}, "near: accelerate"},
                  {so.near_below, so.far_above, {225, 250, 225}, "middle: default"},
                  {so.far_above, so.too_far_above, {215, 240, 250}, "far: slow down"},
                  {so.too_far_above, figure.y_max, {220, 220, 245}, "too far: stop"}};
  for (const GuideSample& s : truth.samples) {
    if (!s.region_changed) continue;
    figure.marks.push_back(
        {s.time,
         {90, 40, 160},
         nav::ToString(s.waiting ? nav::SyncCommand::kStop : nav::CommandFor(s.region))});
  }
  return report::RenderErrorFigure({body, measured}, figure);
}

cv::Mat SpeedFigure(const GuideTruth& truth) {
  report::ErrorSeries robot_speed{"robot speed", {30, 30, 30}, {}, {}};
  report::ErrorSeries person_speed{"person speed (truth)", {60, 160, 60}, {}, {}};
  report::ErrorSeries target{"speed sync target", {200, 90, 20}, {}, {}};
  for (const GuideSample& s : truth.samples) {
    robot_speed.x.push_back(s.time);
    robot_speed.y.push_back(s.robot_speed);
    person_speed.x.push_back(s.time);
    person_speed.y.push_back(s.person_speed);
    target.x.push_back(s.time);
    target.y.push_back(s.target_speed);
  }
  report::ErrorFigureOptions figure;
  figure.width_px = 1400;
  figure.title = "speed profile";
  figure.x_label = "time (s)";
  figure.y_label = "speed (m/s)";
  return report::RenderErrorFigure({target, person_speed, robot_speed}, figure);
}

double Minutes(const mission::GuideResult& result) {
  return std::max(result.sim_time / 60.0, 1e-9);
}

std::string Metres(double v) {
  return std::isfinite(v) ? fmt::format("{:.2f} m", v) : std::string("-");
}

}  // namespace

Status WriteGuideFigures(const std::string& dir, const nav::PathMap& map, const sim::World& world,
                         const RouteTruth& route, const GuideTruth& truth,
                         const mission::GuideResult& result,
                         const nav::SpeedSyncOptions& sync_options) {
  report::MapFigureScene picture = route.FigureScene();
  report::MapPath taught_path{map.truth_path, cv::Scalar(200, 160, 60), 3,
                              "taught path (teach truth)"};
  report::MapPath guided_path{{}, cv::Scalar(30, 30, 30), 1, "guided path (truth)"};
  for (const GuideSample& s : truth.samples) guided_path.points.push_back(s.position);
  picture.paths = {taught_path, guided_path};
  report::MapFigureOptions path_options;
  path_options.title = fmt::format("guided: lateral RMS {:.1f} cm on curb, arrival {:.2f} m",
                                   100.0 * truth.lateral_rms, truth.arrival_error);
  if (Status s = WriteFigure(dir, "guide_path.png",
                             report::RenderMapFigure(map.planned, picture, path_options));
      !s) {
    return s;
  }
  for (std::size_t k = 0; k < result.avoidances.size(); ++k) {
    if (Status s = WriteFigure(dir, fmt::format("avoidance_{}.png", k + 1),
                               AvoidanceFigure(k, result.avoidances[k], map, world, route, truth));
        !s) {
      return s;
    }
  }
  if (Status s = WriteFigure(dir, "guide_gap.png", GapFigure(truth, sync_options, Minutes(result)));
      !s) {
    return s;
  }
  return WriteFigure(dir, "guide_speed.png", SpeedFigure(truth));
}

Json GuideSummaryJson(const GuideRunInfo& info, const sim::World& world, const RouteTruth& route,
                      const GuideTruth& truth, const mission::GuideResult& result) {
  Json per_obstacle = Json::array(), per_pedestrian = Json::array();
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const sim::Obstacle& o = world.obstacles[i];
    per_obstacle.push_back({{"type", sim::ToString(o.type)},
                            {"position", {o.position.x(), o.position.y()}},
                            {"robot_clearance_m", FiniteOrNull(truth.robot_clearance_of[i])},
                            {"person_clearance_m", FiniteOrNull(truth.person_clearance_of[i])},
                            {"back_within_5cm_after_m", FiniteOrNull(truth.back_after[i])}});
  }
  for (std::size_t j = 0; j < world.pedestrians.size(); ++j) {
    const Eigen::Vector2d& from = world.pedestrians[j].path.front();
    per_pedestrian.push_back(
        {{"path_start", {from.x(), from.y()}},
         {"robot_clearance_m", FiniteOrNull(truth.robot_clearance_of_pedestrian[j])},
         {"person_clearance_m", FiniteOrNull(truth.person_clearance_of_pedestrian[j])}});
  }
  const SpeedSyncFigures& sync = truth.sync;
  const double minutes = Minutes(result);
  return {{"version", 1},
          {"world", info.world_path},
          {"map", info.map_path},
          {"seed", info.seed},
          {"completed", result.completed},
          {"reason", result.reason},
          {"distance_m", result.distance},
          {"arrival_error_m", truth.arrival_error},
          {"lateral_error_rms_m", truth.lateral_rms},
          {"lateral_error_p95_m", truth.lateral_p95},
          {"lateral_samples", truth.curb_lateral.size()},
          {"blind_lateral_error_max_m", truth.blind_lateral_max},
          {"start_settle_distance_m", truth.start_settle_distance},
          {"left_sidewalk", route.left_sidewalk()},
          {"curb_contacts", route.curb_contacts()},
          {"min_curb_clearance_m", route.min_curb_clearance()},
          {"gap_middle_fraction", sync.middle_fraction()},
          {"gap_max_m", sync.gap_max},
          {"gap_max_estimated_m", sync.gap_max_estimated},
          {"stop_reaction_max_s", sync.stop_reaction_max},
          {"person_lost_events", result.person_lost_events},
          {"region_changes_per_min", sync.region_changes / minutes},
          {"region_changes_max_per_s", sync.region_changes_max_per_s},
          {"acceleration_max_mps2", sync.acceleration_max},
          {"deceleration_max_mps2", sync.deceleration_max},
          {"safety_stops", result.safety_stops},
          {"obstacles_seen", result.obstacles_seen},
          {"obstacles_avoided", result.obstacles_avoided},
          {"obstacle_stops", result.obstacle_stops},
          {"blocked_waits", result.blocked_waits},
          {"min_obstacle_clearance_m", FiniteOrNull(truth.min_obstacle_clearance)},
          {"min_person_obstacle_clearance_m", FiniteOrNull(truth.min_person_obstacle_clearance)},
          {"person_left_sidewalk", truth.person_left_sidewalk},
          {"empty_frames", truth.empty_frames},
          {"empty_frames_blocking", truth.empty_frames_blocking},
          {"mat_frames", truth.mat_frames},
          {"mat_frames_blocking", truth.mat_frames_blocking},
          {"obstacles", per_obstacle},
          {"pedestrians", per_pedestrian},
          {"wall_s", info.wall_s},
          {"sim_s", result.sim_time},
          {"cycles", result.cycles},
          {"log", result.log}};
}

std::string GuideSummaryText(const GuideRunInfo& info, const sim::World& world,
                             const RouteTruth& route, const GuideTruth& truth,
                             const mission::GuideResult& result) {
  const SpeedSyncFigures& sync = truth.sync;
  const double wall = info.wall_s;
  std::string text = fmt::format(
      "{}: {:.1f} m in {:.0f} s simulated ({:.1f} s wall, {:.1f}x real time)\n"
      "arrival: {:.3f} m from the taught end; lateral error on curb stretches RMS {:.3f} m, "
      "p95 {:.3f} m; blind max {:.3f} m\n"
      "curb: {} contacts, min clearance {:.2f} m; left the sidewalk: {}\n"
      "person: middle region {:.0f} % of walking time, gap max {:.2f} m, stop reaction max "
      "{:.2f} s, lost {} times; {:.1f} region changes/min (max {} in 1 s)\n"
      "drive: acceleration max {:.2f} m/s^2, deceleration max {:.2f} m/s^2; {} safety stops\n"
      "obstacles: {} seen, {} stepped around, {} blocked waits, {} collision-monitor stops; "
      "closest robot {}, person {}\n",
      result.completed ? "arrived" : "NOT arrived (" + result.reason + ")", result.distance,
      result.sim_time, wall, result.sim_time / std::max(wall, 1e-9), truth.arrival_error,
      truth.lateral_rms, truth.lateral_p95, truth.blind_lateral_max, route.curb_contacts(),
      route.min_curb_clearance(), route.left_sidewalk() ? "yes" : "no",
      100.0 * sync.middle_fraction(), sync.gap_max, sync.stop_reaction_max,
      result.person_lost_events, sync.region_changes / Minutes(result),
      sync.region_changes_max_per_s, sync.acceleration_max, sync.deceleration_max,
      result.safety_stops, result.obstacles_seen, result.obstacles_avoided, result.blocked_waits,
      result.obstacle_stops, Metres(truth.min_obstacle_clearance),
      Metres(truth.min_person_obstacle_clearance));
  text += fmt::format(
      "detection: a blocking obstacle on {} of {} frames with nothing ahead, on {} of {} "
      "with only a mat\n",
      truth.empty_frames_blocking, truth.empty_frames, truth.mat_frames_blocking, truth.mat_frames);
  if (!world.obstacles.empty() || !world.pedestrians.empty()) {
    text += fmt::format("person off the sidewalk: {}\n", truth.person_left_sidewalk ? "yes" : "no");
  }
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const sim::Obstacle& o = world.obstacles[i];
    text += fmt::format(
        "  obstacle {} {} at ({:.2f}, {:.2f}): robot {}, person {} clear; back within 5 cm "
        "{} after passing\n",
        i + 1, sim::ToString(o.type), o.position.x(), o.position.y(),
        Metres(truth.robot_clearance_of[i]), Metres(truth.person_clearance_of[i]),
        Metres(truth.back_after[i]));
  }
  for (std::size_t j = 0; j < world.pedestrians.size(); ++j) {
    const Eigen::Vector2d& from = world.pedestrians[j].path.front();
    text += fmt::format("  pedestrian {} from ({:.2f}, {:.2f}): robot {}, person {} clear\n", j + 1,
                        from.x(), from.y(), Metres(truth.robot_clearance_of_pedestrian[j]),
                        Metres(truth.person_clearance_of_pedestrian[j]));
  }
  return text;
}

}  // namespace omniguide::app
