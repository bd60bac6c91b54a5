// A line chart of error against distance travelled (the teach run's node errors against the
// simulator's truth, one series per estimator), with a dashed target line.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace omniguide::report {

struct ErrorSeries {
  std::string label;
  cv::Scalar colour;         ///< BGR
  std::vector<double> x, y;  ///< same length; non-finite points are skipped
};

struct ErrorFigureOptions {
  int width_px = 1000, height_px = 420;
  std::string title;
  std::string x_label = "distance travelled (m)";
  std::string y_label = "error (m)";
  double target = 0.0;  ///< drawn as a dashed line when > 0
  double y_max = 0.0;   ///< 0: from the data (and the target)
};

/// Draws the series; points above y_max are clipped to the top edge.
cv::Mat RenderErrorFigure(const std::vector<ErrorSeries>& series,
                          const ErrorFigureOptions& options = {});

}  // namespace omniguide::report
