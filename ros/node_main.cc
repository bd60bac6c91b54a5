// omniguide_ros: the teach and guide missions on a ROS 1 robot (issue 13). The same
// mission::TeachMission / GuideMission the CLI runs on the simulator, here on RosRobot's
// topics (RosAria's names by default); see docs/robot.md.
//
//   rosrun … omniguide_ros _mode:=teach _map:=route.json [_start_curb_distance:=1.0]
//   rosrun … omniguide_ros _mode:=guide _map:=route.json [_sidewalk_width:=3.0]
//
// Publishes on ~state (std_msgs/String, one JSON object a cycle: mode, segment, speed-sync
// region, the command sent, the stop reason, input health), ~guide_line and ~obstacles
// (visualization_msgs/Marker[Array], base_link), ~taught_path and ~path (nav_msgs/Path, odom),
// and the camera mount as a static tf (base_link → omni_camera). A stall watchdog sends a zero
// twist whenever the mission has sent no command for ~stall_timeout s of wall time.
#include <fmt/format.h>
#include <atomic>
#include <cmath>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "app/mission_setup.h"
#include "mission_options.h"
#include "node_io.h"
#include "omniguide/core/text_io.h"
#include "omniguide/mission/guide.h"
#include "omniguide/mission/teach.h"
#include "omniguide/nav/path_map.h"
#include "robot_handle.h"

