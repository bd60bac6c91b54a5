#include "app/learn.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/support.h"
#include "omniguide/calib/odometer_model.h"
#include "omniguide/core/text_io.h"
#include "omniguide/core/units.h"
#include "omniguide/mission/teach.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/report/error_figure.h"
#include "omniguide/report/map_figure.h"
#include "omniguide/sim/simulator.h"

namespace omniguide::app {
namespace {

using Json = nlohmann::ordered_json;

int Fail(std::ostream& err, const Error& error) {
  err << "omniguide: error: " << error.message << "\n";
  return error.code == ErrorCode::kInvalidInput ? 2 : 1;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1];
}

// Ground truth the simulator knows and the mission does not.
struct Truth {
  struct Sample {
    double distance;  // odometer distance at the cycle (matches PathNode::travelled)
    Eigen::Vector2d true_position, odometry_position, model_only_position;
  };
  std::vector<Sample> samples;
  std::vector<double> lateral_errors;  // |curb distance − set| on straight curb stretches
  bool left_sidewalk = false;
  int curb_contacts = 0;
  bool touching = false;
  double min_curb_clearance = 1e9;  // m between the robot body and the curb's edge
};

// The robot body's corners (Pioneer 3-DX, reference/pioneer3dx.md) in the world frame.
std::vector<Eigen::Vector2d> BodyCorners(const Pose2& pose) {
  const sim::OrientedBox box = sim::Scene::RobotBody(pose);
  std::vector<Eigen::Vector2d> corners;
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const double hx = sx * box.half.x(), hy = sy * box.half.y();
      corners.emplace_back(box.centre.x() + hx * box.cos_yaw - hy * box.sin_yaw,
                           box.centre.y() + hx * box.sin_yaw + hy * box.cos_yaw);
    }
  }
  return corners;
}

}  // namespace

