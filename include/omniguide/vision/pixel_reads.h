// The pixels perception reads of a frame, as a mask. Each detector's read pixels are fixed by
// the camera model and its options (its windows, scans and sample grids are precomputed, the
// camera being rigid on the robot), so a mission can tell the camera once which pixels it
// needs (robot::OmniCamera::RequestPixels) and a simulator then renders only those. A frame
// that says which of its pixels are valid (robot::OmniFrame::valid) is checked against the
// reads before perception runs on it.
#pragma once

#include <opencv2/core.hpp>

namespace omniguide::vision {

/// An empty read mask (CV_8UC1, all 0) for frames of `size`.
cv::Mat EmptyReads(const cv::Size& size);

/// Marks pixel (u, v) as read; outside the mask it is ignored.
void MarkRead(cv::Mat& reads, int u, int v);

/// Marks the 2 × 2 pixels a bilinear sample at (u, v) reads.
void MarkBilinearRead(cv::Mat& reads, double u, double v);

/// Whether every pixel `reads` marks is valid in `valid` (both CV_8UC1 of one size). An empty
/// `valid` means a whole frame: true.
bool FrameHolds(const cv::Mat& valid, const cv::Mat& reads);

/// The number of pixels a mask marks.
int ReadCount(const cv::Mat& reads);

}  // namespace omniguide::vision
