#include "omniguide/report/coverage_figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>

namespace omniguide::report {
namespace {

const cv::Scalar kNoneColour(45, 45, 45);
const cv::Scalar kMirror1Colour(120, 95, 75);
const cv::Scalar kMirror2Colour(75, 110, 120);
const cv::Scalar kText(235, 235, 235);

std::string Metres(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), std::isfinite(value) ? "%.2f m" : "none", value);
  return buffer;
}

}  // namespace

cv::Mat RenderCoverageFigure(const optics::CoverageMap& map, const robot::Footprint& body,
                             const CoverageFigureOptions& options) {
  const int side = options.map_pixels;
  const int legend_width = 300;
  cv::Mat figure(side, side + legend_width, CV_8UC3, cv::Scalar(25, 25, 25));

  // Colour bar lookup: log-scaled sigma → TURBO.
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::Mat ramp_colour;
  cv::applyColorMap(ramp, ramp_colour, cv::COLORMAP_TURBO);
  const double log_min = std::log10(options.sigma_min_m), log_max = std::log10(options.sigma_max_m);
  const auto sigma_colour = [&](double sigma) {
    const double u = std::clamp((std::log10(sigma) - log_min) / (log_max - log_min), 0.0, 1.0);
    const cv::Vec3b c = ramp_colour.at<cv::Vec3b>(0, static_cast<int>(std::lround(u * 255.0)));
    return cv::Vec3b(c[0], c[1], c[2]);
  };

  cv::Mat cells(map.cells_y, map.cells_x, CV_8UC3);
  for (int row = 0; row < map.cells_y; ++row) {
    for (int col = 0; col < map.cells_x; ++col) {
      const std::size_t index = static_cast<std::size_t>(row) * map.cells_x + col;
      cv::Scalar colour = kNoneColour;
      switch (map.view[index]) {
        case optics::GroundView::kNone:
          break;
        case optics::GroundView::kMirror1Only:
          colour = kMirror1Colour;
          break;
        case optics::GroundView::kMirror2Only:
          colour = kMirror2Colour;
          break;
        case optics::GroundView::kBoth: {
          const float sigma = map.range_sigma[index];
          cells.at<cv::Vec3b>(row, col) =
              std::isfinite(sigma) ? sigma_colour(sigma) : cv::Vec3b(255, 255, 255);
          continue;
        }
      }
      cells.at<cv::Vec3b>(row, col) =
          cv::Vec3b(static_cast<uchar>(colour[0]), static_cast<uchar>(colour[1]),
                    static_cast<uchar>(colour[2]));
    }
  }
  cv::Mat map_area = figure(cv::Rect(0, 0, side, side));
  cv::resize(cells, map_area, map_area.size(), 0, 0, cv::INTER_NEAREST);

  // Base frame (x forward = up, y left = left) → figure pixels.
  const double scale = side / (2.0 * map.half_extent);
  const auto to_pixel = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround((map.half_extent - y) * scale)),
                     static_cast<int>(std::lround((map.half_extent - x) * scale)));
  };
  for (double g = -std::floor(map.half_extent); g <= map.half_extent; g += options.grid_spacing_m) {
    cv::line(figure, to_pixel(g, -map.half_extent), to_pixel(g, map.half_extent),
             cv::Scalar(80, 80, 80), 1);
    cv::line(figure, to_pixel(-map.half_extent, g), to_pixel(map.half_extent, g),
             cv::Scalar(80, 80, 80), 1);
  }
  cv::rectangle(figure, to_pixel(body.front, body.half_width),
                to_pixel(-body.rear, -body.half_width), cv::Scalar(255, 255, 255), 2);
  cv::arrowedLine(figure, to_pixel(0.0, 0.0), to_pixel(0.45, 0.0), cv::Scalar(255, 255, 255), 2,
                  cv::LINE_AA, 0, 0.3);
  const auto mark = [&](const optics::StereoProbe& probe, const Eigen::Vector2d& direction) {
    if (!probe.found) return;
    const Eigen::Vector2d p = probe.from * direction;
    cv::circle(figure, to_pixel(p.x(), p.y()), 6, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  };
  mark(map.ahead, {1.0, 0.0});
  mark(map.left, {0.0, 1.0});
  mark(map.right, {0.0, -1.0});
  mark(map.behind, {-1.0, 0.0});

  // Legend.
  int y = 30;
  const int x0 = side + 15;
  const auto text = [&](const std::string& line, double size = 0.5) {
    cv::putText(figure, line, {x0, y}, cv::FONT_HERSHEY_SIMPLEX, size, kText, 1, cv::LINE_AA);
    y += static_cast<int>(40 * size + 6);
  };
  text("Ground coverage", 0.7);
  text("top-down, forward = up");
  text("grid: " + Metres(options.grid_spacing_m));
  y += 6;
  const auto swatch = [&](const cv::Scalar& colour, const std::string& label) {
    cv::rectangle(figure, {x0, y - 14}, {x0 + 24, y + 4}, colour, cv::FILLED);
    cv::putText(figure, label, {x0 + 34, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kText, 1, cv::LINE_AA);
    y += 28;
  };
  swatch(kMirror1Colour, "Mirror 1 only");
  swatch(kMirror2Colour, "Mirror 2 only");
  swatch(kNoneColour, "not seen");
  y += 6;
  text("both: range sigma");
  char noise[48];
  std::snprintf(noise, sizeof(noise), "at %.2g px noise (log scale)", map.pixel_sigma);
  text(noise);
  const int bar_top = y, bar_height = 200;
  for (int i = 0; i < bar_height; ++i) {
    const double u = 1.0 - static_cast<double>(i) / (bar_height - 1);
    const double sigma = std::pow(10.0, log_min + u * (log_max - log_min));
    const cv::Vec3b c = sigma_colour(sigma);
    cv::line(figure, {x0, bar_top + i}, {x0 + 24, bar_top + i}, cv::Scalar(c[0], c[1], c[2]));
  }
  cv::putText(figure, Metres(options.sigma_max_m), {x0 + 34, bar_top + 10},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, kText, 1, cv::LINE_AA);
  cv::putText(figure, Metres(options.sigma_min_m), {x0 + 34, bar_top + bar_height},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, kText, 1, cv::LINE_AA);
  y = bar_top + bar_height + 36;
  text("stereo from:");
  text("  ahead  " + Metres(map.stereo_from_ahead_m));
  text("  side   " + Metres(map.stereo_from_side_m));
  text("lens height " + Metres(map.lens_height_m));
  return figure;
}

}  // namespace omniguide::report
