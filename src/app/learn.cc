#include "app/learn.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <tuple>

#include "app/summary.h"
#include "app/verbs.h"
#include "omniguide/app/mission_setup.h"
#include "omniguide/app/support.h"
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

// m along the route to the nearest corner or end: "straight stretch" statistics keep this far
// from them.
constexpr double kStraightMargin = 3.0;
// m between two points of the taught run's true path kept in the map (evaluation only).
constexpr double kTruthPathSpacing = 0.1;

const char* const kTraceHeader =
    "time_s,mode,follower,odometry_x,odometry_y,odometry_yaw,model_x,model_y,model_yaw,"
    "corrected_x,corrected_y,corrected_yaw,anchored,true_x,true_y,true_yaw,guide_found,"
    "guide_gamma,guide_distance,curb_ahead,route_s,route_lateral,hand\n";

// Ground truth the simulator knows and the mission does not, cycle by cycle.
class TeachRecorder {
 public:
  struct Sample {
    double distance;  // odometer distance at the cycle (matches PathNode::travelled)
    Eigen::Vector2d true_position, odometry_position, model_only_position;
  };

  TeachRecorder(const sim::Simulator& sim, const sim::World& world, double set_distance, bool trace)
      : sim_(sim), route_truth_(sim.scene(), world), set_distance_(set_distance), tracing_(trace) {
    trace_ = kTraceHeader;
  }

  void Observe(const mission::CycleRecord& r) {
    const Pose2& pose = sim_.true_pose();
    samples_.push_back({r.odometry.distance, pose.translation(), r.odometry.pose.translation(),
                        r.model_only.translation()});
    const sim::RouteLocation at = sim_.scene().route().Locate(pose.translation());
    if (tracing_) AppendTrace(r, pose, at);
    route_truth_.ObserveBody(pose);
    // Driven blind on the teacher's hand: how far the truth moved sideways from where the
    // blind stretch began (the drift the odometer model compensates).
    if (r.mode == mission::TeachMode::kBlind) {
      if (!blind_start_lateral_) blind_start_lateral_ = at.lateral;
      blind_drift_ = std::max(blind_drift_, std::abs(at.lateral - *blind_start_lateral_));
    } else {
      blind_start_lateral_.reset();
    }
    // Lateral offset on straight curb stretches while following the line.
    if (r.mode == mission::TeachMode::kGuideLine && r.follower == nav::FollowerState::kFollowing &&
        route_truth_.StraightCurbAt(at.s, kStraightMargin)) {
      lateral_errors_.push_back(
          std::abs(route_truth_.CurbDistance(pose.translation()) - set_distance_));
    }
  }

  /// Where the robot truly went, every kTruthPathSpacing.
  std::vector<Eigen::Vector2d> TruthPath() const {
    std::vector<Eigen::Vector2d> path;
    for (const Sample& t : samples_) {
      if (path.empty() || (t.true_position - path.back()).norm() >= kTruthPathSpacing) {
        path.push_back(t.true_position);
      }
    }
    return path;
  }
  /// The cycle a node was recorded in: the nearest by odometer distance (none before any).
  const Sample* SampleAt(double travelled) const {
    const auto it =
        std::min_element(samples_.begin(), samples_.end(), [&](const Sample& a, const Sample& b) {
          return std::abs(a.distance - travelled) < std::abs(b.distance - travelled);
        });
    return it == samples_.end() ? nullptr : &*it;
  }

  const std::vector<Sample>& samples() const { return samples_; }
  const std::vector<double>& lateral_errors() const { return lateral_errors_; }
  double blind_drift() const { return blind_drift_; }
  const std::string& trace() const { return trace_; }
  const RouteTruth& route() const { return route_truth_; }

 private:
  void AppendTrace(const mission::CycleRecord& r, const Pose2& pose, const sim::RouteLocation& at) {
    trace_ += fmt::format(
        "{:.2f},{},{},{:.5f},{:.5f},{:.6f},{:.5f},{:.5f},{:.6f},{:.5f},{:.5f},{:.6f},{},{:.5f},"
        "{:.5f},{:.6f},{},{:.6f},{:.5f},{},{:.3f},{:.4f},{}\n",
        r.time, ToString(r.mode), ToString(r.follower), r.odometry.pose.x, r.odometry.pose.y,
        r.odometry.pose.yaw, r.model_only.x, r.model_only.y, r.model_only.yaw, r.corrected.x,
        r.corrected.y, r.corrected.yaw, r.anchored ? 1 : 0, pose.x, pose.y, pose.yaw,
        r.guide.found ? 1 : 0, r.guide.gamma, r.guide.distance, r.guide.ahead ? 1 : 0, at.s,
        at.lateral, vision::ToString(r.hand));
  }

