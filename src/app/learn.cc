#include "app/learn.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/mission_setup.h"
#include "app/support.h"
#include "omniguide/calib/odometer_model.h"
#include "omniguide/core/text_io.h"
#include "omniguide/core/units.h"
#include "omniguide/mission/teach.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/report/error_figure.h"
#include "omniguide/report/map_figure.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/vision/hand_detector.h"

namespace omniguide::app {
namespace {

using Json = nlohmann::ordered_json;

// Ground truth the simulator knows and the mission does not.
struct Truth {
  struct Sample {
    double distance;  // odometer distance at the cycle (matches PathNode::travelled)
    Eigen::Vector2d true_position, odometry_position, model_only_position;
  };
  std::vector<Sample> samples;
  std::vector<double> lateral_errors;  // |curb distance − set| on straight curb stretches
};

}  // namespace

int RunLearn(const LearnArgs& args, std::ostream& out, std::ostream& err) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (args.out.empty()) return FailMission(err, Error::InvalidInput("--out map.json is required"));
  Expected<MissionInputs> inputs = LoadMissionInputs(args.world_path, args.camera_path,
                                                     args.odometer_data, args.calibration_path);
  if (!inputs) return FailMission(err, inputs.error());
  const sim::World* world = &inputs->world;
  const calib::OdometerCalibration* odometer = &inputs->odometer;
  if (Status s = MakeDirectory(args.figures); !s) return FailMission(err, s.error());

  sim::SimulatorOptions sim_options;
  sim_options.render.threads = args.threads;
  Expected<std::unique_ptr<sim::Simulator>> created =
      sim::Simulator::Create(*world, inputs->camera, sim_options, args.seed);
  if (!created) return FailMission(err, created.error());
  sim::Simulator& sim = **created;
  const sim::Scene& scene = sim.scene();

  mission::TeachOptions options;
  options.follower.curb_on_right = world->curb.side == sim::CurbSide::kRight;
  options.perception.guide_line.curb_on_right = options.follower.curb_on_right;
  options.follower.set_distance = world->route.start_curb_distance;
  options.max_time = args.max_time;
  options.anchor.enabled = args.curb_anchor;
  mission::TeachMission mission(sim.camera(), sim.drive(), sim.clock(), inputs->perception_camera,
                                odometer->model, options);

  const int steps_per_cycle =
      std::max(1, static_cast<int>(std::lround(options.cycle_period / sim_options.time_step)));
  const bool show_progress = args.progress && isatty(STDERR_FILENO);
  Truth truth;
  RouteTruth route_truth(scene, *world);
  std::optional<double> blind_start_lateral;
  double blind_drift = 0.0;
  std::string trace =
      "time_s,mode,follower,odometry_x,odometry_y,odometry_yaw,model_x,model_y,model_yaw,"
      "corrected_x,corrected_y,corrected_yaw,anchored,true_x,true_y,true_yaw,guide_found,"
      "guide_gamma,guide_distance,curb_ahead,route_s,route_lateral,hand\n";
  double next_progress = 0.0;
  // m along the route to the nearest corner or end: "straight stretch" statistics keep this
  // far from them.
  constexpr double kStraightMargin = 3.0;
  const auto observe = [&](const mission::CycleRecord& r) {
    const Pose2& pose = sim.true_pose();
    truth.samples.push_back({r.odometry.distance, pose.translation(), r.odometry.pose.translation(),
                             r.model_only.translation()});
    const sim::RouteLocation at = scene.route().Locate(pose.translation());
    if (!args.trace.empty()) {
      trace += fmt::format(
          "{:.2f},{},{},{:.5f},{:.5f},{:.6f},{:.5f},{:.5f},{:.6f},{:.5f},{:.5f},{:.6f},{},{:.5f},"
          "{:.5f},{:.6f},{},{:.6f},{:.5f},{},{:.3f},{:.4f},{}\n",
          r.time, ToString(r.mode), ToString(r.follower), r.odometry.pose.x, r.odometry.pose.y,
          r.odometry.pose.yaw, r.model_only.x, r.model_only.y, r.model_only.yaw, r.corrected.x,
          r.corrected.y, r.corrected.yaw, r.anchored ? 1 : 0, pose.x, pose.y, pose.yaw,
          r.guide.found ? 1 : 0, r.guide.gamma, r.guide.distance, r.guide.ahead ? 1 : 0, at.s,
          at.lateral, vision::ToString(r.hand));
    }
    route_truth.ObserveBody(pose);
    // Driven blind on the teacher's hand: how far the truth moved sideways from where the
    // blind stretch began (the drift the odometer model compensates).
    if (r.mode == mission::TeachMode::kBlind) {
      if (!blind_start_lateral) blind_start_lateral = at.lateral;
      blind_drift = std::max(blind_drift, std::abs(at.lateral - *blind_start_lateral));
    } else {
      blind_start_lateral.reset();
    }
    // Lateral offset on straight curb stretches while following the line.
    if (r.mode == mission::TeachMode::kGuideLine && r.follower == nav::FollowerState::kFollowing &&
        route_truth.StraightCurbAt(at.s, kStraightMargin)) {
      truth.lateral_errors.push_back(
          std::abs(route_truth.CurbDistance(pose.translation()) - options.follower.set_distance));
    }
    if (show_progress && r.time >= next_progress) {
      err << fmt::format("\r  t {:6.1f} s  {:6.1f} m  {:<10}  nodes so far: cycle {}   ", r.time,
                         r.odometry.distance,
                         r.mode == mission::TeachMode::kBlind ? "hand-guided" : "curb",
                         truth.samples.size())
          << std::flush;
      next_progress = r.time + 1.0;
    }
  };
  const auto advance = [&](double) {
    for (int k = 0; k < steps_per_cycle; ++k) sim.Step();
  };
  Expected<mission::TeachResult> taught =
      mission.Run(world->route.start_curb_distance, advance, observe);
  if (show_progress) err << "\n";
  if (!taught) return FailMission(err, taught.error());
  mission::TeachResult& result = *taught;
  result.map.camera_yaml = inputs->camera_yaml;
  result.map.world = args.world_path;
  result.map.seed = args.seed ? *args.seed : world->seed;
  // Where the robot truly went, every ≈ 0.1 m: what a guide run on this map is measured
  // against (evaluation only).
  for (const Truth::Sample& t : truth.samples) {
    if (result.map.truth_path.empty() ||
        (t.true_position - result.map.truth_path.back()).norm() >= 0.1) {
      result.map.truth_path.push_back(t.true_position);
    }
  }
  if (Status s = nav::SaveMap(result.map, args.out); !s) return FailMission(err, s.error());
  if (!args.trace.empty()) {
    if (Status s = WriteFileAtomically(args.trace, trace); !s) return FailMission(err, s.error());
  }

