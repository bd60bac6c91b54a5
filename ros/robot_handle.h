// The robot interfaces (docs/design.md "robot") on ROS 1 topics, behind a header with
// no ROS in it: ROS 1's message headers need C++17 (they use std::allocator<void>::rebind,
// gone in C++20), the missions are C++20, so only ros/*_io.cc, ros_robot.cc and conversions.cc
// include ROS and are built as C++17; the mains see these interfaces.
//
// Frames from a sensor_msgs/Image topic, odometry from nav_msgs/Odometry, the sonar ring from
// RosAria's PointCloud, velocity out on geometry_msgs/Twist. Each reading keeps its message's
// stamp, so the missions' safety supervisor judges staleness by when things were measured,
// not received. Time is ROS time (sim time under /use_sim_time), as seconds since the robot
// was made. Callbacks run on the node's spinner threads; every method is safe to call from
// the mission's thread meanwhile.
#pragma once

#include <memory>
#include <string>

#include "omniguide/robot/interfaces.h"

namespace omniguide::ros_adapter {

/// The robot's topics, as RosAria and a camera driver name them (both nodes' parameters
/// ~image_topic, ~odometry_topic, ~sonar_topic, ~cmd_vel_topic, ~exposure_topic).
struct RobotTopics {
  std::string image = "/camera/image_raw";
  std::string odometry = "/RosAria/pose";
  std::string sonar = "/RosAria/sonar";
  std::string cmd_vel = "/RosAria/cmd_vel";
  /// std_msgs/Float64: the relative exposure the camera should use (Alg. 5.1).
  std::string exposure = "/camera/exposure";
};

struct RosRobotOptions {
  RobotTopics topics;
  /// s: a frame stamped this long after an exposure request is taken to have it.
  double exposure_settle = 0.1;
  std::pair<double, double> exposure_range{0.05, 8.0};
  double sonar_max_range = 5.0;  ///< m: ARIA's no-echo reading
  /// s: a cycle waits this long past its end for its frame (half a 5 Hz frame period), and
  /// its Capture then fails at once if none came: the cycle's supervisor stops the robot for
  /// the missing frame in that very cycle.
  double late_frame = 0.1;
  /// s: after an exposure change Capture waits this long for a frame that has it.
  double frame_wait = 0.5;
  robot::DriveLimits limits;
  /// std_msgs/String on the node's private namespace (~inputs): every answer the missions got
  /// from the robot, call by call, as one JSON object each (the frame's stamp, not its pixels,
  /// which are on image_topic). A bag of it and of image_topic is what `omniguide replay`
  /// re-runs bit for bit. Empty: not published.
  std::string inputs_topic = "inputs";
  /// std_msgs/String on the node's private namespace (~clock_request): before each wait on
  /// ROS time (Advance, Capture), the time it waits for, whether a new frame ends it, and the
  /// last twist sent, as JSON. A simulator in lockstep (omniguide_sim_ros ~lockstep) lets sim
  /// time run only that far. Empty: not published.
  std::string clock_request_topic = "clock_request";
  bool IsValid(std::string* error) const;
};

/// What arrived and what was refused, for the node's state topic.
struct InputHealth {
  int frames = 0, odometry = 0, sonar = 0;
  int refused = 0;
  std::string last_refusal;  ///< "sonar: point 3 is not finite", …
};

class RosRobotHandle : public robot::OmniCamera,
                       public robot::DriveBase,
                       public robot::SonarRing,
                       public robot::Clock {
 public:
  /// The missions' advance(dt): lets dt of ROS time pass. At the end of a cycle (dt summed
  /// since the cycle began reaching cycle_period) it waits for the next frame, the first
  /// stamped from half a cycle after the last one captured (the cycle locks onto the camera,
  /// so no frame is left waiting), or for late_frame past the cycle's end.
  virtual void Advance(double seconds, double cycle_period) = 0;
  /// Blocks until a frame and an odometry message have arrived, or `timeout` s (wall).
  virtual Status WaitForData(double timeout) const = 0;
  /// s of wall time since the last Command (the stall watchdog's input).
  virtual double SinceLastCommand() const = 0;
  /// Publishes a zero twist (the stall watchdog's stop), without counting as a command.
  virtual void PublishStop() = 0;
  virtual InputHealth health() const = 0;
  /// s of ROS time from the stamp of the frame the last Capture returned until now (NaN
  /// before the first).
  virtual double SinceLastFrameStamp() const = 0;
  /// Publishes a JSON object on the inputs topic, in order with the calls' own (the run's
  /// parameters at its start, for the replay).
  virtual void LogInput(const std::string& json) = 0;
  /// Waits until something subscribes to the inputs topic (a recorder), or `timeout` s (wall).
  virtual bool WaitForInputSubscriber(double timeout) const = 0;
  /// The node gives up (a signal, ROS time that stopped): a wait in progress (Advance,
  /// Capture, WaitForData) and every later one returns at once. Safe from any thread. Without
  /// it a node in sim time whose /clock stopped (the simulator died) waits for ever.
  virtual void Interrupt() = 0;
  virtual bool interrupted() const = 0;
};

/// Subscribes and advertises on the options' topics. ros::init must have run (NodeIo).
std::unique_ptr<RosRobotHandle> MakeRosRobot(const RosRobotOptions& options);

}  // namespace omniguide::ros_adapter
