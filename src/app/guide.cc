#include "app/guide.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "app/guide_metrics.h"
#include "app/mission_setup.h"
#include "app/support.h"
#include "omniguide/core/text_io.h"
#include "omniguide/core/units.h"
#include "omniguide/mission/guide.h"
#include "omniguide/nav/path_map.h"
#include "omniguide/report/error_figure.h"
#include "omniguide/report/map_figure.h"
#include "omniguide/sim/clearance.h"
#include "omniguide/sim/simulator.h"

namespace omniguide::app {
namespace {

using Json = nlohmann::ordered_json;

// m from an obstacle's centre to its farthest point on the ground (a box's half diagonal, a
// cylinder's radius and a little: what the truth checks treat as its extent).
double HorizontalReach(const sim::Obstacle& o) { return 0.5 * o.size.head<2>().norm(); }

// The first line (comments and blank lines aside) where two camera.yaml texts differ.
std::optional<std::string> CameraDifference(const std::string& taught, const std::string& now) {
  const auto lines = [](const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) line.erase(hash);
      while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) {
        line.pop_back();
      }
      if (!line.empty()) out.push_back(line);
    }
    return out;
  };
  const std::vector<std::string> a = lines(taught), b = lines(now);
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const std::string x = i < a.size() ? a[i] : "(nothing)";
    const std::string y = i < b.size() ? b[i] : "(nothing)";
    if (x != y) return "taught with '" + x + "', now '" + y + "'";
  }
  return std::nullopt;
}

bool SameWorldFile(const std::string& a, const std::string& b) {
  std::error_code ec1, ec2;
  const auto ca = std::filesystem::weakly_canonical(a, ec1);
  const auto cb = std::filesystem::weakly_canonical(b, ec2);
  if (!ec1 && !ec2 && ca == cb) return true;
  return std::filesystem::path(a).filename() == std::filesystem::path(b).filename();
}

}  // namespace