  const sim::Simulator& sim_;
  RouteTruth route_truth_;
  double set_distance_;
  bool tracing_;
  std::vector<Sample> samples_;
  std::vector<double> lateral_errors_;  // |curb distance − set| on straight curb stretches
  std::optional<double> blind_start_lateral_;
  double blind_drift_ = 0.0;
  std::string trace_;
};

// Node errors against ground truth, each node's cycle looked up once (figures reuse it). The
// corrected error split along the route (what the odometer's distance error makes; the curb
// cannot see it) and across it (what heading errors make), where both lie on the same segment;
// and the recorded guide distance against the true one on straight stretches.
struct NodeErrors {
  std::vector<const TeachRecorder::Sample*> samples;  // per node; null: none
  double max = 0.0, uncorrected = 0.0, model_only = 0.0;
  double along = 0.0, across = 0.0, guide_distance = 0.0;
  report::ErrorSeries anchored{"odometer model + curb anchor (map)", {200, 110, 20}, {}, {}};
  report::ErrorSeries model_only_series{"odometer model alone", {0, 140, 255}, {}, {}};
};

NodeErrors MeasureNodeErrors(const std::vector<nav::PathNode>& nodes, const TeachRecorder& recorder,
                             const sim::Scene& scene) {
  NodeErrors e;
  for (const nav::PathNode& n : nodes) {
    const TeachRecorder::Sample* it = recorder.SampleAt(n.travelled);
    e.samples.push_back(it);
    if (!it) continue;
    const double error = (n.position - it->true_position).norm();
    const double model_only_error = (it->model_only_position - it->true_position).norm();
    e.max = std::max(e.max, error);
    e.model_only = std::max(e.model_only, model_only_error);
    e.uncorrected = std::max(e.uncorrected, (it->odometry_position - it->true_position).norm());
    e.anchored.x.push_back(n.travelled);
    e.anchored.y.push_back(error);
    e.model_only_series.x.push_back(n.travelled);
    e.model_only_series.y.push_back(model_only_error);
    const sim::RouteLocation at_truth = scene.route().Locate(it->true_position);
    const sim::RouteLocation at_node = scene.route().Locate(n.position);
    if (at_truth.segment == at_node.segment) {
      e.along = std::max(e.along, std::abs(at_node.s - at_truth.s));
      e.across = std::max(e.across, std::abs(at_node.lateral - at_truth.lateral));
    }
    if (n.guide_distance && n.type == nav::NodeType::kGeneral &&
        recorder.route().ToCorner(at_truth.s) > kStraightMargin) {
      const double true_distance = recorder.route().CurbDistance(it->true_position);
      e.guide_distance = std::max(e.guide_distance, std::abs(*n.guide_distance - true_distance));
    }
  }
  return e;
}

// map_errors.png, and the map recorded, from odometry alone, from the odometer model alone,
// and planned.
Status WriteLearnFigures(const std::string& dir, const mission::TeachResult& result,
                         const TeachRecorder& recorder, const NodeErrors& errors) {
  report::MapFigureScene picture = recorder.route().FigureScene();
  report::MapPath odometry_path{{}, cv::Scalar(170, 170, 170), 1, "odometry alone"};
  report::MapPath true_path{{}, cv::Scalar(40, 40, 40), 1, "true path"};
  for (const TeachRecorder::Sample& t : recorder.samples()) {
    true_path.points.push_back(t.true_position);
    odometry_path.points.push_back(t.odometry_position);
  }
  picture.paths = {odometry_path, true_path};
  // The same nodes where the odometer alone put them (no Table 4.1 correction), and where the
  // odometer model alone did.
  const auto moved = [&](Eigen::Vector2d TeachRecorder::Sample::*position) {
    std::vector<nav::PathNode> nodes = result.map.nodes;
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      if (errors.samples[k]) nodes[k].position = errors.samples[k]->*position;
    }
    return nodes;
  };
  const std::vector<nav::PathNode> uncorrected = moved(&TeachRecorder::Sample::odometry_position);
  const std::vector<nav::PathNode> model_only = moved(&TeachRecorder::Sample::model_only_position);
  report::ErrorFigureOptions error_figure;
  error_figure.title = fmt::format(
      "node position error against the truth (odometry alone: up to {:.2f} m, off the chart)",
      errors.uncorrected);
  error_figure.target = 0.10;  // the acceptance: within 10 cm
  error_figure.y_label = "error (m); dashed: 0.10 m";
  if (Status s = support::WriteImage(
          (std::filesystem::path(dir) / "map_errors.png").string(),
          report::RenderErrorFigure({errors.anchored, errors.model_only_series}, error_figure));
      !s) {
    return s;
  }
  report::MapFigureOptions fig;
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
    const std::string path = (std::filesystem::path(dir) / name).string();
    if (Status s = support::WriteImage(path, report::RenderMapFigure(*nodes, picture, fig)); !s) {
      return s;
    }
  }
  return Status::Ok();
}

