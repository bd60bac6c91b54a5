// The annotated camera frame of one teach-perception cycle, like thesis Figs. 5.5–5.9 and
// 5.14–5.16: the windows the camera model derives, the curb-classified pixels in them, the
// guide-line points in both mirrors with their correspondences, the fitted line projected back
// into both mirrors, the frontal window's points, the hand regions and detections, and a text
// summary. Optionally the thesis's own pixel rectangles for comparison.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "omniguide/vision/obstacle_detection.h"
#include "omniguide/vision/perception.h"
#include "omniguide/vision/windows.h"

namespace omniguide::report {

struct PerceptionFigureOptions {
  bool show_classification = true;  ///< tint the curb-coloured pixels inside the windows
  double line_half_length = 1.5;    ///< m of the fitted line drawn either side of its centre
};

cv::Mat RenderPerceptionFigure(const cv::Mat& frame, const vision::TeachPerception& perception,
                               const vision::PerceptionResult& result,
                               const std::vector<vision::ThesisWindow>& thesis_windows = {},
                               const PerceptionFigureOptions& options = {});

/// Draws detected obstacles on a figure of the frame (same pixels): each scan's bottom and top
/// outline points in both mirrors (Fig. 6.9), and per obstacle its D₀, extent and height.
void DrawObstacles(cv::Mat& figure, const vision::ObstacleDetectionResult& obstacles);

}  // namespace omniguide::report
