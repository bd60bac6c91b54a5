// omniguide_sim_ros: the built-in simulator as a ROS robot (issue 13). It publishes what a
// Pioneer 3-DX with RosAria and a camera driver publishes, from a world file, in sim time:
//   /clock                 rosgraph_msgs/Clock, every simulator step (0.01 s)
//   ~image_topic           sensor_msgs/Image bgr8 at ~frame_rate (default /camera/image_raw)
//   ~odometry_topic        nav_msgs/Odometry at ~odometry_rate (default /RosAria/pose)
//   ~sonar_topic           sensor_msgs/PointCloud as RosAria's, with "transducer" and
//                          "stamp_offset" channels (default /RosAria/sonar), every 0.04 s
// and obeys ~cmd_vel_topic (geometry_msgs/Twist, default /RosAria/cmd_vel) with RosAria's
// 600 ms watchdog, and ~exposure_topic (std_msgs/Float64). Ground truth goes on separate
// topics for tests: /sim/true_pose (nav_msgs/Odometry, frame "world"), /sim/person
// (geometry_msgs/PointStamped, guide phase). On shutdown it writes ~truth (JSON): the true path,
// curb contacts and clearance, leaving the sidewalk, and the lateral error on straight curb
// stretches (against ~reference, an earlier run's truth file, when given).
//
//   omniguide_sim_ros _world:=config/worlds/straight_short.yaml _phase:=teach _truth:=t.json
#include <fmt/format.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "app/mission_setup.h"
#include "node_io.h"
#include "omniguide/core/text_io.h"
#include "omniguide/sim/simulator.h"

