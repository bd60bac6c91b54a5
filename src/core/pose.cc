#include "omniguide/core/pose.h"

#include <cmath>

#include "omniguide/core/units.h"

namespace omniguide {

double WrapAngle(double radians) {
  double wrapped = std::remainder(radians, 2.0 * kPi);  // in [−π, π]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

Pose2 Pose2::operator*(const Pose2& other) const {
  const Eigen::Vector2d t = (*this) * other.translation();
  return {t.x(), t.y(), WrapAngle(yaw + other.yaw)};
}

Pose3 ToPose3(const Pose2& pose) {
  Pose3 T = Pose3::Identity();
  T.linear() = Eigen::AngleAxisd(pose.yaw, Eigen::Vector3d::UnitZ()).matrix();
  T.translation() = Eigen::Vector3d(pose.x, pose.y, 0.0);
  return T;
}

Pose2 Pose2::inverse() const {
  const Eigen::Vector2d t = -(rotation().transpose() * translation());
  return {t.x(), t.y(), WrapAngle(-yaw)};
}

}  // namespace omniguide