namespace omniguide::ros_adapter {
namespace {

using nlohmann::json;

json HealthJson(const InputHealth& h) {
  return {{"frames", h.frames},
          {"odometry", h.odometry},
          {"sonar", h.sonar},
          {"refused", h.refused},
          {"last_refusal", h.last_refusal}};
}

std::vector<ObstacleBox> Boxes(const std::vector<vision::DetectedObstacle>& seen) {
  std::vector<ObstacleBox> boxes;
  for (const vision::DetectedObstacle& d : seen) {
    const vision::ObstacleMeasurement& m = d.measurement;
    boxes.push_back({m.nearest_distance, m.depth, m.y_right, m.y_left, m.height, d.blocking});
  }
  return boxes;
}

int Run(int argc, char** argv) {
  NodeIo io(argc, argv, "omniguide", 2);
  const std::string mode = io.Param("mode", std::string("guide"));
  const std::string map_path = io.Param("map", std::string());
  const std::string summary_path = io.Param("summary", std::string());
  if (mode != "teach" && mode != "guide") {
    io.Error("~mode must be teach or guide, not '" + mode + "'");
    return 2;
  }
  if (map_path.empty()) {
    io.Error("~map is required: where teach writes map.json, or what guide follows");
    return 2;
  }
  Expected<app::RobotInputs> inputs = app::LoadRobotInputs(io.Param("camera", std::string()),
                                                           io.Param("odometer_data", std::string()),
                                                           io.Param("calibration", std::string()));
  if (!inputs) {
    io.Error(inputs.error().message);
    return 2;
  }
  RosRobotOptions robot_options;
  robot_options.topics = io.Topics();
  robot_options.frame_wait = io.Param("frame_wait", robot_options.frame_wait);
  robot_options.late_frame = io.Param("late_frame", robot_options.late_frame);
  std::string reason;
  if (!robot_options.IsValid(&reason)) {
    io.Error(reason);
    return 2;
  }
  const double stall_timeout = io.Param("stall_timeout", 0.5);
  const double data_timeout = io.Param("data_timeout", 30.0);
  // s of wall time with ROS time standing still (sim time whose /clock stopped: the simulator
  // died or hung) before the node gives up, once data has come.
  const double clock_timeout = io.Param("clock_timeout", 5.0);
  const bool curb_on_right = io.Param("curb_side", std::string("right")) != "left";
  if (!(stall_timeout > 0.0) || !(data_timeout > 0.0) || !(clock_timeout > 0.0)) {
    io.Error("~stall_timeout, ~data_timeout and ~clock_timeout must be > 0 s");
    return 2;
  }

  std::unique_ptr<RosRobotHandle> robot_owner = MakeRosRobot(robot_options);
  RosRobotHandle& robot = *robot_owner;
  GuideNodeOutputs outputs(io);
  outputs.Mount(inputs->perception_camera.T_base_cam());

  // The stall watchdog: the mission's own cycle stalling (a long computation, a hang) must
  // stop the robot; the robot's 600 ms watchdog is only the last resort. The ticker is
  // declared after what the tick uses, so it stops first when Run returns (before it did
  // not: the tick ran on the spinner, which ~NodeIo stops last, against a destroyed robot;
  // ros_integration's faults run died of it once, "corrupted double-linked list").
  std::atomic<bool> stalled{false};
  // The same tick ends every wait when the node gives up: on SIGINT / SIGTERM (a mission
  // waiting for a frame in sim time would not see the signal) and when ROS time stood still
  // for clock_timeout s after data came (clock_armed).
  std::atomic<bool> clock_armed{false}, clock_stopped{false};
  double last_ros_time = io.now(), last_ros_time_change = io.wall_now();
  const NodeIo::Ticker stall_watchdog = io.EveryWall(0.1, [&] {
    if (NodeIo::stop_requested()) robot.Interrupt();
    const double ros_time = io.now(), wall = io.wall_now();
    if (ros_time != last_ros_time || !clock_armed) {
      last_ros_time = ros_time;
      last_ros_time_change = wall;
    } else if (wall - last_ros_time_change > clock_timeout && !clock_stopped.exchange(true)) {
      io.Error(
          fmt::format("ROS time has stood at {:.2f} s for {:.0f} s of wall time: is the "
                      "/clock publisher (omniguide_sim_ros) still running? Giving up.",
                      ros_time, clock_timeout));
      robot.Interrupt();
    }
    if (robot.SinceLastCommand() > stall_timeout) {
      robot.PublishStop();
      if (!stalled.exchange(true)) {
        io.Warn(fmt::format("no command for {:.1f} s: zero twist sent (stall watchdog)",
                            stall_timeout));
      }
    } else {
      stalled = false;
    }
  });

  if (Status s = robot.WaitForData(data_timeout); !s) {
    io.Error(s.error().message);
    return 1;
  }
  clock_armed = true;
  io.Info("omniguide_ros: " + mode + ", frames on " + robot_options.topics.image +
          ", odometry on " + robot_options.topics.odometry);

  std::vector<Pose2> guided;
  std::vector<double> latencies_ms;
  const auto publish_state = [&](json state) {
    state["health"] = HealthJson(robot.health());
    state["stalled"] = stalled.load();
    outputs.State(state.dump());
  };
  // A cycle's latency: from the stamp of its frame to the command's publication.
  const auto latency_now = [&] {
    const double ms = robot.SinceLastFrameStamp() * 1e3;
    if (std::isfinite(ms)) latencies_ms.push_back(ms);
    return std::isfinite(ms) ? json(ms) : json(nullptr);
  };
  // What every cycle of either mission publishes: the path so far, the guide line, and the
  // state's common fields (the mission adds its own).
  const auto cycle_state = [&](robot::Time time, const char* cycle_mode, const Pose2& pose,
                               const nav::GuideObservation& guide,
                               const robot::VelocityCommand& sent, const std::string& stop) {
    const json latency = latency_now();
    guided.push_back(pose);
    if (guided.size() % 5 == 0) outputs.Path(guided);
    outputs.GuideLine(guide.found, guide.gamma, guide.distance, curb_on_right);
    return json{{"time", time},
                {"mode", cycle_mode},
                {"command", {{"linear", sent.linear}, {"angular", sent.angular}}},
                {"stop_reason", stop},
                {"latency_ms", latency}};
  };
  const auto advance = [&robot, &clock_stopped](double cycle_period) {
    return [&robot, &clock_stopped, cycle_period](double dt) {
      const auto check = [&] {
        if (clock_stopped) throw std::runtime_error("ROS time stopped (no /clock)");
        if (NodeIo::stop_requested() || robot.interrupted()) {
          throw std::runtime_error("stop requested");
        }
      };
      check();
      robot.Advance(dt, cycle_period);
      check();
    };
  };
  // The run's parameters first on ~inputs, so a bag of it replays alone (omniguide replay).
  const std::string calibration_path = io.Param("calibration", std::string());
  const auto log_start = [&](json parameters) {
    json start = {{"c", "start"},
                  {"mode", mode},
                  {"camera_yaml", inputs->camera_yaml},
                  {"image_topic", robot_options.topics.image},
                  {"parameters", parameters}};
    if (!calibration_path.empty()) {
      Expected<std::string> text = ReadFile(calibration_path);
      if (text) start["calibration_yaml"] = *text;
    }
    robot.LogInput(start.dump());
  };
  if (io.Param("wait_for_recorder", false)) {
    if (!robot.WaitForInputSubscriber(io.Param("recorder_timeout", 30.0))) {
      io.Error("~wait_for_recorder: nothing subscribed to ~inputs");
      return 1;
    }
    // Its subscription to the camera topic is made in the same pass; give the connections a
    // moment, so the first frame the mission takes is in the bag.
    std::this_thread::sleep_for(std::chrono::duration<double>(io.Param("recorder_settle", 1.0)));
    io.Info("a recorder is on ~inputs");
  }
  json summary;
  summary["mode"] = mode;
  bool completed = false;
  try {
    if (mode == "teach") {
      TeachParameters parameters;
      parameters.start_curb_distance = io.Param("start_curb_distance", 1.0);
      parameters.curb_on_right = curb_on_right;
      parameters.max_time = io.Param("max_time", parameters.max_time);
      const mission::TeachOptions options = TeachOptionsFor(parameters);
      const double start_curb_distance = parameters.start_curb_distance;
      log_start({{"start_curb_distance", parameters.start_curb_distance},
                 {"curb_on_right", parameters.curb_on_right},
                 {"max_time", parameters.max_time}});
      mission::TeachMission mission(robot, robot, robot, inputs->perception_camera,
                                    inputs->odometer.model, options);
      const auto observe = [&](const mission::CycleRecord& r) {
        json state = cycle_state(r.time, mission::ToString(r.mode), r.corrected, r.guide, r.sent,
                                 r.stop_reason);
        state["follower"] = nav::ToString(r.follower);
        state["guide_found"] = r.guide.found;
        publish_state(std::move(state));
      };
      Expected<mission::TeachResult> taught =
          mission.Run(start_curb_distance, advance(options.cycle_period), observe);
      robot.PublishStop();
      if (!taught) {
        io.Error("teach: " + taught.error().message);
        return 1;
      }
      mission::TeachResult& result = *taught;
      result.map.camera_yaml = inputs->camera_yaml;
      if (Status s = nav::SaveMap(result.map, map_path); !s) {
        io.Error(s.error().message);
        return 1;
      }
      completed = result.completed;
      summary.update({{"completed", result.completed},
                      {"reason", result.reason},
                      {"nodes", result.map.nodes.size()},
                      {"planned_nodes", result.map.planned.size()},
                      {"distance_m", result.distance},
                      {"cycles", result.cycles},
                      {"log", result.log}});
      io.Info(fmt::format("taught: {} nodes ({} planned) over {:.1f} m, {}",
                          result.map.nodes.size(), result.map.planned.size(), result.distance,
                          result.completed ? "finished by hand" : result.reason));
    } else {
      Expected<nav::PathMap> map = nav::LoadMap(map_path);
      if (!map) {
        io.Error(map.error().message);
        return 2;
      }
      if (map->planned.size() < 2) {
        io.Error(map_path + ": no planned nodes (teach first)");
        return 2;
      }
      std::vector<Pose2> taught;
      for (const nav::PathNode& n : map->planned) {
        taught.push_back(Pose2{n.position.x(), n.position.y(), n.heading});
      }
      outputs.TaughtPath(taught);
      GuideParameters parameters;
      parameters.sidewalk_width = io.Param("sidewalk_width", parameters.sidewalk_width);
      parameters.max_time = io.Param("max_time", parameters.max_time);
      parameters.max_odometry_age = io.Param("max_odometry_age", parameters.max_odometry_age);
      const mission::GuideOptions options = GuideOptionsFor(parameters, *map);
      log_start({{"sidewalk_width", parameters.sidewalk_width},
                 {"max_time", parameters.max_time},
                 {"max_odometry_age", parameters.max_odometry_age},
                 {"map", map_path}});
      mission::GuideMission mission(robot, robot, robot, robot, inputs->perception_camera,
                                    inputs->odometer.model, *map, options);
      const auto observe = [&](const mission::GuideCycle& r) {
        json state = cycle_state(r.time, mission::ToString(r.mode), r.estimate, r.guide, r.sent,
                                 r.stop_reason);
        outputs.Obstacles(Boxes(r.obstacles));
        state["segment"] = r.segment;
        state["region"] = nav::ToString(r.sync.region);
        state["gap_m"] = r.sync.gap ? json(*r.sync.gap) : json(nullptr);
        state["obstacles"] = r.obstacles.size();
        publish_state(std::move(state));
      };
      Expected<mission::GuideResult> result = mission.Run(advance(options.cycle_period), observe);
      robot.PublishStop();
      if (!result) {
        io.Error("guide: " + result.error().message);
        return 1;
      }
      completed = result->completed;
      summary.update({{"completed", result->completed},
                      {"reason", result->reason},
                      {"distance_m", result->distance},
                      {"cycles", result->cycles},
                      {"end_estimate", {result->end_estimate.x, result->end_estimate.y}},
                      {"safety_stops", result->safety_stops},
                      {"obstacle_stops", result->obstacle_stops},
                      {"log", result->log}});
      io.Info(fmt::format("guided: {} after {:.1f} m",
                          result->completed ? std::string("arrived") : result->reason,
                          result->distance));
    }
  } catch (const std::runtime_error& e) {
    // SIGINT / SIGTERM mid-mission: stop the robot and say so (no map is written).
    robot.PublishStop();
    io.Warn(std::string("mission ended: ") + e.what());
    return 1;
  }
  outputs.Path(guided);
  if (!latencies_ms.empty()) {
    summary["latency_ms_p50"] = app::Percentile(latencies_ms, 0.5);
    summary["latency_ms_p95"] = app::Percentile(latencies_ms, 0.95);
  }
  summary["health"] = HealthJson(robot.health());
  if (!summary_path.empty()) {
    if (Status s = WriteFileAtomically(summary_path, summary.dump(2) + "\n"); !s) {
      io.Error(s.error().message);
      return 1;
    }
  }
  return completed ? 0 : 1;
}

}  // namespace
}  // namespace omniguide::ros_adapter

int main(int argc, char** argv) { return omniguide::ros_adapter::Run(argc, argv); }
