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

Pose2 Pose2::inverse() const {
  const Eigen::Vector2d t = -(rotation().transpose() * translation());
  return {t.x(), t.y(), WrapAngle(-yaw)};
}

}  // namespace omniguide