int RunLearn(const LearnArgs& args, std::ostream& out, std::ostream& err) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (args.out.empty()) return Fail(err, Error::InvalidInput("--out map.json is required"));
  Expected<sim::World> world = sim::LoadWorldYaml(args.world_path);
  if (!world) return Fail(err, world.error());
  std::string camera_path = args.camera_path;
  if (camera_path.empty()) {
    Expected<std::string> found = support::DefaultCameraPath();
    if (!found) return Fail(err, found.error());
    camera_path = *found;
  }
  Expected<optics::TwoMirrorCamera> camera = optics::LoadCameraYaml(camera_path);
  if (!camera) return Fail(err, camera.error());
  Expected<std::string> camera_text = ReadFile(camera_path);
  if (!camera_text) return Fail(err, camera_text.error());
  std::string odometer_path = args.odometer_data;
  if (odometer_path.empty()) {
    Expected<std::string> found =
        support::ShippedFile("data/thesis/odometer_table_4_1.csv", "--odometer-data");
    if (!found) return Fail(err, found.error());
    odometer_path = *found;
  }
  Expected<calib::OdometerSamples> samples = calib::ReadOdometerCsv(odometer_path);
  if (!samples) return Fail(err, samples.error());
  Expected<calib::OdometerCalibration> odometer = calib::CalibrateOdometer(*samples, {});
  if (!odometer) return Fail(err, odometer.error());
  if (!args.figures.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(args.figures, ec);
    if (ec) return Fail(err, Error::Io("cannot create " + args.figures + ": " + ec.message()));
  }

  sim::SimulatorOptions sim_options;
  sim_options.render.threads = args.threads;
  Expected<std::unique_ptr<sim::Simulator>> created =
      sim::Simulator::Create(*world, *camera, sim_options, args.seed);
  if (!created) return Fail(err, created.error());
  sim::Simulator& sim = **created;
  const sim::Scene& scene = sim.scene();

  mission::TeachOptions options;
  options.follower.curb_on_right = world->curb.side == sim::CurbSide::kRight;
  options.perception.guide_line.curb_on_right = options.follower.curb_on_right;
  options.follower.set_distance = world->route.start_curb_distance;
  options.max_time = args.max_time;
  options.anchor.enabled = args.curb_anchor;
  mission::TeachMission mission(sim.camera(), sim.drive(), sim.clock(), sim.camera_model(),
                                odometer->model, options);

  const int steps_per_cycle =
      std::max(1, static_cast<int>(std::lround(options.cycle_period / sim_options.time_step)));
  const bool show_progress = args.progress && isatty(STDERR_FILENO);
  Truth truth;
  std::string trace =
      "time_s,mode,follower,odometry_x,odometry_y,odometry_yaw,model_x,model_y,model_yaw,"
      "corrected_x,corrected_y,corrected_yaw,anchored,true_x,true_y,true_yaw,guide_found,"
      "guide_gamma,guide_distance,curb_ahead,route_s,route_lateral\n";
  double next_progress = 0.0;
  const double side = world->curb.side == sim::CurbSide::kRight ? 1.0 : -1.0;
  // m along the route to the nearest corner or end: "straight stretch" statistics keep this
  // far from them.
  constexpr double kStraightMargin = 3.0;
  const auto to_corner = [&](double s) {
    double nearest = std::min(s, scene.route().length() - s);
    const std::vector<Eigen::Vector2d>& pts = scene.route().points();
    double s_vertex = 0.0;
    for (std::size_t i = 0; i + 2 < pts.size(); ++i) {
      s_vertex += (pts[i + 1] - pts[i]).norm();
      nearest = std::min(nearest, std::abs(s - s_vertex));
    }
    return nearest;
  };
  const auto observe = [&](const mission::CycleRecord& r) {
    const Pose2& pose = sim.true_pose();
    truth.samples.push_back({r.odometry.distance, pose.translation(), r.odometry.pose.translation(),
                             r.model_only.translation()});
    const sim::RouteLocation at = scene.route().Locate(pose.translation());
    if (!args.trace.empty()) {
      trace += fmt::format(
          "{:.2f},{},{},{:.5f},{:.5f},{:.6f},{:.5f},{:.5f},{:.6f},{:.5f},{:.5f},{:.6f},{},{:.5f},"
          "{:.5f},{:.6f},{},{:.6f},{:.5f},{},{:.3f},{:.4f}\n",
          r.time, ToString(r.mode), ToString(r.follower), r.odometry.pose.x, r.odometry.pose.y,
          r.odometry.pose.yaw, r.model_only.x, r.model_only.y, r.model_only.yaw, r.corrected.x,
          r.corrected.y, r.corrected.yaw, r.anchored ? 1 : 0, pose.x, pose.y, pose.yaw,
          r.guide.found ? 1 : 0, r.guide.gamma, r.guide.distance, r.guide.ahead ? 1 : 0, at.s,
          at.lateral);
    }
    // Curb clearance of the body: the smallest lateral distance of a corner to the curb edge.
    for (const Eigen::Vector2d& c : BodyCorners(pose)) {
      const sim::RouteLocation ca = scene.route().Locate(c);
      const double clearance = side * (ca.lateral - scene.curb_inner_lateral());
      truth.min_curb_clearance = std::min(truth.min_curb_clearance, clearance);
      if (std::abs(ca.lateral) > 0.5 * world->route.width + 0.05) truth.left_sidewalk = true;
      if (clearance <= 0.0 && !truth.touching) ++truth.curb_contacts;
      truth.touching = clearance <= 0.0;
    }
    // Lateral offset on straight curb stretches while following the line.
    if (r.mode == mission::TeachMode::kGuideLine && r.follower == nav::FollowerState::kFollowing &&
        to_corner(at.s) > kStraightMargin && !scene.CurbDisguisedAt(at.s) &&
        !scene.CurbDisguisedAt(at.s + 2.0) && !scene.CurbDisguisedAt(at.s - 2.0)) {
      const double curb_distance = side * (at.lateral - scene.curb_inner_lateral());
      truth.lateral_errors.push_back(std::abs(curb_distance - options.follower.set_distance));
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
  if (!taught) return Fail(err, taught.error());
  mission::TeachResult& result = *taught;
  result.map.camera_yaml = *camera_text;
  result.map.world = args.world_path;
  result.map.seed = args.seed ? *args.seed : world->seed;
  if (Status s = nav::SaveMap(result.map, args.out); !s) return Fail(err, s.error());
  if (!args.trace.empty()) {
    if (Status s = WriteFileAtomically(args.trace, trace); !s) return Fail(err, s.error());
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
        to_corner(at_truth.s) > kStraightMargin) {
      const double true_distance = side * (at_truth.lateral - scene.curb_inner_lateral());
      node_guide_distance_error =
          std::max(node_guide_distance_error, std::abs(*n.guide_distance - true_distance));
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  if (!args.figures.empty()) {
    report::MapFigureScene picture;
    // Per route segment, its edges and the curb's edge offset along the segment's normal,
    // extended at inner joins by the offset so that corners close (mitred).
    const std::vector<Eigen::Vector2d>& pts = scene.route().points();
    double s0 = 0.0;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const Eigen::Vector2d u = (pts[i + 1] - pts[i]).normalized();
      const Eigen::Vector2d n(-u.y(), u.x());  // left
      const double length = (pts[i + 1] - pts[i]).norm();
      // Mitred joins: at a turn of angle φ an offset line on the outside of the turn runs on by
      // |lateral|·tan(φ/2), one on the inside stops that much short.
      const auto join = [&](std::size_t k, double lateral) {  // at pts[k], 0 < k < n − 1
        const Eigen::Vector2d a = (pts[k] - pts[k - 1]).normalized();
        const Eigen::Vector2d b = (pts[k + 1] - pts[k]).normalized();
        const double turn = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));  // left > 0
        return -lateral * std::tan(0.5 * turn);
      };
      const auto offset = [&](double lateral, double a, double b) {
        const double ea = i > 0 ? join(i, lateral) : 0.0;
        const double eb = i + 2 < pts.size() ? join(i + 1, lateral) : 0.0;
        return std::vector<Eigen::Vector2d>{pts[i] + (a - ea) * u + lateral * n,
                                            pts[i] + (b + eb) * u + lateral * n};
      };
      picture.outlines.push_back(offset(-0.5 * world->route.width, 0.0, length));
      picture.outlines.push_back(offset(0.5 * world->route.width, 0.0, length));
      // The curb, where it shows its colour.
      double start = -1.0;
      for (double t = 0.0; t <= length + 1e-9; t += 0.25) {
        const bool shown = !scene.CurbDisguisedAt(s0 + t);
        if (shown && start < 0.0) start = t;
        if ((!shown || t + 0.25 > length + 1e-9) && start >= 0.0) {
          std::vector<Eigen::Vector2d> piece = offset(scene.curb_inner_lateral(), start, t);
          if (start > 0.0) piece.front() = pts[i] + start * u + scene.curb_inner_lateral() * n;
          if (!shown) piece.back() = pts[i] + t * u + scene.curb_inner_lateral() * n;
          picture.curbs.push_back(piece);
          start = -1.0;
        }
      }
      s0 += length;
    }
    for (const Truth::Sample& t : truth.samples) {
      picture.true_path.push_back(t.true_position);
      picture.odometry_path.push_back(t.odometry_position);
    }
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
      return Fail(err, s.error());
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
        return Fail(err, s.error());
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
                        {"left_sidewalk", truth.left_sidewalk},
                        {"curb_contacts", truth.curb_contacts},
                        {"min_curb_clearance_m", truth.min_curb_clearance},
                        {"lateral_offset_p95_m", Percentile(truth.lateral_errors, 0.95)},
                        {"lateral_samples", truth.lateral_errors.size()},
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
                        {"map", args.out}};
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
        result.map.planned.size(), Percentile(truth.lateral_errors, 0.95), truth.curb_contacts,
        truth.min_curb_clearance, truth.left_sidewalk ? "yes" : "no", node_error,
        node_error_model_only, node_error_uncorrected, node_error_along, node_error_across,
        node_guide_distance_error, result.curb_lines, result.anchor_readings_used,
        result.anchor_readings_rejected, args.out);
    for (const std::string& line : result.log) err << "  " << line << "\n";
  }
  return result.completed ? 0 : 1;
}

}  // namespace omniguide::app