int RunGuide(const GuideArgs& args, std::ostream& out, std::ostream& err) {
  const auto wall_start = std::chrono::steady_clock::now();
  Expected<MissionInputs> inputs = LoadMissionInputs(args.world_path, args.camera_path,
                                                     args.odometer_data, args.calibration_path);
  if (!inputs) return FailMission(err, inputs.error());
  // A map that cannot be read is bad input to this verb, whatever the reason (exit 2).
  Expected<nav::PathMap> loaded = nav::LoadMap(args.map_path);
  if (!loaded) return FailMission(err, Error::InvalidInput(loaded.error().message));
  const nav::PathMap& map = *loaded;
  if (map.planned.size() < 2) {
    return FailMission(
        err, Error::InvalidInput(args.map_path + ": planned: no planned nodes (T); teach with "
                                                 "`omniguide learn`, which plans the path"));
  }
  if (!map.camera_yaml.empty()) {
    if (const std::optional<std::string> diff =
            CameraDifference(map.camera_yaml, inputs->camera_yaml)) {
      err << "omniguide: warning: " << args.map_path << " was taught with another camera than "
          << inputs->camera_path << ": " << *diff << "\n";
    }
  }
  if (!map.world.empty() && !SameWorldFile(map.world, args.world_path)) {
    err << "omniguide: warning: " << args.map_path << " was taught in " << map.world
        << ", guiding in " << args.world_path << "\n";
  }
  if (Status s = MakeDirectory(args.figures); !s) return FailMission(err, s.error());
  const sim::World& world = inputs->world;
  const std::uint64_t seed = args.seed ? *args.seed : map.seed.value_or(world.seed) + 100;

  sim::SimulatorOptions sim_options;
  sim_options.render.threads = args.threads;
  sim_options.guided_person = true;
  sim_options.start_pose = args.start_offset;
  sim_options.sonar.front_polling = robot::GuideFrontPolling();
  Expected<std::unique_ptr<sim::Simulator>> created =
      sim::Simulator::Create(world, inputs->camera, sim_options, seed);
  if (!created) return FailMission(err, created.error());
  sim::Simulator& sim = **created;
  const sim::Scene& scene = sim.scene();

  mission::GuideOptions options;
  options.follower.set_distance = map.set_distance;
  options.sidewalk_width = world.route.width;  // a real robot is told it (the map has no width)
  options.max_time = args.max_time;
  options.safety.max_sonar_age = 1.0;
  mission::GuideMission mission(sim.camera(), sim.drive(), sim.sonar(), sim.clock(),
                                inputs->perception_camera, inputs->odometer.model, map, options);

  const bool show_progress = args.progress && isatty(STDERR_FILENO);
  RouteTruth route_truth(scene, world);
  const std::vector<Eigen::Vector2d>& taught = map.truth_path;
  std::size_t hint = 0;

  // Per-cycle truth for the summary and the figures.
  std::vector<GuideSample> samples;
  std::vector<double> curb_lateral;
  double blind_lateral_max = 0.0;
  std::string trace =
      "time_s,mode,segment,estimate_x,estimate_y,estimate_yaw,anchored,true_x,true_y,true_yaw,"
      "lateral_error,guide_found,guide_gamma,guide_distance,gap_m,region,command,target_mps,"
      "speed_mps,person_x,person_y,person_gap_true_m,person_speed_mps,person_activity,"
      "curb_clearance_m,stop,person_speed_estimated_mps,person_leg_gap_true_m\n";
  double next_progress = 0.0;
  int empty_frames = 0, empty_frames_blocking = 0, mat_frames = 0, mat_frames_blocking = 0;
  const auto observe = [&](const mission::GuideCycle& r) {
    const Pose2& pose = sim.true_pose();
    route_truth.ObserveBody(pose);
    const double lateral =
        taught.size() >= 2 ? DistanceToPath(taught, pose.translation(), hint) : 0.0;
    const sim::RouteLocation at = scene.route().Locate(pose.translation());
    if (r.mode == mission::GuideMode::kCurb && route_truth.StraightCurbAt(at.s)) {
      curb_lateral.push_back(lateral);
    }
    if (r.mode == mission::GuideMode::kBlind)
      blind_lateral_max = std::max(blind_lateral_max, lateral);
    const sim::GuidedPersonModel& person = *sim.guided_person();
    const bool walking = person.activity() == sim::PersonActivity::kWalking;
    GuideSample sample;
    sample.time = r.time;
    sample.gap_measured = r.sync.gap.value_or(std::nan(""));
    sample.gap_true = person.gap();
    sample.robot_speed = r.odometry.velocity.linear;
    sample.person_speed = person.speed();
    sample.target_speed = r.sync.target_speed;
    sample.lateral = lateral;
    sample.region = r.sync.region;
    sample.person_walking = walking;
    sample.person_paused = person.activity() == sim::PersonActivity::kPaused;
    sample.waiting = r.sync.waiting;
    sample.region_changed = r.sync.region_changed;
    sample.mode = r.mode;
    sample.position = pose.translation();
    samples.push_back(sample);
    // Detection against the truth (issue 11: a blocking obstacle on < 0.5 % of the frames
    // with nothing on the sidewalk; flat vs blocking right on ≥ 99 %): a frame is empty when
    // nothing present stands within 0.5–4.5 m ahead on the sidewalk, a mat frame when only
    // mats do.
    if (r.obstacles_checked) {
      bool blocking = false;
      for (const vision::DetectedObstacle& d : r.obstacles) blocking = blocking || d.blocking;
      const sim::DynamicState now =
          sim.DynamicAt(pose, sim.time(), sim.drive().ReadOdometry().distance, /*live=*/true);
      const auto ahead = [&](const Eigen::Vector2d& p, double reach) {
        const Eigen::Vector2d local = pose.inverse() * p;
        return local.x() > 0.5 - reach && local.x() < 4.5 + reach &&
               std::abs(local.y()) < 0.5 * world.route.width + 1.0 + reach;
      };
      bool standing = false, mat = false;
      for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
        const sim::Obstacle& o = world.obstacles[i];
        if (!now.ObstaclePresent(static_cast<int>(i))) continue;
        if (!ahead(o.position, HorizontalReach(o))) continue;
        (o.type == sim::ObstacleType::kMat ? mat : standing) = true;
      }
      for (const sim::VerticalCylinder& solid : now.pedestrians) {
        standing = standing || ahead(solid.centre.cast<double>(), solid.radius);
      }
      if (!standing && !mat) {
        ++empty_frames;
        empty_frames_blocking += blocking;
      } else if (!standing) {
        ++mat_frames;
        mat_frames_blocking += blocking;
      }
    }
    if (!args.trace.empty()) {
      const Eigen::Vector2d pp = person.position();
      trace += fmt::format(
          "{:.2f},{},{},{:.5f},{:.5f},{:.6f},{},{:.5f},{:.5f},{:.6f},{:.4f},{},{:.6f},{:.5f},{},{},"
          "{},{:.3f},{:.3f},{:.4f},{:.4f},{:.4f},{:.3f},{},{:.4f},{},{:.3f},{:.4f}\n",
          r.time, ToString(r.mode), r.segment, r.estimate.x, r.estimate.y, r.estimate.yaw,
          r.anchored ? 1 : 0, pose.x, pose.y, pose.yaw, lateral, r.guide.found ? 1 : 0,
          r.guide.gamma, r.guide.distance, r.sync.gap ? fmt::format("{:.3f}", *r.sync.gap) : "",
          nav::ToString(r.sync.region), nav::ToString(r.sync.command), r.sync.target_speed,
          r.sync.speed, pp.x(), pp.y(), person.gap(), person.speed(),
          sim::ToString(person.activity()), route_truth.curb_clearance(), r.stop_reason,
          r.sync.person_speed, person.LegGap(pose));
    }
    if (show_progress && r.time >= next_progress) {
      err << fmt::format(
                 "\r  t {:6.1f} s  {:6.1f} m  {:<8} segment {:3}/{}  gap {:4.2f} m {:<8} "
                 "{:4.2f} m/s   ",
                 r.time, r.odometry.distance, ToString(r.mode), r.segment + 1,
                 map.planned.size() - 1, r.sync.gap.value_or(0.0), nav::ToString(r.sync.region),
                 r.odometry.velocity.linear)
          << std::flush;
      next_progress = r.time + 1.0;
    }
  };
  // Obstacle clearances from the truth, every simulator step: the robot's footprint to what
  // stands on the sidewalk (not mats, which it drives over, nor overhangs, which it passes
  // under), the guided person's body (a 0.25 m disc) to all but mats (an overhang below 1.9 m
  // is at their head), both to other pedestrians' bodies.
  // The same per obstacle and pedestrian (in the world file's order), for the scenario table.
  // A contact is a clearance of 0 (the footprint touches it).
  constexpr double kPersonHalfWidth = 0.25, kPersonHeadroom = 1.9;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double min_obstacle_clearance = kInf;
  double min_person_obstacle_clearance = kInf;
  std::vector<double> robot_clearance_of(world.obstacles.size(), kInf),
      person_clearance_of(world.obstacles.size(), kInf);
  std::vector<double> robot_clearance_of_pedestrian(world.pedestrians.size(), kInf),
      person_clearance_of_pedestrian(world.pedestrians.size(), kInf);
  bool person_left_sidewalk = false;
  const auto observe_obstacles = [&] {
    const Eigen::Vector2d person = sim.guided_person()->position();
    // The person's centre off the sidewalk (beyond the curb's edge or the far edge).
    if (std::abs(scene.route().Locate(person).lateral) > 0.5 * world.route.width) {
      person_left_sidewalk = true;
    }
    if (world.obstacles.empty() && world.pedestrians.empty()) return;
    const Pose2& pose = sim.true_pose();
    const sim::DynamicState now =
        sim.DynamicAt(pose, sim.time(), sim.drive().ReadOdometry().distance,
                      /*live=*/true);
    const auto footprint = sim::RobotFootprint(pose);
    for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
      const sim::Obstacle& o = world.obstacles[i];
      if (!now.ObstaclePresent(static_cast<int>(i)) || o.type == sim::ObstacleType::kMat) continue;
      if (o.type != sim::ObstacleType::kOverhang) {
        robot_clearance_of[i] =
            std::min(robot_clearance_of[i], sim::FootprintClearance(footprint, o));
        min_obstacle_clearance = std::min(min_obstacle_clearance, robot_clearance_of[i]);
      }
      if (o.type != sim::ObstacleType::kOverhang || o.bottom < kPersonHeadroom) {
        person_clearance_of[i] =
            std::min(person_clearance_of[i], sim::DiscClearance(person, kPersonHalfWidth, o));
        min_person_obstacle_clearance =
            std::min(min_person_obstacle_clearance, person_clearance_of[i]);
      }
    }
    for (std::size_t k = 0; k < now.pedestrians.size(); ++k) {
      const sim::VerticalCylinder& solid = now.pedestrians[k];
      const auto who = static_cast<std::size_t>(now.pedestrian_of[k]);
      const Eigen::Vector2d centre = solid.centre.cast<double>();
      const double robot_clear = sim::FootprintDiscClearance(footprint, centre, solid.radius);
      const double person_clear =
          std::max(0.0, (centre - person).norm() - solid.radius - kPersonHalfWidth);
      min_obstacle_clearance = std::min(min_obstacle_clearance, robot_clear);
      min_person_obstacle_clearance = std::min(min_person_obstacle_clearance, person_clear);
      if (who < world.pedestrians.size()) {
        robot_clearance_of_pedestrian[who] =
            std::min(robot_clearance_of_pedestrian[who], robot_clear);
        person_clearance_of_pedestrian[who] =
            std::min(person_clearance_of_pedestrian[who], person_clear);
      }
    }
  };
  // The robot's and the person's true tracks (every 0.1 s), for the avoidance figures.
  std::vector<Eigen::Vector2d> robot_track, person_track;
  int track_step = 0;
  const auto advance = [&](double dt) {
    const int steps = std::max(1, static_cast<int>(std::lround(dt / sim_options.time_step)));
    for (int k = 0; k < steps; ++k) {
      sim.Step();
      observe_obstacles();
      if (track_step++ % 10 == 0) {
        robot_track.push_back(sim.true_pose().translation());
        person_track.push_back(sim.guided_person()->position());
      }
    }
  };
  Expected<mission::GuideResult> guided = mission.Run(advance, observe);
  if (show_progress) err << "\n";
  if (!guided) return FailMission(err, guided.error());
  const mission::GuideResult& result = *guided;
  if (!args.trace.empty()) {
    if (Status s = WriteFileAtomically(args.trace, trace); !s) return FailMission(err, s.error());
  }

  // Speed synchronisation, from the truth: the share of walking time in the middle region,
  // how fast the robot stopped after the person did, chatter, accelerations.
  const SpeedSyncFigures sync = MeasureSpeedSync(samples);
  // Recovery from an off-start: the distance driven until the lateral error stays under 5 cm.
  const double settle_distance = StartSettleDistance(samples);
  const double arrival_error =
      taught.empty() ? std::nan("") : (sim.true_pose().translation() - taught.back()).norm();
  const double rms = curb_lateral.empty()
                         ? 0.0
                         : std::sqrt(std::accumulate(curb_lateral.begin(), curb_lateral.end(), 0.0,
                                                     [](double a, double b) { return a + b * b; }) /
                                     curb_lateral.size());
  const double minutes = std::max(result.sim_time / 60.0, 1e-9);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  // Per obstacle: once the robot's axle has passed its far side (along the route), the
  // distance driven until the robot is back within 5 cm of the taught path (issue 11's
  // "back within 5 cm ≤ 4 m after passing"); null if it never came back.
  constexpr double kBackWithin = 0.05;
  std::vector<double> back_after(world.obstacles.size(), std::nan(""));
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const sim::Obstacle& o = world.obstacles[i];
    const double far_side = scene.route().Locate(o.position).s + HorizontalReach(o);
    double driven = 0.0;
    bool passed = false;
    for (std::size_t k = 1; k < samples.size(); ++k) {
      if (!passed) {
        passed = scene.route().Locate(samples[k].position).s > far_side;
        continue;
      }
      driven += (samples[k].position - samples[k - 1].position).norm();
      if (samples[k].lateral <= kBackWithin) {
        back_after[i] = driven;
        break;
      }
    }
  }

  if (!args.figures.empty()) {
    const auto write = [&](const std::string& name, const cv::Mat& image) -> Status {
      return support::WriteImage((std::filesystem::path(args.figures) / name).string(), image);
    };
    report::MapFigureScene picture = route_truth.FigureScene();
    report::MapPath taught_path{taught, cv::Scalar(200, 160, 60), 3, "taught path (teach truth)"};
    report::MapPath guided_path{{}, cv::Scalar(30, 30, 30), 1, "guided path (truth)"};
    for (const GuideSample& s : samples) guided_path.points.push_back(s.position);
    picture.paths = {taught_path, guided_path};
    report::MapFigureOptions fig;
    fig.title = fmt::format("guided: lateral RMS {:.1f} cm on curb, arrival {:.2f} m", 100.0 * rms,
                            arrival_error);
    if (Status s = write("guide_path.png", report::RenderMapFigure(map.planned, picture, fig));
        !s) {
      return FailMission(err, s.error());
    }
    // Each avoidance, top-down (world frame = the map frame of a run started on the taught
    // start): the tracks, the obstacles' truth, the measured near face O_R–O_L, AP₁, AP₂, the
    // pass point and where it went next, the sidewalk's edges and the curb, 3 m around.
    for (std::size_t k = 0; k < result.avoidances.size(); ++k) {
      const nav::AvoidancePlan& plan = result.avoidances[k];
      const Eigen::Vector2d centre = 0.5 * (plan.o_left + plan.o_right);
      const double half = 3.0;
      const auto inside = [&](const Eigen::Vector2d& p) {
        return (p - centre).cwiseAbs().maxCoeff() <= half;
      };
      // Polylines cut to the window (sampled every 5 cm).
      const auto clip = [&](const std::vector<std::vector<Eigen::Vector2d>>& lines) {
        std::vector<std::vector<Eigen::Vector2d>> out;
        for (const auto& line : lines) {
          std::vector<Eigen::Vector2d> run;
          for (std::size_t i = 0; i + 1 < line.size(); ++i) {
            const double length = (line[i + 1] - line[i]).norm();
            const int n = std::max(1, static_cast<int>(length / 0.05));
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
      };
      report::MapFigureScene scene;
      scene.outlines = clip(route_truth.FigureScene().outlines);
      scene.curbs = clip(route_truth.FigureScene().curbs);
      const auto add = [&](const std::vector<Eigen::Vector2d>& points, const cv::Scalar& colour,
                           int thickness, const std::string& label) {
        for (const auto& run : clip({points})) {
          scene.paths.push_back({run, colour, thickness, label});
        }
      };
      add(person_track, cv::Scalar(200, 120, 0), 4, "person (truth)");
      add(robot_track, cv::Scalar(40, 40, 40), 1, "robot (truth)");
      for (const sim::Obstacle& o : world.obstacles) {
        if (o.type == sim::ObstacleType::kMat) continue;
        std::vector<Eigen::Vector2d> outline;
        if (o.type == sim::ObstacleType::kCylinder) {
          for (int a = 0; a <= 24; ++a) {
            outline.push_back(o.position +
                              0.5 * o.size.x() *
                                  Eigen::Vector2d(std::cos(a * kPi / 12), std::sin(a * kPi / 12)));
          }
        } else {
          const Eigen::Rotation2Dd r(o.yaw);
          for (const auto& c :
               {Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1), Eigen::Vector2d(-1, -1),
                Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 1)}) {
            outline.push_back(o.position + r * (0.5 * o.size.head<2>().cwiseProduct(c)));
          }
        }
        add(outline, cv::Scalar(0, 140, 255), 2, "obstacle (truth)");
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
      report::MapFigureOptions avoid_fig;
      avoid_fig.title =
          fmt::format("avoidance {}: passed on the {}", k + 1, nav::ToString(plan.side));
      avoid_fig.margin_m = 0.3;
      std::vector<nav::PathNode> nodes;
      for (const nav::PathNode& n : map.planned) {
        if (inside(n.position)) nodes.push_back(n);
      }
      if (Status s = write(fmt::format("avoidance_{}.png", k + 1),
                           report::RenderMapFigure(nodes, scene, avoid_fig));
          !s) {
        return FailMission(err, s.error());
      }
    }
    const nav::SpeedSyncOptions& so = options.sync;
    report::ErrorSeries measured{"gap d (speed sync filter)", {200, 90, 20}, {}, {}};
    report::ErrorSeries body{"person's body (truth)", {150, 150, 150}, {}, {}};
    report::ErrorSeries robot_speed{"robot speed", {30, 30, 30}, {}, {}};
    report::ErrorSeries person_speed{"person speed (truth)", {60, 160, 60}, {}, {}};
    report::ErrorSeries target{"speed sync target", {200, 90, 20}, {}, {}};
    for (const GuideSample& s : samples) {
      measured.x.push_back(s.time);
      measured.y.push_back(s.gap_measured);
      body.x.push_back(s.time);
      body.y.push_back(s.gap_true);
      robot_speed.x.push_back(s.time);
      robot_speed.y.push_back(s.robot_speed);
      person_speed.x.push_back(s.time);
      person_speed.y.push_back(s.person_speed);
      target.x.push_back(s.time);
      target.y.push_back(s.target_speed);
    }
    report::ErrorFigureOptions gap_figure;
    gap_figure.width_px = 1400;
    gap_figure.title =
        fmt::format("gap to the person: middle {:.0f} % of walking time, {:.1f} region changes/min",
                    100.0 * sync.middle_fraction(), sync.region_changes / minutes);
    gap_figure.x_label = "time (s)";
    gap_figure.y_label = "gap (m) from the robot's rear";
    gap_figure.y_max = so.too_far_above + 0.8;
    gap_figure.bands = {{0.0, so.near_below, {225, 235, 255}, "near: accelerate"},
                        {so.near_below, so.far_above, {225, 250, 225}, "middle: default"},
                        {so.far_above, so.too_far_above, {215, 240, 250}, "far: slow down"},
                        {so.too_far_above, gap_figure.y_max, {220, 220, 245}, "too far: stop"}};
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (!samples[i].region_changed) continue;
      gap_figure.marks.push_back(
          {samples[i].time,
           {90, 40, 160},
           nav::ToString(samples[i].waiting ? nav::SyncCommand::kStop
                                            : nav::CommandFor(samples[i].region))});
    }
    if (Status s = write("guide_gap.png", report::RenderErrorFigure({body, measured}, gap_figure));
        !s) {
      return FailMission(err, s.error());
    }
    report::ErrorFigureOptions speed_figure;
    speed_figure.width_px = 1400;
    speed_figure.title = "speed profile";
    speed_figure.x_label = "time (s)";
    speed_figure.y_label = "speed (m/s)";
    if (Status s = write("guide_speed.png", report::RenderErrorFigure(
                                                {target, person_speed, robot_speed}, speed_figure));
        !s) {
      return FailMission(err, s.error());
    }
  }

  const auto finite_or_null = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  Json per_obstacle = Json::array(), per_pedestrian = Json::array();
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const sim::Obstacle& o = world.obstacles[i];
    per_obstacle.push_back({{"type", sim::ToString(o.type)},
                            {"position", {o.position.x(), o.position.y()}},
                            {"robot_clearance_m", finite_or_null(robot_clearance_of[i])},
                            {"person_clearance_m", finite_or_null(person_clearance_of[i])},
                            {"back_within_5cm_after_m", finite_or_null(back_after[i])}});
  }
  for (std::size_t j = 0; j < world.pedestrians.size(); ++j) {
    per_pedestrian.push_back(
        {{"path_start",
          {world.pedestrians[j].path.front().x(), world.pedestrians[j].path.front().y()}},
         {"robot_clearance_m", finite_or_null(robot_clearance_of_pedestrian[j])},
         {"person_clearance_m", finite_or_null(person_clearance_of_pedestrian[j])}});
  }
  const Json summary = {
      {"version", 1},
      {"world", args.world_path},
      {"map", args.map_path},
      {"seed", seed},
      {"completed", result.completed},
      {"reason", result.reason},
      {"distance_m", result.distance},
      {"arrival_error_m", arrival_error},
      {"lateral_error_rms_m", rms},
      {"lateral_error_p95_m", Percentile(curb_lateral, 0.95)},
      {"lateral_samples", curb_lateral.size()},
      {"blind_lateral_error_max_m", blind_lateral_max},
      {"start_settle_distance_m", settle_distance},
      {"left_sidewalk", route_truth.left_sidewalk()},
      {"curb_contacts", route_truth.curb_contacts()},
      {"min_curb_clearance_m", route_truth.min_curb_clearance()},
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
      {"min_obstacle_clearance_m",
       std::isfinite(min_obstacle_clearance) ? Json(min_obstacle_clearance) : Json(nullptr)},
      {"min_person_obstacle_clearance_m", std::isfinite(min_person_obstacle_clearance)
                                              ? Json(min_person_obstacle_clearance)
                                              : Json(nullptr)},
      {"person_left_sidewalk", person_left_sidewalk},
      {"empty_frames", empty_frames},
      {"empty_frames_blocking", empty_frames_blocking},
      {"mat_frames", mat_frames},
      {"mat_frames_blocking", mat_frames_blocking},
      {"obstacles", per_obstacle},
      {"pedestrians", per_pedestrian},
      {"wall_s", wall},
      {"sim_s", result.sim_time},
      {"cycles", result.cycles},
      {"log", result.log}};
  if (!args.summary_out.empty()) {
    if (Status s = WriteFileAtomically(args.summary_out, summary.dump(2) + "\n"); !s) {
      return FailMission(err, s.error());
    }
  }
  if (args.json) {
    out << summary.dump(2) << "\n";
  } else {
    out << fmt::format(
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
        result.sim_time, wall, result.sim_time / std::max(wall, 1e-9), arrival_error, rms,
        Percentile(curb_lateral, 0.95), blind_lateral_max, route_truth.curb_contacts(),
        route_truth.min_curb_clearance(), route_truth.left_sidewalk() ? "yes" : "no",
        100.0 * sync.middle_fraction(), sync.gap_max, sync.stop_reaction_max,
        result.person_lost_events, sync.region_changes / minutes, sync.region_changes_max_per_s,
        sync.acceleration_max, sync.deceleration_max, result.safety_stops, result.obstacles_seen,
        result.obstacles_avoided, result.blocked_waits, result.obstacle_stops,
        std::isfinite(min_obstacle_clearance) ? fmt::format("{:.2f} m", min_obstacle_clearance)
                                              : "-",
        std::isfinite(min_person_obstacle_clearance)
            ? fmt::format("{:.2f} m", min_person_obstacle_clearance)
            : "-");
    // The scenario table's rows: each obstacle and pedestrian, from the truth.
    const auto metres = [](double v) {
      return std::isfinite(v) ? fmt::format("{:.2f} m", v) : std::string("-");
    };
    out << fmt::format(
        "detection: a blocking obstacle on {} of {} frames with nothing ahead, on {} of {} "
        "with only a mat\n",
        empty_frames_blocking, empty_frames, mat_frames_blocking, mat_frames);
    if (!world.obstacles.empty() || !world.pedestrians.empty()) {
      out << fmt::format("person off the sidewalk: {}\n", person_left_sidewalk ? "yes" : "no");
    }
    for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
      const sim::Obstacle& o = world.obstacles[i];
      out << fmt::format(
          "  obstacle {} {} at ({:.2f}, {:.2f}): robot {}, person {} clear; back within 5 cm "
          "{} after passing\n",
          i + 1, sim::ToString(o.type), o.position.x(), o.position.y(),
          metres(robot_clearance_of[i]), metres(person_clearance_of[i]), metres(back_after[i]));
    }
    for (std::size_t j = 0; j < world.pedestrians.size(); ++j) {
      const Eigen::Vector2d& from = world.pedestrians[j].path.front();
      out << fmt::format("  pedestrian {} from ({:.2f}, {:.2f}): robot {}, person {} clear\n",
                         j + 1, from.x(), from.y(), metres(robot_clearance_of_pedestrian[j]),
                         metres(person_clearance_of_pedestrian[j]));
    }
    for (const std::string& line : result.log) err << "  " << line << "\n";
  }
  return result.completed ? 0 : 1;
}

}  // namespace omniguide::app
