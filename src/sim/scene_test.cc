#include "omniguide/sim/scene.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "omniguide/core/units.h"
#include "omniguide/sim/world.h"
#include "testing/test_support.h"

namespace omniguide::sim {
namespace {

// A street that doubles back on itself: short segments, turns from 20° to 160° either way,
// so the mitred curb pieces reach far past their segments' ends.
World ZigZagWorld() {
  World world = *LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
  std::vector<Eigen::Vector2d> centerline = {{0.0, 0.0}};
  double heading = 0.0;
  const double turns[] = {20.0, -60.0, 110.0, -160.0, 45.0, 150.0, -90.0, 30.0, -135.0};
  for (std::size_t i = 0; i < std::size(turns); ++i) {
    const double length = 1.5 + 0.7 * static_cast<double>(i % 4);
    centerline.push_back(centerline.back() +
                         length * Eigen::Vector2d(std::cos(heading), std::sin(heading)));
    heading += DegToRad(turns[i]);
  }
  world.route.centerline = centerline;
  world.route.start_curb_distance = 1.0;
  return world;
}

TEST(SceneTest, TheCurbPiecesNearARaysGroundHitAreAllItCanMeet) {
  const Scene scene(ZigZagWorld());
  DynamicState dynamic;
  dynamic.T_world_base = {-50.0, -50.0, 0.0};  // the robot's body out of the way
  dynamic.robot_body = Scene::RobotBody(dynamic.T_world_base);
  std::mt19937 random(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double length = scene.route().length();
  int curb_hits = 0;
  for (int k = 0; k < 200000; ++k) {
    // Eyes over the street at camera heights, rays down at angles from steep to grazing.
    const Eigen::Vector2d eye =
        scene.route().PointAt(unit(random) * length, 6.0 * unit(random) - 3.0);
    const double azimuth = 2.0 * kPi * unit(random),
                 depression = DegToRad(0.5 + 70.0 * unit(random));
    const Eigen::Vector3f origin(static_cast<float>(eye.x()), static_cast<float>(eye.y()),
                                 static_cast<float>(0.2 + 1.0 * unit(random)));
    const Eigen::Vector3f direction(static_cast<float>(std::cos(depression) * std::cos(azimuth)),
                                    static_cast<float>(std::cos(depression) * std::sin(azimuth)),
                                    static_cast<float>(-std::sin(depression)));
    const std::optional<Hit> near =
        scene.Intersect(origin, direction, dynamic, 1e-4f, 200.0f, ~std::uint64_t{0}, false);
    const std::optional<Hit> every =
        scene.Intersect(origin, direction, dynamic, 1e-4f, 200.0f, ~std::uint64_t{0}, true);
    ASSERT_EQ(near.has_value(), every.has_value()) << "ray " << k;
    if (!near) continue;
    ASSERT_EQ(near->t, every->t) << "ray " << k;
    ASSERT_EQ(near->kind, every->kind) << "ray " << k;
    ASSERT_EQ(near->normal, every->normal) << "ray " << k;
    curb_hits += near->kind == SurfaceKind::kCurbTop || near->kind == SurfaceKind::kCurbSide;
  }
  EXPECT_GT(curb_hits, 5000);  // the comparison met the curb often, not just the ground
}

TEST(SceneTest, TheRouteLookupFindsTheNearestSegmentNearAndFar) {
  const Scene scene(ZigZagWorld());
  const RouteGeometry& route = scene.route();
  std::mt19937 random(9);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Points on the street, in both lookup grids and beyond them, as the renderer's rays land.
  for (const double range : {5.0, 40.0, 250.0, 400.0}) {
    for (int k = 0; k < 20000; ++k) {
      const Eigen::Vector2d point = route.PointAt(unit(random) * route.length(), 0.0) +
                                    range * unit(random) *
                                        Eigen::Vector2d(std::cos(2.0 * kPi * unit(random)),
                                                        std::sin(2.0 * kPi * unit(random)));
      double nearest = std::numeric_limits<double>::infinity();
      for (int i = 0; i < route.segment_count(); ++i) {
        nearest = std::min(nearest, route.SegmentDistanceSquared(i, point));
      }
      const RouteLocation at = route.Locate(point);
      ASSERT_NEAR(route.SegmentDistanceSquared(at.segment, point), nearest, 1e-9 * (1.0 + nearest))
          << "range " << range << ", point " << point.transpose();
    }
  }
}

}  // namespace
}  // namespace omniguide::sim
