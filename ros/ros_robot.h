// The ROS side of RosRobotHandle (robot_handle.h): C++17, ROS headers.
#pragma once

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

#include "robot_handle.h"

namespace omniguide::ros_adapter {

class RosRobot : public RosRobotHandle {
 public:
  RosRobot(ros::NodeHandle& node, const RosRobotOptions& options);
  /// Unsubscribes first: the callbacks run on the spinner and use the members declared
  /// after the subscribers, which would otherwise be destroyed while one still runs.
  ~RosRobot() override;

  // robot::Clock: ROS time since construction.
  robot::Time Now() const override;
  // robot::OmniCamera
  Expected<robot::OmniFrame> Capture() override;
  double exposure() const override;
  Status SetExposure(double exposure) override;
  std::pair<double, double> exposure_range() const override { return options_.exposure_range; }
  // robot::DriveBase
  Status Command(const robot::VelocityCommand& command) override;
  robot::Odometry ReadOdometry() const override;
  const robot::DriveLimits& limits() const override { return options_.limits; }
  // robot::SonarRing
  robot::SonarScan Read() override;

  void Advance(double seconds, double cycle_period) override;
  Status WaitForData(double timeout) const override;
  double SinceLastCommand() const override;
  void PublishStop() override;
  InputHealth health() const override;
  double SinceLastFrameStamp() const override;
  void LogInput(const std::string& json) override;
  bool WaitForInputSubscriber(double timeout) const override;
  void Interrupt() override;
  bool interrupted() const override { return interrupted_; }

 private:
  /// ROS is up and nobody gave up: what every wait loop checks.
  bool Going() const { return ros::ok() && !interrupted_; }
  void OnImage(const sensor_msgs::ImageConstPtr& message);
  void OnOdometry(const nav_msgs::OdometryConstPtr& message);
  void OnSonar(const sensor_msgs::PointCloudConstPtr& message);
  double SessionTime(const ros::Time& stamp) const { return (stamp - start_).toSec(); }
  /// Publishes a clock request (RosRobotOptions::clock_request_topic): ROS time may run to
  /// `until`, or stop at a frame stamped after `after_frame` when that is set. With mutex_
  /// held (it names the last twist).
  void RequestTime(const ros::Time& until, const std::optional<ros::Time>& after_frame);
  /// While waiting for a new frame until `until`: a clock request for it, unless one was
  /// already made since the newest frame arrived (`requested_after`, the wait's own).
  /// With mutex_ held.
  void RequestFrameOrTime(const ros::Time& until, std::optional<ros::Time>& requested_after);
  /// Whether latest_image_ is a new frame: newer than the last frame captured and stamped
  /// from `earliest`. With mutex_ held.
  bool NextFrameIn(const ros::Time& earliest) const;
  /// Logs the failed capture (unlocking `lock` first) and returns its error.
  Error CaptureFailed(const std::string& why, std::unique_lock<std::mutex>& lock);

  RosRobotOptions options_;
  ros::Time start_;
  ros::Subscriber image_sub_, odometry_sub_, sonar_sub_;
  ros::Publisher cmd_vel_pub_, exposure_pub_, inputs_pub_, clock_request_pub_;

  mutable std::mutex mutex_;
  mutable std::condition_variable arrived_;
  sensor_msgs::ImageConstPtr latest_image_;
  ros::Time returned_stamp_;  ///< of the last frame Capture returned
  std::optional<robot::Odometry> odometry_;
  ros::Time last_odometry_stamp_;
  robot::SonarScan scan_;
  ros::Time last_sonar_stamp_;
  double exposure_ = 1.0;
  ros::Time exposure_ready_;  ///< frames stamped before this may not have exposure_ yet
  /// (ready from, exposure) of each exposure set, oldest first.
  std::deque<std::pair<ros::Time, double>> exposure_history_;
  std::chrono::steady_clock::time_point last_command_wall_;
  ros::Time cycle_start_;
  double elapsed_ = 0.0;       ///< s of advance since cycle_start_
  bool cycle_waited_ = false;  ///< Advance ended a cycle and nothing was captured since
  InputHealth health_;
  robot::VelocityCommand last_twist_;  ///< published on cmd_vel, stops included
  std::uint64_t clock_requests_ = 0;
  std::atomic<bool> interrupted_{false};
};

}  // namespace omniguide::ros_adapter