  // The cycle a node was recorded in: the nearest by odometer distance.
  const auto sample_at = [&](double travelled) {
    return std::min_element(truth.samples.begin(), truth.samples.end(),
                            [&](const Truth::Sample& a, const Truth::Sample& b) {
                              return std::abs(a.distance - travelled) <
                                     std::abs(b.distance - travelled);
                            });
  };
  // Node errors against ground truth, each node's cycle looked up once (figures reuse it).
  // The corrected error split along the route (what the odometer's distance error makes; the
  // curb cannot see it) and across it (what heading errors make), where both lie on the same
  // segment; and the recorded guide distance against the true one on straight stretches.
  std::vector<const Truth::Sample*> node_samples;
  double node_error = 0.0, node_error_uncorrected = 0.0, node_error_model_only = 0.0;
  double node_error_along = 0.0, node_error_across = 0.0, node_guide_distance_error = 0.0;
  report::ErrorSeries anchored_errors{"odometer model + curb anchor (map)", {200, 110, 20}, {}, {}};
  report::ErrorSeries model_only_errors{"odometer model alone", {0, 140, 255}, {}, {}};
  for (const nav::PathNode& n : result.map.nodes) {
    const auto it = sample_at(n.travelled);
    node_samples.push_back(it == truth.samples.end() ? nullptr : &*it);
    if (it == truth.samples.end()) continue;
    const double error = (n.position - it->true_position).norm();
    const double model_only_error = (it->model_only_position - it->true_position).norm();
    node_error = std::max(node_error, error);
    node_error_model_only = std::max(node_error_model_only, model_only_error);
    node_error_uncorrected =
        std::max(node_error_uncorrected, (it->odometry_position - it->true_position).norm());
    anchored_errors.x.push_back(n.travelled);
    anchored_errors.y.push_back(error);
    model_only_errors.x.push_back(n.travelled);
    model_only_errors.y.push_back(model_only_error);
    const sim::RouteLocation at_truth = scene.route().Locate(it->true_position);
    const sim::RouteLocation at_node = scene.route().Locate(n.position);
    if (at_truth.segment == at_node.segment) {
      node_error_along = std::max(node_error_along, std::abs(at_node.s - at_truth.s));
      node_error_across = std::max(node_error_across, std::abs(at_node.lateral - at_truth.lateral));
    }
    if (n.guide_distance && n.type == nav::NodeType::kGeneral &&
        route_truth.ToCorner(at_truth.s) > kStraightMargin) {
      const double true_distance = route_truth.CurbDistance(it->true_position);
      node_guide_distance_error =
          std::max(node_guide_distance_error, std::abs(*n.guide_distance - true_distance));
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  if (!args.figures.empty()) {
    report::MapFigureScene picture = route_truth.FigureScene();
    report::MapPath odometry_path{{}, cv::Scalar(170, 170, 170), 1, "odometry alone"};
    report::MapPath true_path{{}, cv::Scalar(40, 40, 40), 1, "true path"};
    for (const Truth::Sample& t : truth.samples) {
      true_path.points.push_back(t.true_position);
      odometry_path.points.push_back(t.odometry_position);
    }
    picture.paths = {odometry_path, true_path};
    report::MapFigureOptions fig;
    // The same nodes where the odometer alone put them (no Table 4.1 correction).
    std::vector<nav::PathNode> uncorrected = result.map.nodes, model_only = result.map.nodes;
    for (std::size_t k = 0; k < uncorrected.size(); ++k) {
      if (!node_samples[k]) continue;
      uncorrected[k].position = node_samples[k]->odometry_position;
      model_only[k].position = node_samples[k]->model_only_position;
    }
    report::ErrorFigureOptions error_figure;
    error_figure.title = fmt::format(
        "node position error against the truth (odometry alone: up to {:.2f} m, off the chart)",
        node_error_uncorrected);
    error_figure.target = 0.10;  // issue 5's acceptance: within 10 cm
    error_figure.y_label = "error (m); dashed: 0.10 m";
    const std::string error_path =
        (std::filesystem::path(args.figures) / "map_errors.png").string();
    if (Status s = support::WriteImage(
            error_path,
            report::RenderErrorFigure({anchored_errors, model_only_errors}, error_figure));
        !s) {
      return FailMission(err, s.error());
    }
    for (const auto& [name, nodes, title] :
         {std::tuple{"map_recorded.png", &result.map.nodes,
                     fmt::format("recorded (S): {} nodes, odometer model + curb anchor",
                                 result.map.nodes.size())},
          std::tuple{"map_uncorrected.png", &uncorrected,
                     fmt::format("the same nodes from odometry alone")},
          std::tuple{"map_model_only.png", &model_only,
                     fmt::format("the same nodes, odometer model without the curb anchor")},
          std::tuple{"map_planned.png", &result.map.planned,
                     fmt::format("planned (T): {} nodes", result.map.planned.size())}}) {
      fig.title = title;
      const std::string path = (std::filesystem::path(args.figures) / name).string();
      if (Status s = support::WriteImage(path, report::RenderMapFigure(*nodes, picture, fig)); !s) {
        return FailMission(err, s.error());
      }
    }
  }

  const Json summary = {{"version", 1},
                        {"world", args.world_path},
                        {"seed", *result.map.seed},
                        {"completed", result.completed},
                        {"reason", result.reason},
                        {"distance_m", result.distance},
                        {"nodes_before_planning", result.map.nodes.size()},
                        {"nodes_after_planning", result.map.planned.size()},
                        {"left_sidewalk", route_truth.left_sidewalk()},
                        {"curb_contacts", route_truth.curb_contacts()},
                        {"hand_retries", sim.hand_retries()},
                        {"min_curb_clearance_m", route_truth.min_curb_clearance()},
                        {"lateral_offset_p95_m", Percentile(truth.lateral_errors, 0.95)},
                        {"lateral_samples", truth.lateral_errors.size()},
                        {"blind_lateral_drift_m", blind_drift},
                        {"node_error_max_m", node_error},
                        {"node_error_max_uncorrected_m", node_error_uncorrected},
                        {"node_error_max_model_only_m", node_error_model_only},
                        {"node_error_along_route_max_m", node_error_along},
                        {"node_error_across_route_max_m", node_error_across},
                        {"node_guide_distance_error_max_m", node_guide_distance_error},
                        {"curb_anchor", args.curb_anchor},
                        {"curb_lines", result.curb_lines},
                        {"anchor_readings_used", result.anchor_readings_used},
                        {"anchor_readings_rejected", result.anchor_readings_rejected},
                        {"wall_s", wall},
                        {"sim_s", result.sim_time},
                        {"cycles", result.cycles},
                        {"map", args.out},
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
        "nodes: {} recorded, {} after planning\n"
        "curb: lateral offset p95 {:.3f} m on straight stretches, {} contacts, min clearance "
        "{:.2f} m; left the sidewalk: {}\n"
        "node error vs truth: max {:.3f} m corrected, {:.3f} m odometer model alone, {:.3f} m "
        "odometry alone\n"
        "  corrected, split: along the route {:.3f} m, across {:.3f} m; guide distance {:.3f} m\n"
        "curb anchor: {} lines, {} readings used, {} rejected by the gate\n"
        "map: {}\n",
        result.completed ? "taught" : "NOT completed (" + result.reason + ")", result.distance,
        result.sim_time, wall, result.sim_time / std::max(wall, 1e-9), result.map.nodes.size(),
        result.map.planned.size(), Percentile(truth.lateral_errors, 0.95),
        route_truth.curb_contacts(), route_truth.min_curb_clearance(),
        route_truth.left_sidewalk() ? "yes" : "no", node_error, node_error_model_only,
        node_error_uncorrected, node_error_along, node_error_across, node_guide_distance_error,
        result.curb_lines, result.anchor_readings_used, result.anchor_readings_rejected, args.out);
    for (const std::string& line : result.log) err << "  " << line << "\n";
  }
  return result.completed ? 0 : 1;
}

}  // namespace omniguide::app
