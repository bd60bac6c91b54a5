// omniguide_ros: the teach and guide missions on a ROS 1 robot. The same
// mission::TeachMission / GuideMission the CLI runs on the simulator, here on RosRobot's
// topics (RosAria's names by default); see docs/robot.md.
//
//   rosrun … omniguide_ros _mode:=teach _map:=route.json [_start_curb_distance:=1.0]
//   rosrun … omniguide_ros _mode:=guide _map:=route.json [_sidewalk_width:=3.0]
//
// Publishes on ~state (std_msgs/String, one JSON object a cycle: mode, segment, speed-sync
// region, the command sent, the stop reason, input health; in guide mode the cycle's guidance
// events), ~guide_line and ~obstacles
// (visualization_msgs/Marker[Array], base_link), ~taught_path and ~path (nav_msgs/Path, odom),
// and the camera mount as a static tf (base_link → omni_camera). A stall watchdog sends a zero
// twist whenever the mission has sent no command for ~stall_timeout s of wall time.
#include <fmt/format.h>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "mission_options.h"
#include "node_io.h"
#include "omniguide/app/mission_setup.h"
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

// The node's parameters, read and checked (a bad one is exit 2).
struct NodeParameters {
  std::string mode, map_path, summary_path, calibration_path;
  RosRobotOptions robot;
  double stall_timeout = 0.5, data_timeout = 30.0;
  // s of wall time with ROS time standing still (sim time whose /clock stopped: the simulator
  // died or hung) before the node gives up, once data has come.
  double clock_timeout = 5.0;
  CurbSide curb_side = CurbSide::kRight;
};

Expected<NodeParameters> ReadParameters(NodeIo& io) {
  NodeParameters p;
  p.mode = io.Param("mode", std::string("guide"));
  p.map_path = io.Param("map", std::string());
  p.summary_path = io.Param("summary", std::string());
  p.calibration_path = io.Param("calibration", std::string());
  if (p.mode != "teach" && p.mode != "guide") {
    return Error::InvalidInput("~mode must be teach or guide, not '" + p.mode + "'");
  }
  if (p.map_path.empty()) {
    return Error::InvalidInput(
        "~map is required: where teach writes map.json, or what guide follows");
  }
  p.robot.topics = io.Topics();
  p.robot.frame_wait = io.Param("frame_wait", p.robot.frame_wait);
  p.robot.late_frame = io.Param("late_frame", p.robot.late_frame);
  std::string reason;
  if (!p.robot.IsValid(&reason)) return Error::InvalidInput(reason);
  p.stall_timeout = io.Param("stall_timeout", p.stall_timeout);
  p.data_timeout = io.Param("data_timeout", p.data_timeout);
  p.clock_timeout = io.Param("clock_timeout", p.clock_timeout);
  const std::optional<CurbSide> curb_side =
      CurbSideFromString(io.Param("curb_side", std::string("right")));
  if (!curb_side) return Error::InvalidInput("~curb_side must be right or left");
  p.curb_side = *curb_side;
  if (!(p.stall_timeout > 0.0) || !(p.data_timeout > 0.0) || !(p.clock_timeout > 0.0)) {
    return Error::InvalidInput("~stall_timeout, ~data_timeout and ~clock_timeout must be > 0 s");
  }
  return p;
}

// One mission on the ROS robot: the watchdog, what every cycle publishes, the mission, the
// summary.
class MissionNode {
 public:
  MissionNode(NodeIo& io, const NodeParameters& p, const app::RobotInputs& inputs)
      : io_(io),
        p_(p),
        inputs_(inputs),
        robot_owner_(MakeRosRobot(p.robot)),
        robot_(*robot_owner_),
        outputs_(io),
        last_ros_time_(io.now()),
        last_ros_time_change_(io.wall_now()),
        // The stall watchdog: the mission's own cycle stalling (a long computation, a hang)
        // must stop the robot; the robot's 600 ms watchdog is only the last resort. Declared
        // last, it stops first, before what its tick uses is destroyed.
        stall_watchdog_(io.EveryWall(0.1, [this] { Tick(); })) {
    outputs_.Mount(inputs.perception_camera.T_base_cam());
  }

