#include "omniguide/optics/camera_mount.h"

#include <cmath>

#include "omniguide/core/units.h"

namespace omniguide::optics {

bool CameraMount::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& reason) {
    if (error) *error = reason;
    return false;
  };
  if (!position_base.allFinite()) return fail("mount position must be finite");
  if (!std::isfinite(tilt) || std::abs(tilt) > kPi / 2.0 + 1e-12) {
    return fail("mount tilt must be within [-90, 90] degrees");
  }
  if (!std::isfinite(yaw) || !std::isfinite(roll)) return fail("mount yaw and roll must be finite");
  return true;
}

Pose3 CameraMount::T_base_cam() const {
  // Columns: the CCS axes X, Y, Z expressed in the base frame at zero angles.
  Eigen::Matrix3d R_base_cam0;
  R_base_cam0.col(0) = Eigen::Vector3d::UnitY();   // +X (image right) → left
  R_base_cam0.col(1) = -Eigen::Vector3d::UnitZ();  // +Y (image down)  → down
  R_base_cam0.col(2) = -Eigen::Vector3d::UnitX();  // +Z (toward mirrors) → backward
  // R_y(tilt) raises −x toward +z: R_y(γ)·(−1, 0, 0) = (−cos γ, 0, sin γ).
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).matrix() *
                                   Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()).matrix() *
                                   R_base_cam0 *
                                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).matrix();
  Pose3 T = Pose3::Identity();
  T.linear() = rotation;
  T.translation() = position_base;
  return T;
}

}  // namespace omniguide::optics
