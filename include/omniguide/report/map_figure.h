// The taught map as a picture (thesis Figs. 5.17/5.18): path nodes coloured as Table 5.3 over
// the true route (simulation) — general blue, start/end red, turning green, blind navigation
// black, inserted yellow — with paths as labelled lines, a legend for everything drawn and a
// metre scale.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "omniguide/nav/path_map.h"

namespace omniguide::report {

/// A path drawn as a line, with its legend entry.
struct MapPath {
  std::vector<Eigen::Vector2d> points;  ///< world, m
  cv::Scalar colour;                    ///< BGR
  int thickness = 1;
  std::string label;
};

struct MapFigureScene {
  std::vector<std::vector<Eigen::Vector2d>> outlines;  ///< sidewalk edges, grey (world, m)
  std::vector<std::vector<Eigen::Vector2d>> curbs;     ///< the curb's sidewalk edge, red
  /// Paths over the route (where the robot really went, what the odometer said, …), each in
  /// the legend.
  std::vector<MapPath> paths;
};

struct MapFigureOptions {
  int width_px = 1200;    ///< the picture's longer side (px)
  double margin_m = 1.5;  ///< around everything drawn
  double node_radius_px = 4.0;
  std::string title;
};

/// Draws `nodes` (recorded S or planned T) over the scene.
cv::Mat RenderMapFigure(const std::vector<nav::PathNode>& nodes, const MapFigureScene& scene,
                        const MapFigureOptions& options = {});

}  // namespace omniguide::report
