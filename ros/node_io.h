// The ROS 1 side of omniguide's two nodes, behind a header without ROS in it (see
// robot_handle.h for why): init and parameters, logging, and what each node publishes.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omniguide/core/curb_side.h"
#include "omniguide/core/pose.h"
#include "omniguide/robot/interfaces.h"
#include "robot_handle.h"

namespace omniguide::ros_adapter {

/// ros::init (no SIGINT handler: SIGINT and SIGTERM set stop_requested()), the node handles
/// and an async spinner with `threads` threads. One per process.
class NodeIo {
 public:
  NodeIo(int argc, char** argv, const std::string& name, int threads);
  ~NodeIo();
  NodeIo(const NodeIo&) = delete;
  NodeIo& operator=(const NodeIo&) = delete;

  /// Private (~name) parameters.
  std::string Param(const std::string& name, const std::string& fallback) const;
  double Param(const std::string& name, double fallback) const;
  int Param(const std::string& name, int fallback) const;
  bool Param(const std::string& name, bool fallback) const;
  /// The robot's topic names from the parameters, `defaults` where none is set.
  RobotTopics Topics(const RobotTopics& defaults = {}) const;

  bool ok() const;  ///< ROS is up and no stop was requested
  static bool stop_requested();
  /// ROS time (s) and wall time (s), absolute.
  double now() const;
  double wall_now() const;

  void Info(const std::string& line) const;
  void Warn(const std::string& line) const;
  void Error(const std::string& line) const;

  /// Calls `tick` every `period` s of wall time on the spinner (the stall watchdog) until
  /// the returned ticker is destroyed. Hold it in the scope of whatever `tick` refers to,
  /// declared after those objects: its destructor waits for a tick in progress and no tick
  /// runs after it, so `tick` never sees them destroyed (the spinner outlives them all).
  class Ticker {
   public:
    Ticker(Ticker&&) noexcept;
    Ticker& operator=(Ticker&&) = delete;
    ~Ticker();

   private:
    friend class NodeIo;
    struct Impl;
    explicit Ticker(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
  };
  [[nodiscard]] Ticker EveryWall(double period, std::function<void()> tick);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  friend class GuideNodeOutputs;
  friend class SimOutputs;
};

/// An obstacle box for RViz, base frame (m).
struct ObstacleBox {
  double nearest = 0.0, depth = 0.0, y_right = 0.0, y_left = 0.0, height = 0.0;
  bool blocking = false;
};

/// What omniguide_ros publishes: ~state (std_msgs/String, JSON), ~guide_line
/// (visualization_msgs/Marker), ~obstacles (MarkerArray), ~taught_path and ~path
/// (nav_msgs/Path, frame odom, latched), the static tf base_link → omni_camera.
class GuideNodeOutputs {
 public:
  explicit GuideNodeOutputs(NodeIo& io);
  ~GuideNodeOutputs();
  void State(const std::string& json);
  /// The guide line as found this cycle (Eq. 5.11–5.12), base frame; not found: deleted.
  void GuideLine(bool found, double gamma, double distance, CurbSide curb_side);
  void Obstacles(const std::vector<ObstacleBox>& boxes);
  void TaughtPath(const std::vector<Pose2>& poses);
  void Path(const std::vector<Pose2>& poses);
  void Mount(const Pose3& T_base_cam);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What omniguide_sim_ros publishes and receives (see sim_main.cc): /clock, the camera,
/// odometry, sonar and ground-truth topics out; cmd_vel and exposure requests in.
class SimOutputs {
 public:
  /// `wall_stamps`: stamp with the wall clock and publish no /clock. `request_topic`, when not
  /// empty: the mission node's clock requests, which LatestRequest counts (lockstep).
  SimOutputs(NodeIo& io, const RobotTopics& topics, bool wall_stamps,
             const std::string& request_topic = "");
  ~SimOutputs();
  /// The stamp for sim time t (s): sim time + 1 s (ROS treats 0 as unset), or the wall clock.
  void Clock(double t);
  /// The stamp of sim time t as published, in ns (what the node's clock requests are
  /// compared against).
  std::uint64_t StampNs(double t) const;
  void Image(const cv::Mat& bgr, double t, int sequence);
  void Odometry(const Pose2& pose, const robot::VelocityCommand& velocity, double t);
  void Sonar(const robot::SonarScan& scan, double t, double max_range);
  /// The scan with garbage in it, by `kind` % 3: a NaN point, a point behind its transducer
  /// (a negative range), a stamp a second earlier than the last message's.
  void SonarGarbage(const robot::SonarScan& scan, double t, double max_range, int kind);
  void Truth(const Pose2& pose, const std::optional<Eigen::Vector2d>& person, double t);
  /// The newest cmd_vel and its arrival (sim time, as passed to Clock), if any came.
  struct Twist {
    robot::VelocityCommand command;
    double received = -1e9;
    int count = 0;
  };
  Twist LatestTwist() const;
  /// The mission node's clock requests: how many came, and the newest (JSON text).
  struct ClockRequests {
    std::uint64_t count = 0;
    std::string json;
  };
  ClockRequests LatestRequest() const;
  /// An exposure request received since the last call.
  std::optional<double> TakeExposure();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace omniguide::ros_adapter
