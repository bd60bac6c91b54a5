#include "omniguide/optics/camera_mount.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omniguide/core/units.h"

namespace omniguide::optics {
namespace {

TEST(CameraMountTest, ZeroAnglesLookForward) {
  CameraMount mount;
  mount.tilt = 0.0;
  mount.position_base = {0.1, 0.0, 0.5};
  const Pose3 T = mount.T_base_cam();
  EXPECT_TRUE(T.linear().isUnitary(1e-12));
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitX()));
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((T * Eigen::Vector3d::Zero()).isApprox(mount.position_base));
}

TEST(CameraMountTest, TiltRaisesTheOpticalAxisLikeEq316) {
  CameraMount mount;
  mount.tilt = DegToRad(45.0);
  const Eigen::Vector3d axis = mount.T_base_cam().linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::asin(axis.z()), DegToRad(45.0), 1e-12);  // raised by γ
  EXPECT_LT(axis.x(), 0.0);                                 // toward the back: lens in front
  // Eq. 3.16: P' = R(−γ) P rotates (Y, Z) of the level CCS by −γ to give the coordinates in
  // the tilted CCS. Our full transform contains exactly that rotation about the CCS X axis.
  CameraMount level = mount;
  level.tilt = 0.0;
  const Eigen::Matrix3d R_tilted_level =
      mount.T_base_cam().linear().transpose() * level.T_base_cam().linear();
  const Eigen::Matrix3d eq_3_16 =
      Eigen::AngleAxisd(-DegToRad(45.0), Eigen::Vector3d::UnitX()).matrix();
  EXPECT_TRUE(R_tilted_level.isApprox(eq_3_16, 1e-12)) << R_tilted_level;
}

TEST(CameraMountTest, YawAndRoll) {
  CameraMount mount;
  mount.tilt = 0.0;
  mount.yaw = DegToRad(90.0);
  // The camera now looks left: +Z points right (−y).
  EXPECT_TRUE(
      (mount.T_base_cam().linear() * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitY()));
  mount.yaw = 0.0;
  mount.roll = DegToRad(30.0);
  // Roll turns the image about the axis: the axis itself does not move.
  EXPECT_TRUE(
      (mount.T_base_cam().linear() * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitX()));
  std::string error;
  mount.tilt = DegToRad(100.0);
  EXPECT_FALSE(mount.IsValid(&error));
  EXPECT_NE(error.find("tilt"), std::string::npos);
}

}  // namespace
}  // namespace omniguide::optics
