#include "omniguide/calib/mei_camera.h"

#include <gtest/gtest.h>

#include <opencv2/ccalib/omnidir.hpp>
#include <random>
#include <vector>

namespace omniguide::calib {
namespace {

// Random intrinsics around a real omni camera's (OpenCV's sample: ξ ≈ 1.05, f ≈ 410 px on
// 1280×960), distortion included.
MeiIntrinsics RandomIntrinsics(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MeiIntrinsics c;
  c.xi = 0.8 + 0.4 * (u(rng) + 1.0) / 2.0;
  c.fx = 400.0 + 30.0 * u(rng);
  c.fy = c.fx * (1.0 + 0.01 * u(rng));
  c.skew = 0.5 * u(rng);
  c.cx = 640.0 + 20.0 * u(rng);
  c.cy = 480.0 + 20.0 * u(rng);
  c.k1 = -0.3 + 0.1 * u(rng);
  c.k2 = 0.1 * u(rng);
  c.p1 = 0.002 * u(rng);
  c.p2 = 0.002 * u(rng);
  return c;
}

TEST(MeiCameraTest, AgreesWithOpenCvOmnidirProjectPoints) {
  std::mt19937_64 rng(20100601);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const MeiIntrinsics c = RandomIntrinsics(rng);
    // A board pose in front of and around the camera (omni cameras see beside them too).
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Isometry3d T_camera_object =
        Eigen::Translation3d(0.8 * u(rng), 0.8 * u(rng), 0.3 + 0.5 * (u(rng) + 1.0)) *
        Eigen::AngleAxisd(0.6 * u(rng), axis);
    std::vector<cv::Vec3d> object;
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 9; ++j) {
        points.emplace_back(0.05 * i, 0.05 * j, 0.0);
        object.emplace_back(0.05 * i, 0.05 * j, 0.0);
      }
    }
    const Eigen::AngleAxisd rotation(T_camera_object.rotation());
    const Eigen::Vector3d r = rotation.angle() * rotation.axis();
    const Eigen::Vector3d t = T_camera_object.translation();
    const cv::Matx33d K(c.fx, c.skew, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0);
    std::vector<cv::Vec2d> image;
    cv::omnidir::projectPoints(object, image, cv::Vec3d(r.x(), r.y(), r.z()),
                               cv::Vec3d(t.x(), t.y(), t.z()), K, c.xi,
                               cv::Vec4d(c.k1, c.k2, c.p1, c.p2));
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::optional<Eigen::Vector2d> ours = ProjectMei(c, T_camera_object, points[i]);
      ASSERT_TRUE(ours.has_value());
      worst = std::max(worst, (*ours - Eigen::Vector2d(image[i][0], image[i][1])).norm());
      ++compared;
    }
  }
  RecordProperty("worst_vs_omnidir_px", std::to_string(worst));
  EXPECT_EQ(compared, 20 * 54);
  EXPECT_LT(worst, 1e-9);
}

TEST(MeiCameraTest, KnownValuesAndWhatItCannotImage) {
  MeiIntrinsics c;
  c.xi = 1.0;
  c.fx = c.fy = 400.0;
  c.cx = 640.0;
  c.cy = 480.0;
  // On the axis: the principal point; 90° off the axis at ξ = 1: m = (1, 0).
  EXPECT_TRUE(ProjectMei(c, Eigen::Vector3d(0, 0, 2))->isApprox(Eigen::Vector2d(640, 480)));
  EXPECT_TRUE(ProjectMei(c, Eigen::Vector3d(3, 0, 0))->isApprox(Eigen::Vector2d(1040, 480)));
  // A parabolic mirror (ξ = 1) images everything but the point straight behind; ξ < 1 stops
  // short of that.
  EXPECT_TRUE(ProjectMei(c, Eigen::Vector3d(1, 0, -1)).has_value());
  EXPECT_FALSE(ProjectMei(c, Eigen::Vector3d(0, 0, -1)).has_value());
  EXPECT_FALSE(ProjectMei(c, Eigen::Vector3d::Zero()).has_value());
  c.xi = 0.5;
  EXPECT_FALSE(ProjectMei(c, Eigen::Vector3d(0.1, 0, -1)).has_value());
  // Scale does not matter: a ray, not a point.
  EXPECT_TRUE(ProjectMei(c, Eigen::Vector3d(1, 2, 3))->isApprox(*ProjectMei(c, {2, 4, 6})));
}

TEST(MeiCameraTest, InvalidIntrinsicsNameTheField) {
  std::string error;
  MeiIntrinsics c;
  EXPECT_TRUE(c.IsValid(&error)) << error;
  c.xi = -0.1;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("xi"), std::string::npos);
  c = MeiIntrinsics{};
  c.fy = 0.0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("fy"), std::string::npos);
  c = MeiIntrinsics{};
  c.k2 = std::nan("");
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("distortion"), std::string::npos);
}

}  // namespace
}  // namespace omniguide::calib
