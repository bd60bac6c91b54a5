#include "omniguide/calib/mei_camera.h"
#include "testing/test_support.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
    // One draw per statement, in the order the test was tuned in (testing::Draw3).
    const Eigen::Vector3d axis = testing::Draw3(u, rng).normalized();
    const double angle = 0.6 * u(rng);
    const Eigen::Vector3d offset = testing::Draw3(u, rng);
    const Eigen::Isometry3d T_camera_object =
        Eigen::Translation3d(0.8 * offset.x(), 0.8 * offset.y(), 0.3 + 0.5 * (offset.z() + 1.0)) *
        Eigen::AngleAxisd(angle, axis);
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
  RecordProperty("worst_vs_omnidir_px", fmt::format("{:.3e}", worst));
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

TEST(MeiCameraTest, UnprojectIsProjectsInverseBothWays) {
  std::mt19937_64 rng(20100602);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_ray = 0.0, worst_pixel = 0.0;
  int tested = 0, folded = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const MeiIntrinsics c = RandomIntrinsics(rng);
    for (int k = 0; k < 200; ++k) {
      // Rays up to 100° off the axis (an omni camera's field), any azimuth.
      const double off_axis = 100.0 * M_PI / 180.0 * std::abs(u(rng)), azimuth = M_PI * u(rng);
      const Eigen::Vector3d ray(std::sin(off_axis) * std::cos(azimuth),
                                std::sin(off_axis) * std::sin(azimuth), std::cos(off_axis));
      // Only where the radial distortion r (1 + k1 r² + k2 r⁴) still grows from the axis out to
      // this ray (its derivative 1 + 3 k1 r² + 5 k2 r⁴ > 0 all the way); beyond, two rays share
      // a pixel and no inverse can tell them apart.
      const double r = std::sin(off_axis) / (std::cos(off_axis) + c.xi);
      bool one_to_one = std::cos(off_axis) + c.xi > 0.0;
      for (double s = 0.0; s <= r && one_to_one; s += r / 50.0) {
        one_to_one = 1.0 + 3.0 * c.k1 * s * s + 5.0 * c.k2 * s * s * s * s > 0.05;
      }
      if (!one_to_one) {
        ++folded;
        continue;
      }
      ++tested;
      const std::optional<Eigen::Vector2d> pixel = ProjectMei(c, 3.0 * ray);
      ASSERT_TRUE(pixel.has_value());
      const std::optional<Eigen::Vector3d> back = UnprojectMei(c, *pixel);
      ASSERT_TRUE(back.has_value()) << "trial " << trial << " ray " << k;
      EXPECT_NEAR(back->norm(), 1.0, 1e-12);
      worst_ray = std::max(worst_ray, std::acos(std::clamp(back->dot(ray), -1.0, 1.0)));
      worst_pixel = std::max(worst_pixel, (*ProjectMei(c, *back) - *pixel).norm());
    }
  }
  RecordProperty("worst_ray_rad", fmt::format("{:.3e}", worst_ray));
  RecordProperty("worst_round_trip_px", fmt::format("{:.3e}", worst_pixel));
  EXPECT_GT(tested, 3000);
  EXPECT_GT(folded, 0);        // the random cameras do reach their fold: the filter above matters
  EXPECT_LT(worst_ray, 1e-7);  // acos near 1 loses half the digits: 1e-14 in the dot product
  EXPECT_LT(worst_pixel, 1e-8);
  // Beyond the image circle of a ξ > 1 mirror no ray maps to the pixel.
  MeiIntrinsics steep;
  steep.xi = 1.5;
  EXPECT_FALSE(UnprojectMei(steep, Eigen::Vector2d(steep.cx + 10.0 * steep.fx, steep.cy)));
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
