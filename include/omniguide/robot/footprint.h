// The robot's body, one description for everything that needs its shape: the simulator (the
// body the camera sees and the truth's clearances), the route tracker's turn sweep, the
// collision monitor's zones and the camera coverage (the ground the body hides).
#pragma once

#include <Eigen/Core>
#include <array>

namespace omniguide::robot {

/// The body as a box in the base frame (x forward, y left, z up; the axle centre on the
/// ground is the origin).
struct Footprint {
  double front = 0.210;        ///< m: the front edge ahead of the axle
  double rear = 0.301;         ///< m: the rear edge behind the axle
  double half_width = 0.2125;  ///< m either side
  double height = 0.22;        ///< m: the top plate above the ground

  constexpr double length() const { return front + rear; }
  /// The box's centre in the base frame, on the ground (m).
  Eigen::Vector2d centre() const { return {0.5 * (front - rear), 0.0}; }
  /// The corners in the base frame: front left, front right, rear left, rear right (m).
  std::array<Eigen::Vector2d, 4> Corners() const {
    return {Eigen::Vector2d(front, half_width), Eigen::Vector2d(front, -half_width),
            Eigen::Vector2d(-rear, half_width), Eigen::Vector2d(-rear, -half_width)};
  }
};

/// Pioneer 3-DX (the thesis's robot): 511 × 425 mm, the front edge 210 mm and the rear edge
/// 301 mm from the axle (ARIA's p3dx.p), the top plate 22 cm up (thesis Table 2.4).
inline constexpr Footprint kPioneerFootprint{};

}  // namespace omniguide::robot
