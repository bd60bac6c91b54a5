#include "omniguide/vision/obstacle_measure.h"

#include <algorithm>
#include <cmath>

namespace omniguide::vision {
namespace {

struct PortionMean {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of the mean
};

// The mean of independent points and its covariance Σ Σᵢ / n².
PortionMean MeanOf(const std::vector<OutlinePoint>& points) {
  PortionMean m;
  const double n = static_cast<double>(points.size());
  for (const OutlinePoint& p : points) {
    m.mean += p.position / n;
    m.covariance += p.covariance / (n * n);
  }
  return m;
}

}  // namespace

bool ObstacleMeasureOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(flat_height >= 0.0 && flat_height <= 0.5)) return fail("flat height must be in [0, 0.5] m");
  if (min_points_per_portion < 1) return fail("each portion needs at least one point");
  return true;
}

Expected<ObstacleMeasurement> MeasureObstacle(const std::vector<OutlinePoint>& top,
                                              const std::vector<OutlinePoint>& bottom,
                                              const ObstacleMeasureOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  for (const auto& [name, portion] : {std::pair{"top", &top}, std::pair{"bottom", &bottom}}) {
    if (static_cast<int>(portion->size()) < options.min_points_per_portion) {
      return Error::InvalidInput(std::string("obstacle outline: ") + name + " has " +
                                 std::to_string(portion->size()) + " points, needs " +
                                 std::to_string(options.min_points_per_portion));
    }
    for (const OutlinePoint& p : *portion) {
      if (!p.position.allFinite() || !p.covariance.allFinite()) {
        return Error::InvalidInput(std::string("obstacle outline: a non-finite ") + name +
                                   " point");
      }
    }
  }
  const PortionMean t = MeanOf(top), b = MeanOf(bottom);
  ObstacleMeasurement m;
  m.top_points = static_cast<int>(top.size());
  m.bottom_points = static_cast<int>(bottom.size());
  // Eq. 6.1 as corrected (ERRATA 19): base frame, z up, x forward.
  m.height = t.mean.z() - b.mean.z();
  m.depth = t.mean.x() - b.mean.x();
  m.nearest_distance = b.mean.x();
  m.height_sigma = std::sqrt(t.covariance(2, 2) + b.covariance(2, 2));
  m.depth_sigma = std::sqrt(t.covariance(0, 0) + b.covariance(0, 0));
  m.nearest_distance_sigma = std::sqrt(b.covariance(0, 0));
  // ERRATA 14: the lateral extent of all outline points; Eq. 6.2 as printed for comparison.
  const OutlinePoint* left = &top.front();
  const OutlinePoint* right = &top.front();
  for (const std::vector<OutlinePoint>* portion : {&top, &bottom}) {
    for (const OutlinePoint& p : *portion) {
      if (p.position.y() > left->position.y()) left = &p;
      if (p.position.y() < right->position.y()) right = &p;
    }
  }
  m.y_left = left->position.y();
  m.y_right = right->position.y();
  m.y_left_sigma = std::sqrt(left->covariance(1, 1));
  m.y_right_sigma = std::sqrt(right->covariance(1, 1));
  m.printed_w = std::max(t.mean.y(), b.mean.y());
  m.flat = m.height <= options.flat_height;
  return m;
}

}  // namespace omniguide::vision
