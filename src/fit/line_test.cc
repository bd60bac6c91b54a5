#include "omniguide/fit/line.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace omniguide::fit {
namespace {

TEST(LineFitTest, OrthogonalFitHandlesLinesAlongAndAcrossTheAxes) {
  // ERRATA 12: a line parallel to the y axis breaks y-on-x regression but not this fit.
  std::vector<Eigen::Vector2d> vertical, horizontal;
  for (int i = 0; i < 10; ++i) {
    vertical.emplace_back(1.5, 0.1 * i);
    horizontal.emplace_back(0.1 * i, -1.0);
  }
  const Line2 v = *FitLineOrthogonal(vertical);
  EXPECT_NEAR(std::abs(v.direction.y()), 1.0, 1e-12);
  EXPECT_NEAR(v.Distance({0.0, 0.0}), 1.5, 1e-12);
  const Line2 h = *FitLineOrthogonal(horizontal);
  EXPECT_NEAR(h.Distance({0.0, 0.0}), 1.0, 1e-12);
  EXPECT_FALSE(FitLineOrthogonal({{1, 1}, {1, 1}}).has_value());
  EXPECT_FALSE(FitLineOrthogonal({{1, 1}}).has_value());
}

TEST(LineFitTest, RefinementDropsOutliers) {
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::vector<Eigen::Vector2d> points;
  const double angle = 0.1;  // the true line: through (0, −1) at 0.1 rad
  for (int i = 0; i < 40; ++i) {
    const double s = -0.5 + 0.05 * i;
    points.emplace_back(s * std::cos(angle), -1.0 + s * std::sin(angle) + noise(rng));
  }
  points.emplace_back(0.3, -0.4);  // two outliers
  points.emplace_back(0.8, -1.6);
  const LineRefinement refined = *RefineLine(points);
  EXPECT_LT(refined.kept.size(), points.size());
  EXPECT_NEAR(std::atan2(refined.line.direction.y(), refined.line.direction.x()) -
                  (refined.line.direction.x() < 0 ? M_PI : 0.0),
              angle, 0.01);
  EXPECT_NEAR(refined.line.Distance({0.0, 0.0}), std::cos(angle), 0.01);
}

}  // namespace
}  // namespace omniguide::fit
