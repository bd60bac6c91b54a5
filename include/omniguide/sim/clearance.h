// Ground-truth clearances in the plane (m) between the robot's footprint, a walker's disc and
// the world's obstacles, for the guide phase's summary and the obstacle tests. Overlap is 0.
#pragma once

#include <Eigen/Core>
#include <array>

#include "omniguide/core/pose.h"
#include "omniguide/sim/world.h"

namespace omniguide::sim {

/// The Pioneer 3-DX footprint at a base pose, counter-clockwise corners.
std::array<Eigen::Vector2d, 4> RobotFootprint(const Pose2& T_world_base);

/// m between the footprint and the obstacle's ground outline (a mat or an overhang counts:
/// the caller decides what the robot can pass over or under).
double FootprintClearance(const std::array<Eigen::Vector2d, 4>& footprint,
                          const Obstacle& obstacle);

/// m between a disc (centre, radius) and the obstacle's ground outline.
double DiscClearance(const Eigen::Vector2d& centre, double radius, const Obstacle& obstacle);

/// m between the footprint and a disc.
double FootprintDiscClearance(const std::array<Eigen::Vector2d, 4>& footprint,
                              const Eigen::Vector2d& centre, double radius);

}  // namespace omniguide::sim
