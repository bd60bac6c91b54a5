// An obstacle's size and place from its triangulated outline points
// (§6.2.2, Eq. 6.1–6.2 as corrected by ERRATA 14 and 19).
//
// The thesis averages the range data of the outline points on the obstacle's top (F_T) and on
// its bottom (F_B) and subtracts: [H, D] = [d_y, d_z]ᵀ_T − [d_y, d_z]ᵀ_B in the untilted CCS.
// With a tilted mount that frame has no "up" (ERRATA 19), so everything here is in the *base*
// frame (x forward, y left, z up), the points already moved by T_base_cam:
//   HEIGHT = z̄_T − z̄_B,  DEPTH = x̄_T − x̄_B,  D₀ = x̄_B (the bottom outline is the near face's
//   foot), the lateral extent [y_right, y_left] = [min y, max y] over all outline points.
// Eq. 6.2's W = max(d_x^T, d_x^B) is not a width (ERRATA 14): it is kept as `printed_w` (the
// base frame's lateral: max(ȳ_T, ȳ_B)) for comparison only.
// A camera above the obstacle sees its top's far edge, so DEPTH is the depth; an obstacle
// taller than the camera shows its top's near edge, and DEPTH comes out ≈ 0 (unknown).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::vision {

/// One triangulated outline point in the base frame, with its covariance (m²) from the pixel
/// noise (StereoPoint::covariance rotated by T_base_cam).
struct OutlinePoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

struct ObstacleMeasureOptions {
  /// At most this tall is flat (a mat, a painted patch, a manhole cover): driven over (m).
  double flat_height = 0.03;
  /// Outline points each portion needs before its mean counts.
  int min_points_per_portion = 3;
  bool IsValid(std::string* error) const;
};

struct ObstacleMeasurement {
  double nearest_distance = 0.0;       ///< D₀, m ahead of the axle
  double depth = 0.0;                  ///< DEPTH (m)
  double height = 0.0;                 ///< HEIGHT (m)
  double y_left = 0.0, y_right = 0.0;  ///< lateral extent, m left of the robot's axis
  double printed_w = 0.0;              ///< Eq. 6.2 as printed (ERRATA 14), for comparison only
  bool flat = false;                   ///< height ≤ flat_height
  /// 1-σ of each (m): the means' from the points' covariances (independent points); the
  /// extent's from its extreme point's.
  double nearest_distance_sigma = 0.0, depth_sigma = 0.0, height_sigma = 0.0;
  double y_left_sigma = 0.0, y_right_sigma = 0.0;
  int top_points = 0, bottom_points = 0;
  double width() const { return y_left - y_right; }
};

/// Fails (kInvalidInput) with the portion and the count when a portion has too few points, and
/// on non-finite input.
Expected<ObstacleMeasurement> MeasureObstacle(const std::vector<OutlinePoint>& top,
                                              const std::vector<OutlinePoint>& bottom,
                                              const ObstacleMeasureOptions& options = {});

}  // namespace omniguide::vision
