// Eq. 6.1–6.2 as corrected (ERRATA 14, 19): an obstacle's size and place from its outline.
#include "omniguide/vision/obstacle_measure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace omniguide::vision {
namespace {

// The outline a camera above a box sees (base frame): the top's far edge and the near face's
// foot, `n` points each across the box's width.
struct Box {
  double near = 2.0, depth = 0.4, height = 0.5, y_right = -0.3, y_left = 0.4;
};
void Outline(const Box& box, int n, const Eigen::Matrix3d& covariance,
             std::vector<OutlinePoint>& top, std::vector<OutlinePoint>& bottom) {
  for (int k = 0; k < n; ++k) {
    const double y = box.y_right + (box.y_left - box.y_right) * k / (n - 1);
    top.push_back({{box.near + box.depth, y, box.height}, covariance});
    bottom.push_back({{box.near, y, 0.0}, covariance});
  }
}

TEST(ObstacleMeasureTest, Eq61InTheBaseFrameAndTheLateralExtentNotEq62) {
  std::vector<OutlinePoint> top, bottom;
  Outline(Box{}, 5, Eigen::Matrix3d::Zero(), top, bottom);
  const Expected<ObstacleMeasurement> m = MeasureObstacle(top, bottom);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_NEAR(m->nearest_distance, 2.0, 1e-12);
  EXPECT_NEAR(m->depth, 0.4, 1e-12);
  EXPECT_NEAR(m->height, 0.5, 1e-12);
  EXPECT_NEAR(m->y_left, 0.4, 1e-12);
  EXPECT_NEAR(m->y_right, -0.3, 1e-12);
  EXPECT_NEAR(m->width(), 0.7, 1e-12);
  EXPECT_FALSE(m->flat);
  // ERRATA 14: the printed W = max(d_x^T, d_x^B) is the larger mean lateral offset (0.05 m
  // here), not the 0.7 m width.
  EXPECT_NEAR(m->printed_w, 0.05, 1e-12);
}

TEST(ObstacleMeasureTest, AMatIsFlatAndABoxIsNot) {
  Box mat;
  mat.height = 0.02;
  std::vector<OutlinePoint> top, bottom;
  Outline(mat, 4, Eigen::Matrix3d::Zero(), top, bottom);
  EXPECT_TRUE(MeasureObstacle(top, bottom)->flat);
  Box low;
  low.height = 0.05;
  top.clear();
  bottom.clear();
  Outline(low, 4, Eigen::Matrix3d::Zero(), top, bottom);
  EXPECT_FALSE(MeasureObstacle(top, bottom)->flat);
}

TEST(ObstacleMeasureTest, SigmasAreTheMeansAndMatchMonteCarlo) {
  const Eigen::Vector3d sigma(0.01, 0.02, 0.03);  // m, per point
  const Eigen::Matrix3d covariance = sigma.cwiseAbs2().asDiagonal();
  std::vector<OutlinePoint> top, bottom;
  Outline(Box{}, 5, covariance, top, bottom);
  const ObstacleMeasurement m = *MeasureObstacle(top, bottom);
  EXPECT_NEAR(m.height_sigma, 0.03 * std::sqrt(2.0 / 5.0), 1e-12);
  EXPECT_NEAR(m.depth_sigma, 0.01 * std::sqrt(2.0 / 5.0), 1e-12);
  EXPECT_NEAR(m.nearest_distance_sigma, 0.01 / std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(m.y_left_sigma, 0.02, 1e-12);
  // The same outline with that noise drawn (fixed seed): the sample spread of each figure.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  constexpr int kDraws = 4000;
  double sum_h = 0.0, sum_h2 = 0.0, sum_d = 0.0, sum_d2 = 0.0;
  for (int draw = 0; draw < kDraws; ++draw) {
    std::vector<OutlinePoint> t = top, b = bottom;
    for (std::vector<OutlinePoint>* portion : {&t, &b}) {
      for (OutlinePoint& p : *portion) {
        for (int axis = 0; axis < 3; ++axis) p.position(axis) += sigma(axis) * unit(rng);
      }
    }
    const ObstacleMeasurement noisy = *MeasureObstacle(t, b);
    sum_h += noisy.height;
    sum_h2 += noisy.height * noisy.height;
    sum_d += noisy.nearest_distance;
    sum_d2 += noisy.nearest_distance * noisy.nearest_distance;
  }
  const double spread_h = std::sqrt(sum_h2 / kDraws - std::pow(sum_h / kDraws, 2));
  const double spread_d = std::sqrt(sum_d2 / kDraws - std::pow(sum_d / kDraws, 2));
  EXPECT_NEAR(spread_h / m.height_sigma, 1.0, 0.05);  // ≈ 4σ of the estimate at 4000 draws
  EXPECT_NEAR(spread_d / m.nearest_distance_sigma, 1.0, 0.05);
  EXPECT_NEAR(sum_h / kDraws, 0.5, 3.0 * m.height_sigma / std::sqrt(kDraws));  // unbiased
}

TEST(ObstacleMeasureTest, TooFewOrBrokenPointsAreRefusedNamingThePortion) {
  std::vector<OutlinePoint> top, bottom;
  Outline(Box{}, 5, Eigen::Matrix3d::Zero(), top, bottom);
  const std::vector<OutlinePoint> two(top.begin(), top.begin() + 2);
  const Expected<ObstacleMeasurement> few = MeasureObstacle(two, bottom);
  ASSERT_FALSE(few);
  EXPECT_EQ(few.error().code, ErrorCode::kInvalidInput);
  EXPECT_NE(few.error().message.find("top has 2 points"), std::string::npos) << few.error().message;
  bottom[1].position.x() = std::nan("");
  const Expected<ObstacleMeasurement> broken = MeasureObstacle(top, bottom);
  ASSERT_FALSE(broken);
  EXPECT_NE(broken.error().message.find("bottom"), std::string::npos);
  ObstacleMeasureOptions bad;
  bad.flat_height = -1.0;
  EXPECT_FALSE(MeasureObstacle(top, top, bad));
}

}  // namespace
}  // namespace omniguide::vision
