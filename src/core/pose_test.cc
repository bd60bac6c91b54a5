#include "omniguide/core/pose.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omniguide/core/units.h"

namespace omniguide {
namespace {

TEST(PoseTest, ComposeAndInvert) {
  const Pose2 T_world_base{1.0, 2.0, kPi / 2};
  // ERRATA 11: a proper rotation: the base's x axis points along world +y.
  const Eigen::Vector2d p = T_world_base * Eigen::Vector2d(1.0, 0.0);
  EXPECT_NEAR(p.x(), 1.0, 1e-15);
  EXPECT_NEAR(p.y(), 3.0, 1e-15);
  const Pose2 identity = T_world_base * T_world_base.inverse();
  EXPECT_NEAR(identity.x, 0.0, 1e-15);
  EXPECT_NEAR(identity.y, 0.0, 1e-15);
  EXPECT_NEAR(identity.yaw, 0.0, 1e-15);
}

TEST(PoseTest, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(0.5), 0.5, 1e-15);
  EXPECT_NEAR(DegToRad(RadToDeg(0.3)), 0.3, 1e-15);
}

}  // namespace
}  // namespace omniguide
