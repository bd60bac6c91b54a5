#include "omniguide/sim/clearance.h"

#include <gtest/gtest.h>

#include "omniguide/robot/interfaces.h"

namespace omniguide::sim {
namespace {

Obstacle BoxAt(double x, double y, double yaw = 0.0) {
  Obstacle o;
  o.position = {x, y};
  o.size = {0.4, 0.6, 0.5};
  o.yaw = yaw;
  return o;
}

TEST(ClearanceTest, FootprintToBoxCylinderAndDisc) {
  const auto footprint = RobotFootprint({0.0, 0.0, 0.0});
  // The front edge is 0.21 m ahead of the axle; a box whose near face is at 1.0 m.
  EXPECT_NEAR(FootprintClearance(footprint, BoxAt(1.2, 0.0)), 1.0 - robot::kPioneerFootprint.front,
              1e-12);
  // Beside: the footprint's left edge at 0.2125 m, the box's right face at 0.7 m.
  EXPECT_NEAR(FootprintClearance(footprint, BoxAt(0.0, 1.0)),
              0.7 - robot::kPioneerFootprint.half_width, 1e-12);
  EXPECT_EQ(FootprintClearance(footprint, BoxAt(0.1, 0.1)), 0.0);  // overlapping
  // Crossed like a plus sign with no corner inside the other: still touching.
  Obstacle bar = BoxAt(0.0, 0.0);
  bar.size = {0.1, 3.0, 0.5};
  EXPECT_EQ(FootprintClearance(footprint, bar), 0.0);
  Obstacle bin;
  bin.type = ObstacleType::kCylinder;
  bin.size = {0.5, 0.5, 1.0};
  bin.position = {1.0, 0.0};
  EXPECT_NEAR(FootprintClearance(footprint, bin), 1.0 - 0.25 - robot::kPioneerFootprint.front,
              1e-12);
  EXPECT_NEAR(DiscClearance({-1.0, 0.0}, 0.25, bin), 2.0 - 0.5, 1e-12);
  EXPECT_NEAR(DiscClearance({1.2, 1.0}, 0.25, BoxAt(1.2, 0.0)), 1.0 - 0.3 - 0.25, 1e-12);
  EXPECT_NEAR(FootprintDiscClearance(footprint, {-1.0, 0.0}, 0.2),
              1.0 - robot::kPioneerFootprint.rear - 0.2, 1e-12);
}

TEST(ClearanceTest, TheTruthsFootprintIsTheRobotsBody) {
  // One body for everything: the truth's outline at a pose holds the footprint's corners moved
  // there, and spans the Pioneer's 511 × 425 mm.
  const robot::Footprint& body = robot::kPioneerFootprint;
  EXPECT_NEAR(body.length(), 0.511, 1e-12);
  EXPECT_NEAR(2.0 * body.half_width, 0.425, 1e-12);
  const Pose2 pose{2.0, -1.0, 0.7};
  const auto outline = RobotFootprint(pose);
  for (const Eigen::Vector2d& corner : body.Corners()) {
    const Eigen::Vector2d there = pose * corner;
    double nearest = 1e9;
    for (const Eigen::Vector2d& p : outline) nearest = std::min(nearest, (p - there).norm());
    EXPECT_LT(nearest, 1e-12) << corner.transpose();
  }
}

}  // namespace
}  // namespace omniguide::sim