  int Run();

 private:
  // The watchdog's tick. It also ends every wait when the node gives up: on SIGINT / SIGTERM
  // (a mission waiting for a frame in sim time would not see the signal) and when ROS time
  // stood still for clock_timeout s after data came (clock_armed_).
  void Tick() {
    if (NodeIo::stop_requested()) robot_.Interrupt();
    const double ros_time = io_.now(), wall = io_.wall_now();
    if (ros_time != last_ros_time_ || !clock_armed_) {
      last_ros_time_ = ros_time;
      last_ros_time_change_ = wall;
    } else if (wall - last_ros_time_change_ > p_.clock_timeout && !clock_stopped_.exchange(true)) {
      io_.Error(
          fmt::format("ROS time has stood at {:.2f} s for {:.0f} s of wall time: is the "
                      "/clock publisher (omniguide_sim_ros) still running? Giving up.",
                      ros_time, p_.clock_timeout));
      robot_.Interrupt();
    }
    if (robot_.SinceLastCommand() > p_.stall_timeout) {
      robot_.PublishStop();
      if (!stalled_.exchange(true)) {
        io_.Warn(fmt::format("no command for {:.1f} s: zero twist sent (stall watchdog)",
                             p_.stall_timeout));
      }
    } else {
      stalled_ = false;
    }
  }
  void PublishState(json state) {
    state["health"] = HealthJson(robot_.health());
    state["stalled"] = stalled_.load();
    outputs_.State(state.dump());
  }
  // What every cycle of either mission publishes: the path so far, the guide line, and the
  // state's common fields (the mission adds its own). The latency: from the stamp of the
  // cycle's frame to the command's publication.
  json CycleState(robot::Time time, const char* cycle_mode, const Pose2& pose,
                  const nav::GuideObservation& guide, const robot::VelocityCommand& sent,
                  const std::string& stop) {
    const double ms = robot_.SinceLastFrameStamp() * 1e3;
    if (std::isfinite(ms)) latencies_ms_.push_back(ms);
    const json latency = std::isfinite(ms) ? json(ms) : json(nullptr);
    guided_.push_back(pose);
    if (guided_.size() % 5 == 0) outputs_.Path(guided_);
    outputs_.GuideLine(guide.found, guide.gamma, guide.distance, p_.curb_side);
    return json{{"time", time},
                {"mode", cycle_mode},
                {"command", {{"linear", sent.linear}, {"angular", sent.angular}}},
                {"stop_reason", stop},
                {"latency_ms", latency}};
  }
  // The mission's advance: ROS time passing, or an exception when the node gives up.
  std::function<void(double)> Advance(double cycle_period) {
    return [this, cycle_period](double dt) {
      const auto check = [&] {
        if (clock_stopped_) throw std::runtime_error("ROS time stopped (no /clock)");
        if (NodeIo::stop_requested() || robot_.interrupted()) {
          throw std::runtime_error("stop requested");
        }
      };
      check();
      robot_.Advance(dt, cycle_period);
      check();
    };
  }
  // The run's parameters first on ~inputs, so a bag of it replays alone (omniguide replay).
  void LogStart(json parameters) {
    json start = {{"c", "start"},
                  {"mode", p_.mode},
                  {"camera_yaml", inputs_.camera_yaml},
                  {"image_topic", p_.robot.topics.image},
                  {"parameters", parameters}};
    if (!p_.calibration_path.empty()) {
      Expected<std::string> text = ReadFile(p_.calibration_path);
      if (text) start["calibration_yaml"] = *text;
    }
    robot_.LogInput(start.dump());
  }
  bool WaitForRecorder() {
    if (!io_.Param("wait_for_recorder", false)) return true;
    if (!robot_.WaitForInputSubscriber(io_.Param("recorder_timeout", 30.0))) {
      io_.Error("~wait_for_recorder: nothing subscribed to ~inputs");
      return false;
    }
    // Its subscription to the camera topic is made in the same pass; give the connections a
    // moment, so the first frame the mission takes is in the bag.
    std::this_thread::sleep_for(std::chrono::duration<double>(io_.Param("recorder_settle", 1.0)));
    io_.Info("a recorder is on ~inputs");
    return true;
  }
  int Teach(json& summary, bool& completed);
  int Guide(json& summary, bool& completed);
  int Finish(json summary, bool completed);

