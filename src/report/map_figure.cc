#include "omniguide/report/map_figure.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace omniguide::report {
namespace {

cv::Scalar NodeColour(nav::NodeType type) {  // Table 5.3 (BGR)
  switch (type) {
    case nav::NodeType::kGeneral:
      return {220, 120, 30};  // blue
    case nav::NodeType::kStart:
    case nav::NodeType::kEnd:
      return {40, 40, 230};  // red
    case nav::NodeType::kTurning:
      return {60, 190, 40};  // green
    case nav::NodeType::kBlind:
      return {0, 0, 0};  // black
    case nav::NodeType::kInserted:
      return {0, 215, 255};  // yellow
  }
  return {128, 128, 128};
}

}  // namespace

cv::Mat RenderMapFigure(const std::vector<nav::PathNode>& nodes, const MapFigureScene& scene,
                        const MapFigureOptions& options) {
  // Bounds of everything drawn.
  Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
  const auto extend = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const auto& line : scene.outlines) std::for_each(line.begin(), line.end(), extend);
  for (const auto& line : scene.curbs) std::for_each(line.begin(), line.end(), extend);
  for (const MapPath& path : scene.paths) {
    std::for_each(path.points.begin(), path.points.end(), extend);
  }
  for (const nav::PathNode& n : nodes) extend(n.position);
  if (!(hi.x() >= lo.x())) lo = hi = Eigen::Vector2d::Zero();
  lo -= Eigen::Vector2d::Constant(options.margin_m);
  hi += Eigen::Vector2d::Constant(options.margin_m);
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double scale = options.width_px / span;  // px per m
  const int width = static_cast<int>(std::ceil((hi.x() - lo.x()) * scale));
  constexpr int kHeader = 64;  // two legend rows
  const int height = static_cast<int>(std::ceil((hi.y() - lo.y()) * scale)) + kHeader;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  // World x right, y up.
  const auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() - lo.x()) * scale)),
                     static_cast<int>(std::lround((hi.y() - p.y()) * scale)) + kHeader);
  };
  const auto polyline = [&](const std::vector<Eigen::Vector2d>& line, const cv::Scalar& colour,
                            int thickness) {
    std::vector<cv::Point> points;
    for (const Eigen::Vector2d& p : line) points.push_back(px(p));
    if (points.size() > 1) cv::polylines(image, points, false, colour, thickness, cv::LINE_AA);
  };
  // A 1 m grid.
  for (double x = std::ceil(lo.x()); x <= hi.x(); x += 1.0) {
    cv::line(image, px({x, lo.y()}), px({x, hi.y()}), cv::Scalar(240, 240, 240), 1);
  }
  for (double y = std::ceil(lo.y()); y <= hi.y(); y += 1.0) {
    cv::line(image, px({lo.x(), y}), px({hi.x(), y}), cv::Scalar(240, 240, 240), 1);
  }
  for (const auto& line : scene.outlines) polyline(line, cv::Scalar(150, 150, 150), 2);
  for (const auto& line : scene.curbs) polyline(line, cv::Scalar(60, 60, 200), 3);
  for (const MapPath& path : scene.paths) polyline(path.points, path.colour, path.thickness);
  const int r = std::max(1, static_cast<int>(std::lround(options.node_radius_px)));
  for (const nav::PathNode& n : nodes) {
    const bool extreme = n.type != nav::NodeType::kGeneral && n.type != nav::NodeType::kInserted;
    cv::circle(image, px(n.position), extreme ? r + 2 : r, NodeColour(n.type), -1, cv::LINE_AA);
  }
  // Legend and title.
  int x = 10;
  const char* names[] = {"general", "start/end", "turning", "blind", "inserted"};
  const nav::NodeType types[] = {nav::NodeType::kGeneral, nav::NodeType::kStart,
                                 nav::NodeType::kTurning, nav::NodeType::kBlind,
                                 nav::NodeType::kInserted};
  for (int i = 0; i < 5; ++i) {
    cv::circle(image, {x + 6, 20}, 6, NodeColour(types[i]), -1, cv::LINE_AA);
    cv::putText(image, names[i], {x + 16, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.55,
                cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
    x += 30 + 11 * static_cast<int>(std::string(names[i]).size());
  }
  cv::putText(image, options.title, {x + 10, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
              cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  // Second row: every line drawn.
  const auto line_entry = [&](int& at, const cv::Scalar& colour, int thickness,
                              const std::string& label) {
    cv::line(image, {at, 46}, {at + 24, 46}, colour, std::max(2, thickness), cv::LINE_AA);
    cv::putText(image, label, {at + 30, 51}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(30, 30, 30),
                1, cv::LINE_AA);
    int baseline = 0;
    at += 50 + cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &baseline).width;
  };
  x = 10;
  if (!scene.outlines.empty()) line_entry(x, cv::Scalar(150, 150, 150), 2, "sidewalk edge");
  if (!scene.curbs.empty()) line_entry(x, cv::Scalar(60, 60, 200), 3, "curb");
  for (const MapPath& path : scene.paths) line_entry(x, path.colour, path.thickness, path.label);
  // A metre scale at the bottom left: the largest 1-2-5 length under a fifth of the width.
  double bar = 1.0;
  for (const double candidate : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0}) {
    if (candidate * scale <= 0.2 * width) bar = candidate;
  }
  const int bar_px = static_cast<int>(std::lround(bar * scale));
  const cv::Point b0(12, height - 14), b1(12 + bar_px, height - 14);
  cv::rectangle(image, b0 + cv::Point(-4, -22), b1 + cv::Point(60, 6), cv::Scalar(255, 255, 255),
                cv::FILLED);
  cv::line(image, b0, b1, cv::Scalar(30, 30, 30), 3);
  cv::line(image, b0 + cv::Point(0, -6), b0 + cv::Point(0, 6), cv::Scalar(30, 30, 30), 2);
  cv::line(image, b1 + cv::Point(0, -6), b1 + cv::Point(0, 6), cv::Scalar(30, 30, 30), 2);
  cv::putText(image, fmt::format("{:g} m", bar), b1 + cv::Point(6, 5), cv::FONT_HERSHEY_SIMPLEX,
              0.5, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  return image;
}

}  // namespace omniguide::report
