#include "omniguide/report/error_figure.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace omniguide::report {
namespace {

// A "nice" axis step (1, 2 or 5 × 10^k) giving about `ticks` intervals over `span`.
double NiceStep(double span, int ticks) {
  const double raw = span / std::max(ticks, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * magnitude >= raw) return m * magnitude;
  }
  return 10.0 * magnitude;
}

}  // namespace

cv::Mat RenderErrorFigure(const std::vector<ErrorSeries>& series,
                          const ErrorFigureOptions& options) {
  const int width = std::max(options.width_px, 200), height = std::max(options.height_px, 150);
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double x_max = 0.0, y_max = std::max(options.y_max, 0.0);
  const bool auto_y = !(options.y_max > 0.0);
  for (const ErrorSeries& s : series) {
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x_max = std::max(x_max, s.x[i]);
      if (auto_y) y_max = std::max(y_max, s.y[i]);
    }
  }
  if (auto_y) y_max = std::max(y_max, 1.2 * options.target) * 1.05;
  if (!(x_max > 0.0)) x_max = 1.0;
  if (!(y_max > 0.0)) y_max = 1.0;
  // Plot area, leaving room for the title, legend and axis labels.
  const int left = 70, right = width - 20, top = 50, bottom = height - 45;
  const auto px = [&](double x, double y) {
    const double cy = std::clamp(y, 0.0, y_max);
    return cv::Point(left + static_cast<int>(std::lround((right - left) * x / x_max)),
                     bottom - static_cast<int>(std::lround((bottom - top) * cy / y_max)));
  };
  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (const ChartBand& band : options.bands) {
    const double y0 = std::clamp(band.y0, 0.0, y_max), y1 = std::clamp(band.y1, 0.0, y_max);
    if (!(y1 > y0)) continue;
    cv::rectangle(image, px(0.0, y1), px(x_max, y0), band.colour, cv::FILLED);
    cv::putText(image, band.label, px(x_max, y1) + cv::Point(-90, 14), font, 0.4, ink, 1,
                cv::LINE_AA);
  }
  const double x_step = NiceStep(x_max, 10), y_step = NiceStep(y_max, 5);
  for (double x = 0.0; x <= x_max + 1e-9; x += x_step) {
    cv::line(image, px(x, 0.0), px(x, y_max), grid, 1);
    cv::putText(image, fmt::format("{:g}", x), px(x, 0.0) + cv::Point(-10, 18), font, 0.4, ink, 1,
                cv::LINE_AA);
  }
  for (double y = 0.0; y <= y_max + 1e-9; y += y_step) {
    cv::line(image, px(0.0, y), px(x_max, y), grid, 1);
    cv::putText(image, fmt::format("{:g}", y), px(0.0, y) + cv::Point(-50, 4), font, 0.4, ink, 1,
                cv::LINE_AA);
  }
  cv::rectangle(image, px(0.0, y_max), px(x_max, 0.0), ink, 1);
  cv::putText(image, options.x_label, {(left + right) / 2 - 80, height - 10}, font, 0.45, ink, 1,
              cv::LINE_AA);
  cv::putText(image, options.y_label, {5, top - 8}, font, 0.45, ink, 1, cv::LINE_AA);
  if (options.target > 0.0 && options.target <= y_max) {
    for (double x = 0.0; x < x_max; x += x_max / 80.0) {
      cv::line(image, px(x, options.target), px(std::min(x + x_max / 160.0, x_max), options.target),
               cv::Scalar(60, 60, 200), 1, cv::LINE_AA);
    }
  }
  // The legend, right-aligned above the plot (the y label sits at its left).
  int legend_width = 0;
  for (const ErrorSeries& s : series) {
    int baseline = 0;
    legend_width += 60 + cv::getTextSize(s.label, font, 0.45, 1, &baseline).width;
  }
  int legend_x = std::max(left + 160, right - legend_width + 30);
  for (const ErrorSeries& s : series) {
    std::vector<cv::Point> points;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) points.push_back(px(s.x[i], s.y[i]));
    }
    if (s.markers) {
      for (const cv::Point& point : points) cv::circle(image, point, 2, s.colour, cv::FILLED);
    } else if (points.size() > 1) {
      cv::polylines(image, points, false, s.colour, 2, cv::LINE_AA);
    }
    cv::line(image, {legend_x, 36}, {legend_x + 24, 36}, s.colour, 3, cv::LINE_AA);
    cv::putText(image, s.label, {legend_x + 30, 41}, font, 0.45, ink, 1, cv::LINE_AA);
    int baseline = 0;
    legend_x += 30 + cv::getTextSize(s.label, font, 0.45, 1, &baseline).width + 30;
  }
  // Marks: a tick down from the top edge, labels staggered over three rows so that close
  // marks stay readable.
  int row = 0;
  for (const ChartMark& mark : options.marks) {
    if (!(mark.x >= 0.0 && mark.x <= x_max)) continue;
    const cv::Point at = px(mark.x, y_max);
    cv::line(image, at, at + cv::Point(0, 10 + 12 * row), mark.colour, 2, cv::LINE_AA);
    cv::putText(image, mark.label, at + cv::Point(3, 20 + 12 * row), font, 0.35, mark.colour, 1,
                cv::LINE_AA);
    row = (row + 1) % 3;
  }
  cv::putText(image, options.title, {left, 20}, font, 0.55, ink, 1, cv::LINE_AA);
  return image;
}

}  // namespace omniguide::report
