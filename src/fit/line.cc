#include "omniguide/fit/line.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace omniguide::fit {

double Line2::SignedDistance(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d e = p - point;
  return direction.x() * e.y() - direction.y() * e.x();
}

double Line2::Distance(const Eigen::Vector2d& p) const { return std::abs(SignedDistance(p)); }

std::optional<Line2> FitLineOrthogonal(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 2) return std::nullopt;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : points) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(scatter);
  if (solver.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector2d eigenvalues = solver.eigenvalues();  // ascending
  if (!(eigenvalues(1) > 1e-18) || eigenvalues(1) <= eigenvalues(0) * (1.0 + 1e-12)) {
    return std::nullopt;  // all points coincide, or no preferred direction
  }
  Line2 line;
  line.point = centroid;
  line.direction = solver.eigenvectors().col(1).normalized();
  return line;
}

std::optional<LineRefinement> RefineLine(const std::vector<Eigen::Vector2d>& points) {
  const std::optional<Line2> first = FitLineOrthogonal(points);  // Step 1
  if (!first) return std::nullopt;
  double sum = 0.0;
  for (const Eigen::Vector2d& p : points) sum += first->Distance(p);  // Step 2
  LineRefinement result;
  result.mean_distance = sum / static_cast<double>(points.size());  // Step 3 (ERRATA 13)
  for (const Eigen::Vector2d& p : points) {
    if (first->Distance(p) <= result.mean_distance) result.kept.push_back(p);  // Step 4
  }
  const std::optional<Line2> second = FitLineOrthogonal(result.kept);  // Alg. 5.5 Step 8
  if (!second) return std::nullopt;
  result.line = *second;
  return result;
}

}  // namespace omniguide::fit