namespace omniguide::ros_adapter {
namespace {

using nlohmann::json;

int Run(int argc, char** argv) {
  NodeIo io(argc, argv, "omniguide_sim", 1);
  const std::string world_path = io.Param("world", std::string());
  if (world_path.empty()) {
    io.Error("~world is required (a world.yaml, e.g. config/worlds/straight_short.yaml)");
    return 2;
  }
  Expected<app::MissionInputs> inputs =
      app::LoadMissionInputs(world_path, io.Param("camera", std::string()), "");
  if (!inputs) {
    io.Error(inputs.error().message);
    return 2;
  }
  const std::string phase = io.Param("phase", std::string("teach"));
  if (phase != "teach" && phase != "guide") {
    io.Error("~phase must be teach or guide, not '" + phase + "'");
    return 2;
  }
  const double rate = io.Param("rate", 1.0);  // × real time; 0: as fast as it can
  const double frame_rate = io.Param("frame_rate", 5.0);
  const double odometry_rate = io.Param("odometry_rate", 20.0);
  const double watchdog = io.Param("watchdog", 0.6);  // s, RosAria's
  const double max_time = io.Param("max_time", 900.0);
  // Wall-clock stamps and no /clock: for measuring latency in wall time.
  const bool wall_stamps = io.Param("wall_stamps", false);
  const std::string truth_path = io.Param("truth", std::string());
  const std::string reference_path = io.Param("reference", std::string());
  if (!(rate >= 0.0) || !(frame_rate > 0.0) || !(odometry_rate > 0.0) || !(watchdog > 0.0)) {
    io.Error("~rate >= 0, ~frame_rate, ~odometry_rate and ~watchdog > 0");
    return 2;
  }
  // Faults through ROS (issue 13): "START,DURATION" in sim s for each; the camera topic
  // silent, the odometry topic silent, the sonar topic sending garbage (NaN points, points
  // behind their transducer, stamps out of order, in turn).
  struct Fault {
    std::string kind;
    double start = 0.0, end = 0.0;
    std::optional<double> stopped, moving;  // sim s: first zero twist after start, first
                                            // non-zero one after end
    bool Active(double t) const { return t >= start && t < end; }
  };
  std::vector<Fault> faults;
  for (const std::string kind : {"camera_stop", "odometry_stop", "sonar_garbage"}) {
    const std::string spec = io.Param("fault_" + kind, std::string());
    if (spec.empty()) continue;
    double start = 0.0, duration = 0.0;
    char comma = 0;
    std::istringstream in(spec);
    if (!(in >> start >> comma >> duration) || comma != ',' || !(start >= 0.0) ||
        !(duration > 0.0)) {
      io.Error("~fault_" + kind + " must be START,DURATION (s), not '" + spec + "'");
      return 2;
    }
    faults.push_back({kind, start, start + duration, std::nullopt, std::nullopt});
  }
  const auto active = [&](const std::string& kind, double t) {
    for (const Fault& f : faults) {
      if (f.kind == kind && f.Active(t)) return true;
    }
    return false;
  };
  int garbage_sent = 0;
  std::vector<Eigen::Vector2d> reference;
  if (!reference_path.empty()) {
    Expected<std::string> text = ReadFile(reference_path);
    if (!text) {
      io.Error(text.error().message);
      return 2;
    }
    try {
      const json file = json::parse(*text);
      for (const json& p : file.at("true_path")) {
        reference.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
      }
      if (reference.size() < 2) throw std::runtime_error("fewer than two true_path points");
    } catch (const std::exception& e) {
      io.Error(reference_path + ": not a truth file of omniguide_sim_ros (" + e.what() + ")");
      return 2;
    }
  }

  sim::SimulatorOptions options;
  options.render.threads = io.Param("threads", 2);
  if (phase == "guide") {
    options.guided_person = true;
    options.sonar.front_polling = robot::GuideFrontPolling();
  }
  const int seed = io.Param("seed", -1);
  Expected<std::unique_ptr<sim::Simulator>> created =
      sim::Simulator::Create(inputs->world, inputs->camera, options,
                             seed >= 0 ? std::optional<std::uint64_t>(seed) : std::nullopt);
  if (!created) {
    io.Error(created.error().message);
    return 2;
  }
  sim::Simulator& sim = **created;
  const RobotTopics topics = io.Topics();
  SimOutputs ros_out(io, topics, wall_stamps);

  const auto wall_start = std::chrono::steady_clock::now();
  app::RouteTruth route_truth(sim.scene(), inputs->world);
  std::vector<Eigen::Vector2d> true_path{sim.true_pose().translation()};
  std::vector<double> lateral;  // on straight curb stretches, moving
  std::size_t hint = 0;         // the reference's segment nearest the robot
  const double set_distance = inputs->world.route.start_curb_distance;
  double next_frame = 0.0, next_odometry = 0.0, next_sonar = 0.0, next_truth = 0.0;
  bool watchdog_stopped = false;
  int frames = 0, watchdog_stops = 0;
  io.Info(fmt::format("omniguide_sim_ros: {} ({} phase) at {:.1f}x real time, frames on {}",
                      world_path, phase, rate, topics.image));
  while (io.ok() && sim.time() < max_time) {
    const double t = sim.time();
    ros_out.Clock(t);
    if (const std::optional<double> exposure = ros_out.TakeExposure()) {
      if (Status s = sim.camera().SetExposure(*exposure); !s) {
        io.Warn("exposure refused: " + s.error().message);
      }
    }
    // RosAria's watchdog: no command for 600 ms stops the robot.
    const SimOutputs::Twist twist = ros_out.LatestTwist();
    robot::VelocityCommand command;
    if (t - twist.received <= watchdog) {
      command = twist.command;
      watchdog_stopped = false;
    } else if (!watchdog_stopped && twist.count > 0) {
      watchdog_stopped = true;
      ++watchdog_stops;
      io.Warn(
          fmt::format("no cmd_vel for {:.1f} s at t = {:.2f} s: stopped (watchdog)", watchdog, t));
    }
    if (Status s = sim.drive().Command(command); !s) {
      io.Warn("command refused: " + s.error().message);
    }
    // How the node answered each fault: the first zero twist it sent after the fault began,
    // and the first moving one after it ended.
    if (twist.count > 0) {
      const bool zero = twist.command.linear == 0.0 && twist.command.angular == 0.0;
      for (Fault& f : faults) {
        if (!f.stopped && t >= f.start && zero && twist.received >= f.start) f.stopped = t;
        if (f.stopped && !f.moving && t >= f.end && !zero && twist.received >= f.end) {
          f.moving = t;
        }
      }
    }
    if (t >= next_frame - 1e-9) {
      next_frame += 1.0 / frame_rate;
      if (!active("camera_stop", t)) {
        Expected<robot::OmniFrame> frame = sim.camera().Capture();
        if (frame) ros_out.Image(frame->image, t, frames++);
      }
    }
    if (t >= next_odometry - 1e-9) {
      next_odometry += 1.0 / odometry_rate;
      const robot::Odometry o = sim.drive().ReadOdometry();
      if (!active("odometry_stop", t)) ros_out.Odometry(o.pose, o.velocity, t);
      const sim::GuidedPersonModel* person = sim.guided_person();
      ros_out.Truth(sim.true_pose(),
                    person ? std::optional<Eigen::Vector2d>(person->position()) : std::nullopt, t);
    }
    if (t >= next_sonar - 1e-9) {
      next_sonar += 0.04;
      if (active("sonar_garbage", t)) {
        ros_out.SonarGarbage(sim.sonar().Read(), t, options.sonar.max_range, garbage_sent++);
      } else {
        ros_out.Sonar(sim.sonar().Read(), t, options.sonar.max_range);
      }
    }
    if (t >= next_truth - 1e-9) {
      next_truth += 0.1;
      const Pose2& pose = sim.true_pose();
      route_truth.ObserveBody(pose);
      if ((pose.translation() - true_path.back()).norm() >= 0.1) {
        true_path.push_back(pose.translation());
      }
      const sim::RouteLocation at = sim.scene().route().Locate(pose.translation());
      const bool moving = std::abs(sim.drive().ReadOdometry().velocity.linear) > 0.1;
      if (moving && route_truth.StraightCurbAt(at.s)) {
        lateral.push_back(
            reference.empty()
                ? std::abs(route_truth.CurbDistance(pose.translation()) - set_distance)
                : app::DistanceToPath(reference, pose.translation(), hint));
      }
    }
    sim.Step();
    if (rate > 0.0) {
      std::this_thread::sleep_until(wall_start +
                                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(sim.time() / rate)));
    }
  }

  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  json truth = {{"world", world_path},
                {"phase", phase},
                {"sim_s", sim.time()},
                {"wall_s", wall},
                {"frames", frames},
                {"watchdog_stops", watchdog_stops},
                {"hand_retries", sim.hand_retries()},
                {"curb_contacts", route_truth.curb_contacts()},
                {"min_curb_clearance_m", route_truth.min_curb_clearance()},
                {"left_sidewalk", route_truth.left_sidewalk()},
                {"end", {sim.true_pose().x, sim.true_pose().y}}};
  truth["faults"] = json::array();
  for (const Fault& f : faults) {
    truth["faults"].push_back(
        {{"kind", f.kind},
         {"start_s", f.start},
         {"end_s", f.end},
         {"stopped_after_s", f.stopped ? json(*f.stopped - f.start) : json(nullptr)},
         {"moving_again_after_s", f.moving ? json(*f.moving - f.end) : json(nullptr)}});
  }
  truth["true_path"] = json::array();
  for (const Eigen::Vector2d& p : true_path) truth["true_path"].push_back({p.x(), p.y()});
  if (!lateral.empty()) {
    double sum = 0.0;
    for (double v : lateral) sum += v * v;
    truth["lateral_rms_m"] = std::sqrt(sum / lateral.size());
    truth["lateral_p95_m"] = app::Percentile(lateral, 0.95);
  }
  if (!reference.empty()) {
    truth["arrival_error_m"] = (sim.true_pose().translation() - reference.back()).norm();
  }
  if (!truth_path.empty()) {
    if (Status s = WriteFileAtomically(truth_path, truth.dump(1) + "\n"); !s) {
      io.Error(s.error().message);
      return 1;
    }
  }
  io.Info(fmt::format("omniguide_sim_ros: stopped at t = {:.1f} s after {} frames", sim.time(),
                      frames));
  return 0;
}

}  // namespace
}  // namespace omniguide::ros_adapter

int main(int argc, char** argv) { return omniguide::ros_adapter::Run(argc, argv); }
