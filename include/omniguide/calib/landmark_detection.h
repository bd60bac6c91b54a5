// Landmark centres found in an omni image: the calibration rig's markers are
// saturated magenta spheres (nothing else in a street scene is), found as colour blobs, their
// centres sub-pixel as the blobs' colour-weighted centroids, and matched to the rig's known
// landmarks by where the design camera would image them — first loosely, to learn how far the
// built camera has moved each mirror's image, then tightly with that shift taken out.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "omniguide/calib/landmark_rig.h"
#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::calib {

struct LandmarkImageOptions {
  /// A pixel is marker-coloured when blue and red are at least this and green at most
  /// `max_green` (8-bit).
  int min_blue_red = 180;
  int max_green = 110;
  int min_blob_pixels = 3;
  /// First match: a blob this far from a landmark's design pixel can still be it (px): a
  /// built camera moves Mirror 2's image ≈ 22 px per mm of offset.
  double first_search_px = 45.0;
  /// Second match, after each mirror's median shift is taken out: within this share of the
  /// distance to the nearest other landmark's predicted pixel (so two are never confused).
  double match_share = 0.4;
  bool IsValid(std::string* error) const;
};

/// The magenta of the rig's markers (BGR, linear 0–1), for the renderer.
inline constexpr float kLandmarkMarkerColour[3] = {1.0f, 0.0f, 1.0f};

struct LandmarkImageResult {
  std::vector<LandmarkDetection> detections;  ///< one per landmark, in the rig's order
  int blobs = 0;                              ///< marker-coloured blobs in the image
  std::array<int, 2> matched{};               ///< landmarks found per mirror
  std::array<Eigen::Vector2d, 2> shift_px{};  ///< median image shift per mirror vs the design
};

/// Finds the landmarks in `image` (8-bit BGR of the design's size). Fails on another size or
/// when no marker-coloured blob is found.
Expected<LandmarkImageResult> DetectLandmarksInImage(const cv::Mat& image,
                                                     const optics::TwoMirrorCamera& design,
                                                     const std::vector<Eigen::Vector3d>& landmarks,
                                                     const LandmarkImageOptions& options = {});

}  // namespace omniguide::calib