struct LearnRun {
  const LearnArgs& args;
  const mission::TeachResult& result;
  const TeachRecorder& recorder;
  const NodeErrors& errors;
  int hand_retries = 0;
  double wall_s = 0.0;
};

Json LearnSummaryJson(const LearnRun& run) {
  const mission::TeachResult& result = run.result;
  const RouteTruth& route = run.recorder.route();
  const NodeErrors& e = run.errors;
  return {{"version", 1},
          {"world", run.args.world_path},
          {"seed", *result.map.seed},
          {"completed", result.completed},
          {"reason", result.reason},
          {"distance_m", result.distance},
          {"nodes_before_planning", result.map.nodes.size()},
          {"nodes_after_planning", result.map.planned.size()},
          {"left_sidewalk", route.left_sidewalk()},
          {"curb_contacts", route.curb_contacts()},
          {"hand_retries", run.hand_retries},
          {"min_curb_clearance_m", route.min_curb_clearance()},
          {"lateral_offset_p95_m",
           Percentile(run.recorder.lateral_errors(), 0.95, PercentileRule::kNearestRank, 0.0)},
          {"lateral_samples", run.recorder.lateral_errors().size()},
          {"blind_lateral_drift_m", run.recorder.blind_drift()},
          {"node_error_max_m", e.max},
          {"node_error_max_uncorrected_m", e.uncorrected},
          {"node_error_max_model_only_m", e.model_only},
          {"node_error_along_route_max_m", e.along},
          {"node_error_across_route_max_m", e.across},
          {"node_guide_distance_error_max_m", e.guide_distance},
          {"curb_anchor", run.args.curb_anchor},
          {"curb_lines", result.curb_lines},
          {"anchor_readings_used", result.anchor_readings_used},
          {"anchor_readings_rejected", result.anchor_readings_rejected},
          {"wall_s", run.wall_s},
          {"sim_s", result.sim_time},
          {"cycles", result.cycles},
          {"map", run.args.out},
          {"log", result.log}};
}

std::string LearnSummaryText(const LearnRun& run) {
  const mission::TeachResult& result = run.result;
  const RouteTruth& route = run.recorder.route();
  const NodeErrors& e = run.errors;
  const double wall = run.wall_s;
  return fmt::format(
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
      result.map.planned.size(),
      Percentile(run.recorder.lateral_errors(), 0.95, PercentileRule::kNearestRank, 0.0),
      route.curb_contacts(), route.min_curb_clearance(), route.left_sidewalk() ? "yes" : "no",
      e.max, e.model_only, e.uncorrected, e.along, e.across, e.guide_distance, result.curb_lines,
      result.anchor_readings_used, result.anchor_readings_rejected, run.args.out);
}

// The teach mission's options for a simulated world.
mission::TeachOptions TeachOptionsFor(const LearnArgs& args, const sim::World& world) {
  mission::TeachOptions options;
  options.follower.curb_side = world.curb.side;
  options.perception.guide_line.curb_side = world.curb.side;
  options.follower.set_distance = world.route.start_curb_distance;
  options.max_time = args.max_time;
  options.anchor.enabled = args.curb_anchor;
  return options;
}

}  // namespace

