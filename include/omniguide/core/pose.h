// Planar and spatial poses named by their frames: T_a_b maps coordinates in frame b to frame a.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace omniguide {

/// A pose in the plane (x, y in m; yaw in rad, counter-clockwise from +x). As a transform
/// T_a_b it maps a point p_b to p_a = R(yaw) p_b + (x, y) (ERRATA 11: a proper rotation).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  Eigen::Vector2d translation() const { return {x, y}; }
  Eigen::Matrix2d rotation() const { return Eigen::Rotation2Dd(yaw).toRotationMatrix(); }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const {
    return rotation() * p + translation();
  }
  /// Composition: (T_a_b * T_b_c) = T_a_c.
  Pose2 operator*(const Pose2& other) const;
  Pose2 inverse() const;
};

/// Wraps an angle to (−π, π].
double WrapAngle(double radians);

/// A rigid transform in 3-D; T_a_b * p_b = p_a.
using Pose3 = Eigen::Isometry3d;

/// A planar pose as a 3-D transform on the z = 0 plane (rotation about z).
Pose3 ToPose3(const Pose2& pose);

}  // namespace omniguide
