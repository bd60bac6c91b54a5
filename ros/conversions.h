// Between ROS 1 messages and omniguide's robot types. Pure functions: no node, no
// master, so they are unit-tested on their own (conversions_test.cc).
//
// RosAria's conventions (the defaults): `/RosAria/pose` is nav_msgs/Odometry in the odometer's
// frame (REP-103: x forward, y left, yaw counter-clockwise), `/RosAria/sonar` is a
// sensor_msgs/PointCloud with one point per transducer where its echo lies in the base frame
// (no echo: the point at the sonar's 5 m maximum), `/RosAria/cmd_vel` a geometry_msgs/Twist.
#pragma once

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud.h>

#include <optional>
#include <string>

#include "omniguide/core/expected.h"
#include "omniguide/robot/interfaces.h"

namespace omniguide::ros_adapter {

/// Yaw (rad) of a quaternion about z; fails on a non-unit or non-finite one.
Expected<double> YawOf(const geometry_msgs::Quaternion& q);

/// The odometry message as the odometer reads it; `distance` is carried over from the
/// previous reading plus the step between them (RosAria reports no distance driven).
/// `stamp` is session time (s). Fails on non-finite values, naming the field.
Expected<robot::Odometry> OdometryFromMessage(const nav_msgs::Odometry& message, double stamp,
                                              const std::optional<robot::Odometry>& previous);

/// A sonar point cloud as a scan. A point's transducer is the channel "transducer" when the
/// message has one (omniguide_sim_ros sends it), else recovered from the Pioneer 3-DX ring
/// geometry (robot::PioneerSonarRing): the transducer whose axis the point lies nearest to,
/// in front of it. Its range is the point's distance from that transducer. Ranges at or beyond
/// `max_range` (m) are no echo. A point that is not finite, that lies behind every transducer,
/// or whose range is not positive is dropped and counted in `rejected`. `stamp` is the
/// message's session time; a channel "stamp_offset" (s, ≤ 0) stamps each reading on its own.
struct SonarConversion {
  robot::SonarScan scan;
  std::array<bool, robot::kSonarCount> present{};  ///< transducers this message reported
  int rejected = 0;
  std::string first_rejection;  ///< why the first rejected point was dropped
};
SonarConversion SonarFromCloud(const sensor_msgs::PointCloud& cloud, double stamp,
                               double max_range);

/// The scan as a cloud in RosAria's form, with the "transducer" and "stamp_offset" channels
/// (what omniguide_sim_ros publishes). No echo: the point at max_range along the axis.
sensor_msgs::PointCloud CloudFromSonar(const robot::SonarScan& scan, double stamp,
                                       double max_range);

/// A BGR frame from an Image message (bgr8, rgb8 or mono8; copied); fails on other encodings
/// or a size that does not match the data.
Expected<cv::Mat> FrameFromImage(const sensor_msgs::Image& image);

/// The frame as a bgr8 Image (copied).
sensor_msgs::Image ImageFromFrame(const cv::Mat& bgr);

geometry_msgs::Twist TwistFromCommand(const robot::VelocityCommand& command);

}  // namespace omniguide::ros_adapter
