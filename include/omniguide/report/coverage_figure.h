// The picture of a ground coverage map (top-down, robot at the centre, forward up).
#pragma once

#include <opencv2/core.hpp>

#include "omniguide/optics/coverage.h"

namespace omniguide::report {

struct CoverageFigureOptions {
  int map_pixels = 800;       ///< side of the map area (px)
  double sigma_min_m = 0.01;  ///< colour scale: range sigma at the cold end (m)
  double sigma_max_m = 1.0;   ///< and at the hot end (log scale)
  double grid_spacing_m = 1.0;
};

/// Renders the map as an 8-bit BGR image with grid, robot outline, probe marks and legend.
cv::Mat RenderCoverageFigure(const optics::CoverageMap& map, const robot::Footprint& body,
                             const CoverageFigureOptions& options = {});

}  // namespace omniguide::report
