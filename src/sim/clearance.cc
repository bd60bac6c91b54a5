#include "omniguide/sim/clearance.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "omniguide/robot/interfaces.h"

namespace omniguide::sim {
namespace {

using Quad = std::array<Eigen::Vector2d, 4>;

Quad Rectangle(const Eigen::Vector2d& centre, double half_length, double half_width, double yaw) {
  const Eigen::Rotation2Dd r(yaw);
  return {centre + r * Eigen::Vector2d(half_length, -half_width),
          centre + r * Eigen::Vector2d(half_length, half_width),
          centre + r * Eigen::Vector2d(-half_length, half_width),
          centre + r * Eigen::Vector2d(-half_length, -half_width)};
}

double PointSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

bool Inside(const Eigen::Vector2d& p, const Quad& q) {  // q counter-clockwise
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d e = q[(i + 1) % 4] - q[i], w = p - q[i];
    if (e.x() * w.y() - e.y() * w.x() < 0.0) return false;
  }
  return true;
}

double PointQuad(const Eigen::Vector2d& p, const Quad& q) {
  if (Inside(p, q)) return 0.0;
  double best = 1e18;
  for (int i = 0; i < 4; ++i) best = std::min(best, PointSegment(p, q[i], q[(i + 1) % 4]));
  return best;
}

double QuadQuad(const Quad& a, const Quad& b) {
  double best = 1e18;
  for (int i = 0; i < 4; ++i) {
    if (Inside(a[i], b) || Inside(b[i], a)) return 0.0;
    for (int j = 0; j < 4; ++j) {
      best = std::min(best, PointSegment(a[i], b[j], b[(j + 1) % 4]));
      best = std::min(best, PointSegment(b[i], a[j], a[(j + 1) % 4]));
    }
  }
  // Two rectangles can cross without a corner inside the other: edges intersecting.
  const auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector2d p = a[i], r = a[(i + 1) % 4] - a[i];
      const Eigen::Vector2d q = b[j], s = b[(j + 1) % 4] - b[j];
      const double denominator = cross(r, s);
      if (std::abs(denominator) < 1e-18) continue;
      const double t = cross(q - p, s) / denominator, u = cross(q - p, r) / denominator;
      if (t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0) return 0.0;
    }
  }
  return best;
}

}  // namespace

std::array<Eigen::Vector2d, 4> RobotFootprint(const Pose2& T_world_base) {
  const double half_length = 0.5 * (robot::kPioneerFootprint.front + robot::kPioneerFootprint.rear);
  const Eigen::Vector2d centre =
      T_world_base *
      Eigen::Vector2d(0.5 * (robot::kPioneerFootprint.front - robot::kPioneerFootprint.rear), 0.0);
  return Rectangle(centre, half_length, robot::kPioneerFootprint.half_width, T_world_base.yaw);
}

double FootprintClearance(const std::array<Eigen::Vector2d, 4>& footprint,
                          const Obstacle& obstacle) {
  if (obstacle.type == ObstacleType::kCylinder) {
    return FootprintDiscClearance(footprint, obstacle.position, 0.5 * obstacle.size.x());
  }
  return QuadQuad(footprint, Rectangle(obstacle.position, 0.5 * obstacle.size.x(),
                                       0.5 * obstacle.size.y(), obstacle.yaw));
}

double DiscClearance(const Eigen::Vector2d& centre, double radius, const Obstacle& obstacle) {
  if (obstacle.type == ObstacleType::kCylinder) {
    return std::max(0.0, (centre - obstacle.position).norm() - radius - 0.5 * obstacle.size.x());
  }
  return std::max(0.0, PointQuad(centre, Rectangle(obstacle.position, 0.5 * obstacle.size.x(),
                                                   0.5 * obstacle.size.y(), obstacle.yaw)) -
                           radius);
}

double FootprintDiscClearance(const std::array<Eigen::Vector2d, 4>& footprint,
                              const Eigen::Vector2d& centre, double radius) {
  return std::max(0.0, PointQuad(centre, footprint) - radius);
}

}  // namespace omniguide::sim