  NodeIo& io_;
  const NodeParameters& p_;
  const app::RobotInputs& inputs_;
  std::unique_ptr<RosRobotHandle> robot_owner_;
  RosRobotHandle& robot_;
  GuideNodeOutputs outputs_;
  std::atomic<bool> stalled_{false};
  std::atomic<bool> clock_armed_{false}, clock_stopped_{false};
  double last_ros_time_ = 0.0, last_ros_time_change_ = 0.0;
  std::vector<Pose2> guided_;
  std::vector<double> latencies_ms_;
  const NodeIo::Ticker stall_watchdog_;
};

// Exit codes as Run's; -1: the mission ran (completed says how).
int MissionNode::Teach(json& summary, bool& completed) {
  TeachParameters parameters;
  parameters.start_curb_distance = io_.Param("start_curb_distance", 1.0);
  parameters.curb_side = p_.curb_side;
  parameters.max_time = io_.Param("max_time", parameters.max_time);
  const mission::TeachOptions options = TeachOptionsFor(parameters);
  LogStart({{"start_curb_distance", parameters.start_curb_distance},
            {"curb_on_right", parameters.curb_side == CurbSide::kRight},
            {"max_time", parameters.max_time}});
  mission::TeachMission mission(robot_, robot_, robot_, inputs_.perception_camera,
                                inputs_.odometer.model, options);
  const auto observe = [&](const mission::CycleRecord& r) {
    json state =
        CycleState(r.time, mission::ToString(r.mode), r.corrected, r.guide, r.sent, r.stop_reason);
    state["follower"] = nav::ToString(r.follower);
    state["guide_found"] = r.guide.found;
    PublishState(std::move(state));
  };
  Expected<mission::TeachResult> taught =
      mission.Run(parameters.start_curb_distance, Advance(options.cycle_period), observe);
  robot_.PublishStop();
  if (!taught) {
    io_.Error("teach: " + taught.error().message);
    return 1;
  }
  mission::TeachResult& result = *taught;
  result.map.camera_yaml = inputs_.camera_yaml;
  if (Status s = nav::SaveMap(result.map, p_.map_path); !s) {
    io_.Error(s.error().message);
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
  io_.Info(fmt::format("taught: {} nodes ({} planned) over {:.1f} m, {}", result.map.nodes.size(),
                       result.map.planned.size(), result.distance,
                       result.completed ? "finished by hand" : result.reason));
  return -1;
}

int MissionNode::Guide(json& summary, bool& completed) {
  Expected<nav::PathMap> map = nav::LoadMap(p_.map_path);
  if (!map) {
    io_.Error(map.error().message);
    return 2;
  }
  if (Status s = mission::CheckGuideMap(*map, p_.map_path); !s) {
    io_.Error(s.error().message);
    return 2;
  }
  for (const std::string& warning :
       mission::GuideMapWarnings(*map, p_.map_path, inputs_.camera_yaml, inputs_.camera_path)) {
    io_.Warn(warning);
  }
  std::vector<Pose2> taught;
  for (const nav::PathNode& n : map->planned) {
    taught.push_back(Pose2{n.position.x(), n.position.y(), n.heading});
  }
  outputs_.TaughtPath(taught);
  GuideParameters parameters;
  parameters.sidewalk_width = io_.Param("sidewalk_width", parameters.sidewalk_width);
  parameters.max_time = io_.Param("max_time", parameters.max_time);
  parameters.max_odometry_age = io_.Param("max_odometry_age", parameters.max_odometry_age);
  const mission::GuideOptions options = GuideOptionsFor(parameters, *map);
  LogStart({{"sidewalk_width", parameters.sidewalk_width},
            {"max_time", parameters.max_time},
            {"max_odometry_age", parameters.max_odometry_age},
            {"map", p_.map_path}});
  mission::GuideMission mission(robot_, robot_, robot_, robot_, inputs_.perception_camera,
                                inputs_.odometer.model, *map, options);
  const auto observe = [&](const mission::GuideCycle& r) {
    json state =
        CycleState(r.time, mission::ToString(r.mode), r.T_map_base, r.guide, r.sent, r.stop_reason);
    outputs_.Obstacles(Boxes(r.obstacles));
    state["segment"] = r.segment;
    state["region"] = nav::ToString(r.sync.region);
    state["gap_m"] = r.sync.gap ? json(*r.sync.gap) : json(nullptr);
    state["obstacles"] = r.obstacles.size();
    // What the mission did since the last cycle, for listeners that react to it (a voice, a
    // logger) without parsing the log.
    json events = json::array();
    for (const mission::GuidanceEvent& e : r.events) {
      events.push_back({{"time", e.time}, {"kind", mission::ToString(e.kind)}, {"text", e.text}});
    }
    state["events"] = std::move(events);
    PublishState(std::move(state));
  };
  Expected<mission::GuideResult> result =
      mission.Run(Advance(options.timing.cycle_period), observe);
  robot_.PublishStop();
  if (!result) {
    io_.Error("guide: " + result.error().message);
    return 1;
  }
  completed = result->completed;
  summary.update({{"completed", result->completed},
                  {"reason", result->reason},
                  {"distance_m", result->distance},
                  {"cycles", result->cycles},
                  {"end_estimate", {result->T_map_base_end.x, result->T_map_base_end.y}},
                  {"safety_stops", result->safety_stops},
                  {"obstacle_stops", result->obstacle_stops},
                  {"log", result->log}});
  io_.Info(fmt::format("guided: {} after {:.1f} m",
                       result->completed ? std::string("arrived") : result->reason,
                       result->distance));
  return -1;
}

int MissionNode::Finish(json summary, bool completed) {
  outputs_.Path(guided_);
  if (!latencies_ms_.empty()) {
    summary["latency_ms_p50"] = Percentile(latencies_ms_, 0.5, PercentileRule::kNearestRank, 0.0);
    summary["latency_ms_p95"] = Percentile(latencies_ms_, 0.95, PercentileRule::kNearestRank, 0.0);
  }
  summary["health"] = HealthJson(robot_.health());
  if (!p_.summary_path.empty()) {
    if (Status s = WriteFileAtomically(p_.summary_path, summary.dump(2) + "\n"); !s) {
      io_.Error(s.error().message);
      return 1;
    }
  }
  return completed ? 0 : 1;
}

int MissionNode::Run() {
  if (Status s = robot_.WaitForData(p_.data_timeout); !s) {
    io_.Error(s.error().message);
    return 1;
  }
  clock_armed_ = true;
  io_.Info("omniguide_ros: " + p_.mode + ", frames on " + p_.robot.topics.image + ", odometry on " +
           p_.robot.topics.odometry);
  if (!WaitForRecorder()) return 1;
  json summary;
  summary["mode"] = p_.mode;
  bool completed = false;
  try {
    const int code = p_.mode == "teach" ? Teach(summary, completed) : Guide(summary, completed);
    if (code >= 0) return code;
  } catch (const std::runtime_error& e) {
    // SIGINT / SIGTERM mid-mission: stop the robot and say so (no map is written).
    robot_.PublishStop();
    io_.Warn(std::string("mission ended: ") + e.what());
    return 1;
  }
  return Finish(std::move(summary), completed);
}

int Run(int argc, char** argv) {
  NodeIo io(argc, argv, "omniguide", 2);
  Expected<NodeParameters> parameters = ReadParameters(io);
  if (!parameters) {
    io.Error(parameters.error().message);
    return 2;
  }
  Expected<app::RobotInputs> inputs =
      app::LoadRobotInputs(io.Param("camera", std::string()),
                           io.Param("odometer_data", std::string()), parameters->calibration_path);
  if (!inputs) {
    io.Error(inputs.error().message);
    return 2;
  }
  MissionNode node(io, *parameters, *inputs);
  return node.Run();
}

}  // namespace
}  // namespace omniguide::ros_adapter

int main(int argc, char** argv) { return omniguide::ros_adapter::Run(argc, argv); }