int RunLearn(const LearnArgs& args, std::ostream& out, std::ostream& err) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (args.out.empty()) return FailMission(err, Error::InvalidInput("--out map.json is required"));
  Expected<MissionInputs> inputs = LoadMissionInputs(args.world_path, args.camera_path,
                                                     args.odometer_data, args.calibration_path);
  if (!inputs) return FailMission(err, inputs.error());
  const sim::World& world = inputs->world;
  if (Status s = MakeDirectory(args.figures); !s) return FailMission(err, s.error());
  sim::SimulatorOptions sim_options;
  sim_options.render.threads = args.threads;
  sim_options.render_requested_pixels = !args.whole_frames;
  Expected<std::unique_ptr<sim::Simulator>> created =
      sim::Simulator::Create(world, inputs->camera, sim_options, args.seed);
  if (!created) return FailMission(err, created.error());
  sim::Simulator& sim = **created;

  const mission::TeachOptions options = TeachOptionsFor(args, world);
  mission::TeachMission mission(sim.camera(), sim.drive(), sim.clock(), inputs->perception_camera,
                                inputs->odometer.model, options);
  const int steps_per_cycle =
      std::max(1, static_cast<int>(std::lround(options.cycle_period / sim_options.time_step)));
  const bool show_progress = args.progress && isatty(STDERR_FILENO);
  TeachRecorder recorder(sim, world, options.follower.set_distance, !args.trace.empty());
  double next_progress = 0.0;
  const auto observe = [&](const mission::CycleRecord& r) {
    recorder.Observe(r);
    if (show_progress && r.time >= next_progress) {
      err << fmt::format("\r  t {:6.1f} s  {:6.1f} m  {:<10}  nodes so far: cycle {}   ", r.time,
                         r.odometry.distance,
                         r.mode == mission::TeachMode::kBlind ? "hand-guided" : "curb",
                         recorder.samples().size())
          << std::flush;
      next_progress = r.time + 1.0;
    }
  };
  const auto advance = [&](double) {
    for (int k = 0; k < steps_per_cycle; ++k) sim.Step();
  };
  Expected<mission::TeachResult> taught =
      mission.Run(world.route.start_curb_distance, advance, observe);
  if (show_progress) err << "\n";
  if (!taught) return FailMission(err, taught.error());
  mission::TeachResult& result = *taught;
  result.map.camera_yaml = inputs->camera_yaml;
  result.map.world = args.world_path;
  result.map.seed = args.seed ? *args.seed : world.seed;
  result.map.truth_path = recorder.TruthPath();
  if (Status s = nav::SaveMap(result.map, args.out); !s) return FailMission(err, s.error());
  if (!args.trace.empty()) {
    if (Status s = WriteFileAtomically(args.trace, recorder.trace()); !s) {
      return FailMission(err, s.error());
    }
  }
  const NodeErrors errors = MeasureNodeErrors(result.map.nodes, recorder, sim.scene());
  const LearnRun run{
      args,
      result,
      recorder,
      errors,
      sim.hand_retries(),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count()};
  if (!args.figures.empty()) {
    if (Status s = WriteLearnFigures(args.figures, result, recorder, errors); !s) {
      return FailMission(err, s.error());
    }
  }
  const std::string text = args.json ? std::string() : LearnSummaryText(run);
  if (Status s = EmitSummary(LearnSummaryJson(run), {args.summary_out, args.json}, text, result.log,
                             out, err);
      !s) {
    return FailMission(err, s.error());
  }
  return result.completed ? 0 : 1;
}

void AddLearnVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  struct Flags {
    LearnArgs learn;
    std::uint64_t seed = 0;
    bool no_curb_anchor = false;
  };
  auto args = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "learn",
      "Teach a route on the simulator: follow the curb, obey hand poses on the enclosure, "
      "record and plan the path, write map.json (thesis Ch. 5)");
  cmd->add_option("--world", args->learn.world_path, "world.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera", args->learn.camera_path, "camera.yaml (default: shipped)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--odometer-data", args->learn.odometer_data,
                  "odometer deviations CSV (default: data/thesis/odometer_table_4_1.csv)")
      ->check(CLI::ExistingFile);
  CLI::Option* seed = cmd->add_option("--seed", args->seed, "noise seed (default: the world's)");
  cmd->add_option("--calibration", args->learn.calibration_path,
                  "calibration.yaml from `omniguide calibrate-camera --method model`: the "
                  "software uses the calibrated camera instead of the design")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->learn.out, "map.json to write")->required();
  cmd->add_option("--figures", args->learn.figures,
                  "directory for map_recorded.png, map_model_only.png, "
                  "map_uncorrected.png, map_planned.png, map_errors.png");
  cmd->add_option("--trace", args->learn.trace,
                  "CSV of every cycle: mode, odometry, model-only and corrected poses, "
                  "ground truth, guide line, the hand seen");
  cmd->add_flag("--no-curb-anchor", args->no_curb_anchor,
                "record the nodes from the odometer model alone (no guide-line anchoring)");
  cmd->add_option("--max-time", args->learn.max_time, "give up after this many s simulated")
      ->capture_default_str();
  cmd->add_option("--threads", args->learn.threads, "render threads")->capture_default_str();
  cmd->add_flag("--whole-frames", args->learn.whole_frames, kWholeFramesHelp);
  cmd->add_flag("--json", args->learn.json,
                "print the summary as JSON (completed, distance_m, nodes_before_planning, "
                "nodes_after_planning, left_sidewalk, curb_contacts, hand_retries (the "
                "teacher touched again: the end of the lesson went unread), "
                "lateral_offset_p95_m, node_error_max_m, node_error_max_model_only_m, "
                "node_error_max_uncorrected_m, wall_s, sim_s)");
  verbs.push_back({cmd, [args, seed, io] {
                     if (seed->count() > 0) args->learn.seed = args->seed;
                     args->learn.curb_anchor = !args->no_curb_anchor;
                     if (!(args->learn.max_time > 0.0)) {
                       return Fail(io, Error::InvalidInput("--max-time must be > 0 s"));
                     }
                     return RunLearn(args->learn, io.out, io.err);
                   }});
}

}  // namespace omniguide::app
