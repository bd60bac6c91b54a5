// Checkerboard detections for camera calibration, one list of corners per view, read from the
// OpenCV FileStorage files `cv::omnidir`'s tutorial data comes in (data/opencv_omnidir/: real
// omnidirectional cameras, see its NOTICE): `objectPoints` (the board's corners in its own
// frame, m, one matrix per view), `imagePoints` (their detected pixels), `imageSize`; the stereo
// file has `imagePoints1`, `imagePoints2`, `imageSize1`, `imageSize2`.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::calib {

struct ImageSize {
  int width = 0, height = 0;  ///< px
};

/// One camera's views: view v has object_points[v][i] imaged at image_points[v][i].
struct CheckerboardViews {
  ImageSize image_size;
  std::vector<std::vector<Eigen::Vector3d>> object_points;  ///< m, board frame
  std::vector<std::vector<Eigen::Vector2d>> image_points;   ///< px
  std::size_t corner_count() const;
};

/// Two cameras seeing the same board: view v's corners in both.
struct StereoCheckerboardViews {
  ImageSize image_size1, image_size2;
  std::vector<std::vector<Eigen::Vector3d>> object_points;
  std::vector<std::vector<Eigen::Vector2d>> image_points1, image_points2;
};

/// Errors (kInvalidInput) name the file, the key and the view: a file that does not parse, a
/// key that is missing, a view whose object and image point counts differ, fewer than 4
/// corners in a view, non-finite coordinates, or an image size that is not positive.
Expected<CheckerboardViews> ReadCheckerboardViews(const std::filesystem::path& path);
Expected<StereoCheckerboardViews> ReadStereoCheckerboardViews(const std::filesystem::path& path);

}  // namespace omniguide::calib
