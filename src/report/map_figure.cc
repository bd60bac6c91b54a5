#include "omniguide/report/map_figure.h"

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
  std::for_each(scene.true_path.begin(), scene.true_path.end(), extend);
  for (const nav::PathNode& n : nodes) extend(n.position);
  if (!(hi.x() >= lo.x())) lo = hi = Eigen::Vector2d::Zero();
  lo -= Eigen::Vector2d::Constant(options.margin_m);
  hi += Eigen::Vector2d::Constant(options.margin_m);
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double scale = options.width_px / span;  // px per m
  const int width = static_cast<int>(std::ceil((hi.x() - lo.x()) * scale));
  const int height = static_cast<int>(std::ceil((hi.y() - lo.y()) * scale)) + 40;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  // World x right, y up.
  const auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() - lo.x()) * scale)),
                     static_cast<int>(std::lround((hi.y() - p.y()) * scale)) + 40);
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
  polyline(scene.odometry_path, cv::Scalar(170, 170, 170), 1);
  polyline(scene.true_path, cv::Scalar(40, 40, 40), 1);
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
  return image;
}

}  // namespace omniguide::report
