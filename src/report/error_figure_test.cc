#include "omniguide/report/error_figure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace omniguide::report {
namespace {

int CountColour(const cv::Mat& image, const cv::Scalar& colour) {
  int count = 0;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const cv::Vec3b p = image.at<cv::Vec3b>(r, c);
      if (p[0] == colour[0] && p[1] == colour[1] && p[2] == colour[2]) ++count;
    }
  }
  return count;
}

TEST(ErrorFigureTest, DrawsEachSeriesAndTheTarget) {
  const cv::Scalar blue(200, 100, 0), orange(0, 140, 255);
  ErrorSeries a{"anchored", blue, {0, 10, 20, 30}, {0.0, 0.05, 0.08, 0.1}};
  ErrorSeries b{"model", orange, {0, 10, 20, 30}, {0.0, 0.1, std::nan(""), 0.3}};
  ErrorFigureOptions options;
  options.target = 0.1;
  options.title = "test";
  const cv::Mat image = RenderErrorFigure({a, b}, options);
  ASSERT_EQ(image.type(), CV_8UC3);
  EXPECT_EQ(image.cols, options.width_px);
  EXPECT_EQ(image.rows, options.height_px);
  EXPECT_GT(CountColour(image, blue), 100);
  EXPECT_GT(CountColour(image, orange), 100);
  // Without the orange series, no orange pixel.
  EXPECT_EQ(CountColour(RenderErrorFigure({a}, options), orange), 0);
}

TEST(ErrorFigureTest, EmptyOrOutOfRangeDataStillDraws) {
  const cv::Mat empty = RenderErrorFigure({});
  EXPECT_FALSE(empty.empty());
  ErrorFigureOptions clipped;
  clipped.y_max = 0.2;  // the 15 m point is clipped to the top edge, not off the image
  const cv::Scalar red(0, 0, 250);
  const double inf = std::numeric_limits<double>::infinity();
  const cv::Mat image =
      RenderErrorFigure({{"odometry", red, {0, 50, 100, inf}, {0, 15.0, 14.0, 1.0}}}, clipped);
  EXPECT_GT(CountColour(image, red), 50);
}

}  // namespace
}  // namespace omniguide::report
