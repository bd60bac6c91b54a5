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
  bool markers = false;      ///< draw each point as a dot instead of joining them (samples)
};

/// A shaded horizontal band (y0 ≤ y < y1) with its label at the right edge.
struct ChartBand {
  double y0 = 0.0, y1 = 0.0;
  cv::Scalar colour;  ///< BGR, light
  std::string label;
};

/// A mark at x on the time axis (a command, an event), drawn as a short tick with a label.
struct ChartMark {
  double x = 0.0;
  cv::Scalar colour;
  std::string label;
};

struct ErrorFigureOptions {
  int width_px = 1000, height_px = 420;
  std::string title;
  std::string x_label = "distance travelled (m)";
  std::string y_label = "error (m)";
  double target = 0.0;           ///< drawn as a dashed line when > 0
  double y_max = 0.0;            ///< 0: from the data (and the target)
  std::vector<ChartBand> bands;  ///< drawn under the series
  std::vector<ChartMark> marks;  ///< drawn along the top of the plot
};

/// Draws the series; points above y_max are clipped to the top edge.
cv::Mat RenderErrorFigure(const std::vector<ErrorSeries>& series,
                          const ErrorFigureOptions& options = {});

}  // namespace omniguide::report
