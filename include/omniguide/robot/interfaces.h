// The robot as the mission code sees it (docs/design.md "robot"): a camera, a drive base, a sonar
// ring and a clock. The built-in simulator implements these; adapters to real middleware
// (ROS) implement them outside the core library. Ground truth is never reachable from here.
#pragma once

#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "omniguide/core/expected.h"
#include "omniguide/core/pose.h"
#include "omniguide/robot/footprint.h"

namespace omniguide::robot {

/// Seconds since the start of the session.
using Time = double;

class Clock {
 public:
  virtual ~Clock() = default;
  virtual Time Now() const = 0;
};

/// One omni-camera image (8-bit BGR) with the time it was exposed and its exposure setting.
struct OmniFrame {
  Time stamp = 0.0;
  cv::Mat image;
  double exposure = 1.0;  ///< relative exposure (1 = nominal), in the camera's range
  /// Which pixels hold the scene: CV_8UC1 of the image's size, non-zero where they do. Null:
  /// all of them. A camera that honours OmniCamera::RequestPixels sends only the requested
  /// pixels; the others are undefined.
  std::shared_ptr<const cv::Mat> valid;
};

class OmniCamera {
 public:
  virtual ~OmniCamera() = default;
  virtual Expected<OmniFrame> Capture() = 0;
  /// The pixels the caller will read of the frames it captures from now on (a mask as
  /// OmniFrame::valid; null: every pixel). A camera may then send only those, marking the
  /// frame's `valid`: the simulator renders only them when it runs in step with a mission. A
  /// real camera sends whole frames and may ignore the request, as this default does.
  virtual void RequestPixels(std::shared_ptr<const cv::Mat> /*mask*/) {}
  virtual double exposure() const = 0;
  /// Fails (kInvalidInput) outside exposure_range().
  virtual Status SetExposure(double exposure) = 0;
  /// [min, max] relative exposure.
  virtual std::pair<double, double> exposure_range() const = 0;
};

/// Linear and angular velocity (m/s, rad/s), base frame.
struct VelocityCommand {
  double linear = 0.0;
  double angular = 0.0;
  /// Stop now at the drive's emergency deceleration (ARIA's ESTOP, which overrides the set
  /// deceleration); linear and angular are then 0. The collision monitor's stop.
  bool emergency_stop = false;
};

struct DriveLimits {
  double max_linear = 1.6;     ///< m/s (thesis §2.2.1; firmware cap 2.2 m/s)
  double max_angular = 5.236;  ///< rad/s (300 °/s, thesis)
  double acceleration = 0.3;   ///< m/s² (docs/reference/pioneer3dx.md)
  double deceleration = 0.6;   ///< m/s²
  /// m/s² of an emergency stop. Not in docs/reference/pioneer3dx.md: an assumption, a third of what
  /// rubber tyres on dry paving allow (μ ≈ 0.6: 5.9 m/s²), stated in docs/obstacles.md.
  double emergency_deceleration = 2.0;
  double angular_acceleration = 1.74;  ///< rad/s²
  bool IsValid(std::string* error) const;
};

/// What the wheel encoders report: the odometer's pose (T_world_base as the odometer believes
/// it), the distance driven, and the measured velocities.
struct Odometry {
  Time stamp = 0.0;
  Pose2 pose;
  double distance = 0.0;  ///< m, path length driven
  VelocityCommand velocity;
};

class DriveBase {
 public:
  virtual ~DriveBase() = default;
  /// Sets the velocity target; it is clamped to limits() and reached with their accelerations.
  virtual Status Command(const VelocityCommand& command) = 0;
  virtual Odometry ReadOdometry() const = 0;
  virtual const DriveLimits& limits() const = 0;
};

constexpr int kSonarCount = 16;

/// One reading per transducer, each with its own firing time; nullopt where no echo came back.
struct SonarScan {
  std::array<std::optional<double>, kSonarCount> ranges;  ///< m
  std::array<Time, kSonarCount> stamps{};
};

class SonarRing {
 public:
  virtual ~SonarRing() = default;
  virtual SonarScan Read() = 0;
};

/// Where a transducer sits on the base and where it points.
struct SonarMount {
  Eigen::Vector2d position_base = Eigen::Vector2d::Zero();  ///< m, x forward, y left of the axle
  double heading = 0.0;                                     ///< rad, counter-clockwise from +x
};

/// The Pioneer 3-DX ring, sonars 0–15 (docs/reference/pioneer3dx.md, from ARIA's p3dx.p); the
/// rear array is 8–15 and the thesis's guided-person sonars are 9–14.
const std::array<SonarMount, kSonarCount>& PioneerSonarRing();

/// The front array's firing order in the guide phase (ARIA's POLLING command sets it on the
/// robot): the two transducers facing ahead (3, 4) every 160 ms instead of every 320 ms, then
/// 2, 5 and 1, 6; the sideways 0 and 7 not at all. The collision monitor's latency is what the
/// straight-ahead pair's period makes it.
const std::vector<int>& GuideFrontPolling();

}  // namespace omniguide::robot
