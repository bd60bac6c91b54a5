// Straight-line fits in the plane (thesis Eq. 5.3–5.5, Alg. 5.4, Eq. 5.11–5.12).
//
// ERRATA 12: Eq. 5.3–5.5 regress y on x, which is ill-conditioned when the guide line runs
// nearly parallel to the heading (x forward); we fit by orthogonal (total) least squares,
// which has no preferred axis, and derive γ and d from the fitted line.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace omniguide::fit {

/// The line {p : n·p = offset}, with unit normal n; `direction` = (−n_y, n_x).
struct Line2 {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();       ///< a point on the line (the centroid)
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  ///< unit
  /// Signed distance of p from the line (positive on the left of `direction`).
  double SignedDistance(const Eigen::Vector2d& p) const;
  double Distance(const Eigen::Vector2d& p) const;
};

/// Orthogonal least-squares line through ≥ 2 distinct points (the principal axis of their
/// scatter); nullopt when degenerate.
std::optional<Line2> FitLineOrthogonal(const std::vector<Eigen::Vector2d>& points);

struct LineRefinement {
  Line2 line;                         ///< fitted to the kept points
  std::vector<Eigen::Vector2d> kept;  ///< R' of Alg. 5.4
  double mean_distance = 0.0;         ///< d_mean of Step 3 (ERRATA 13: a mean, with 1/n)
};

/// Algorithm 5.4: fit, keep the points closer than the mean distance, and fit again (Alg. 5.5
/// Step 8). nullopt when fewer than 2 points remain.
std::optional<LineRefinement> RefineLine(const std::vector<Eigen::Vector2d>& points);

}  // namespace omniguide::fit
