#include "omniguide/sim/scene.h"

#include <gtest/gtest.h>

#include <limits>
#include <map>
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

// A ray fixed on the robot, worked out once in the base frame (ConstantsOf), must meet what the
// whole query meets in the world: the robot's own body, the ground and curb behind it, the
// follower's legs in front of either, for every pose and with culling on or off.
TEST(SceneTest, ARaysConstantsOnTheRobotGiveTheWholeQuerysHit) {
  const Scene scene(ZigZagWorld());
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double length = scene.route().length();
  int body_hits = 0, ground_or_curb_hits = 0, leg_hits = 0;
  for (int k = 0; k < 100000; ++k) {
    // A pose on the street, the follower 0.7 m behind.
    // Half the poses anywhere across the sidewalk, half astride the curb's band.
    const double s = unit(random) * length;
    const double lateral =
        k % 2 ? 2.0 * unit(random) - 1.0 : scene.curb_inner_lateral() + 1.0 * unit(random) - 0.5;
    const Eigen::Vector2d at = scene.route().PointAt(s, lateral);
    DynamicState dynamic;
    dynamic.T_world_base = {at.x(), at.y(), scene.route().HeadingAt(s) + 0.6 * unit(random) - 0.3};
    dynamic.robot_body = Scene::RobotBody(dynamic.T_world_base);
    const Pose2& T = dynamic.T_world_base;
    for (const double side : {-0.15, 0.15}) {
      VerticalCylinder leg;
      const Eigen::Vector2d foot = T * Eigen::Vector2d(-0.7, side);
      leg.centre = foot.cast<float>();
      leg.radius = 0.06f;
      leg.z_max = 0.85f;
      dynamic.legs.push_back(leg);
    }
    // Rays from where a camera sits over the robot, steep down to level and up; and, as a
    // sensor fixed beside the body would cast them, rays from low around it toward it (those
    // can pass over the curb and come down to it before they reach the body's side).
    const bool beside = k % 4 == 0;
    const double around = 2.0 * kPi * unit(random), off = 0.5 + 0.5 * unit(random);
    const Eigen::Vector3f origin_base =
        beside ? Eigen::Vector3f(static_cast<float>(off * std::cos(around)),
                                 static_cast<float>(off * std::sin(around)),
                                 static_cast<float>(0.13 + 0.3 * unit(random)))
               : Eigen::Vector3f(static_cast<float>(0.3 * unit(random) - 0.1),
                                 static_cast<float>(0.2 * unit(random) - 0.1),
                                 static_cast<float>(0.3 + 0.9 * unit(random)));
    const double azimuth =
                     beside ? around + kPi + 0.6 * unit(random) - 0.3 : 2.0 * kPi * unit(random),
                 elevation = beside ? DegToRad(-30.0 * unit(random))
                                    : DegToRad(-89.0 + 120.0 * unit(random));
    const Eigen::Vector3f direction_base(
        static_cast<float>(std::cos(elevation) * std::cos(azimuth)),
        static_cast<float>(std::cos(elevation) * std::sin(azimuth)),
        static_cast<float>(std::sin(elevation)));
    const RayConstants constants = scene.ConstantsOf(origin_base, direction_base, 1e-4f);
    // Into the world as the renderer moves its rays: a turn about z and a shift.
    const float c = static_cast<float>(std::cos(T.yaw)), sn = static_cast<float>(std::sin(T.yaw));
    const Eigen::Vector3f origin(
        c * origin_base.x() - sn * origin_base.y() + static_cast<float>(T.x),
        sn * origin_base.x() + c * origin_base.y() + static_cast<float>(T.y), origin_base.z());
    const Eigen::Vector3f direction(c * direction_base.x() - sn * direction_base.y(),
                                    sn * direction_base.x() + c * direction_base.y(),
                                    direction_base.z());
    const AzimuthCull cull = scene.CullByAzimuth(dynamic, T.translation(), T.yaw, 0.5);
    for (const std::uint64_t solids :
         {~std::uint64_t{0}, cull.masks[AzimuthCull::SectorOf(direction_base)]}) {
      const std::optional<Hit> whole =
          scene.Intersect(origin, direction, dynamic, 1e-4f, 200.0f, solids, false);
      const std::optional<Hit> known =
          scene.Intersect(origin, direction, dynamic, 1e-4f, 200.0f, solids, false, &constants);
      ASSERT_EQ(whole.has_value(), known.has_value()) << "ray " << k;
      if (!whole) continue;
      ASSERT_EQ(whole->kind, known->kind) << "ray " << k;
      ASSERT_EQ(whole->index, known->index) << "ray " << k;
      // The body's hit from the base frame differs from the world's by the rounding of world
      // coordinates tens of metres out (float steps of a few µm there): far below a pixel's
      // footprint (millimetres).
      ASSERT_NEAR(whole->t, known->t, 1e-4f) << "ray " << k;
      ASSERT_LT((whole->normal - known->normal).norm(), 1e-5f) << "ray " << k;
      ASSERT_EQ(whole->has_route, known->has_route) << "ray " << k;
      if (whole->has_route) {
        ASSERT_EQ(whole->route.s, known->route.s) << "ray " << k;
      }
      body_hits += whole->kind == SurfaceKind::kRobotBody;
      leg_hits += whole->kind == SurfaceKind::kLeg;
      ground_or_curb_hits += whole->kind == SurfaceKind::kRoad ||
                             whole->kind == SurfaceKind::kCurbTop ||
                             whole->kind == SurfaceKind::kCurbSide;
    }
  }
  // The comparison met each: the body, what lies beyond it, and legs in the way.
  EXPECT_GT(body_hits, 10000);
  EXPECT_GT(ground_or_curb_hits, 10000);
  EXPECT_GT(leg_hits, 100);
}

// The street-only query gives what the whole one gives a ray for which nothing but the street
// is left (no solid, no board, no hand): ground, curb top and curb side, to the bit.
TEST(SceneTest, TheStreetOnlyQueryGivesTheWholeQuerysHit) {
  const Scene scene(ZigZagWorld());
  std::mt19937 random(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double length = scene.route().length();
  std::map<SurfaceKind, int> kinds;
  int cleared = 0, cleared_by_path = 0;
  DynamicState dynamic;  // the body's bit is culled below: its box is not looked at
  for (int k = 0; k < 100000; ++k) {
    // From camera heights and from below the curb's top, over the sidewalk and the curb.
    const Eigen::Vector2d at = scene.route().PointAt(
        unit(random) * length, scene.curb_inner_lateral() + 3.0 * unit(random) - 1.0);
    const Eigen::Vector3f origin(
        static_cast<float>(at.x()), static_cast<float>(at.y()),
        static_cast<float>(k % 3 ? 0.3 + unit(random) : 0.12 * unit(random)));
    const double azimuth = 2.0 * kPi * unit(random),
                 elevation = DegToRad(k % 3 ? -80.0 * unit(random) : 20.0 * unit(random) - 10.0);
    const Eigen::Vector3f direction(static_cast<float>(std::cos(elevation) * std::cos(azimuth)),
                                    static_cast<float>(std::cos(elevation) * std::sin(azimuth)),
                                    static_cast<float>(std::sin(elevation)));
    const RayConstants constants = scene.ConstantsOf(origin, direction, 1e-4f);
    const std::optional<Hit> whole =
        scene.Intersect(origin, direction, dynamic, 1e-4f, 200.0f, 0, false, &constants);
    const std::optional<Hit> street =
        scene.IntersectStreet(origin, direction, constants, 1e-4f, 200.0f);
    ASSERT_EQ(whole.has_value(), street.has_value()) << "ray " << k;
    if (!whole) continue;
    ASSERT_EQ(whole->kind, street->kind) << "ray " << k;
    ASSERT_EQ(whole->t, street->t) << "ray " << k;
    ASSERT_EQ(whole->normal, street->normal) << "ray " << k;
    ASSERT_EQ(whole->has_route, street->has_route) << "ray " << k;
    ASSERT_EQ(whole->route.s, street->route.s) << "ray " << k;
    ASSERT_EQ(whole->route.lateral, street->route.lateral) << "ray " << k;
    // A ground hit that GroundHitMissesCurb clears is the hit (the renderer then shades it
    // without the query).
    if (constants.t_ground > 1e-4f && constants.t_ground < 200.0f) {
      const Eigen::Vector3f ground = origin + constants.t_ground * direction;
      const RouteLocation location = scene.route().Locate(Eigen::Vector2d(ground.x(), ground.y()));
      // Told the ground hit's location, the query gives the same.
      const std::optional<Hit> told =
          scene.IntersectStreet(origin, direction, constants, 1e-4f, 200.0f, &location);
      ASSERT_TRUE(told.has_value()) << "ray " << k;
      ASSERT_EQ(told->kind, whole->kind) << "ray " << k;
      ASSERT_EQ(told->t, whole->t) << "ray " << k;
      ASSERT_EQ(told->route.lateral, whole->route.lateral) << "ray " << k;
      if (scene.GroundHitMissesCurb(location, constants.curb_reach)) {
        ++cleared;
        ASSERT_EQ(whole->kind, SurfaceKind::kRoad) << "ray " << k;
        ASSERT_EQ(whole->t, constants.t_ground) << "ray " << k;
        ASSERT_EQ(whole->route.s, location.s) << "ray " << k;
      } else if (scene.RayMissesCurb(origin, direction, constants,
                                     Eigen::Vector2d(ground.x(), ground.y()))) {
        // Near the curb's band but its path stays beside every piece: the ground again.
        ++cleared_by_path;
        ASSERT_EQ(whole->kind, SurfaceKind::kRoad) << "ray " << k;
        ASSERT_EQ(whole->t, constants.t_ground) << "ray " << k;
        ASSERT_EQ(whole->route.s, location.s) << "ray " << k;
      }
    }
    ++kinds[whole->kind];
  }
  EXPECT_GT(kinds[SurfaceKind::kRoad], 10000);
  EXPECT_GT(kinds[SurfaceKind::kCurbTop], 1000);
  EXPECT_GT(kinds[SurfaceKind::kCurbSide], 1000);
  EXPECT_GT(cleared, 10000);
  EXPECT_GT(cleared_by_path, 2000);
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
      // Where along and across, from the segment's own geometry: arc length to its start
      // plus the clamped projection; the offset signed by side, the line's offset beyond the
      // route's ends.
      const std::vector<Eigen::Vector2d>& p = route.points();
      double start = 0.0;
      for (int i = 0; i < at.segment; ++i) start += (p[i + 1] - p[i]).norm();
      const Eigen::Vector2d a = p[at.segment], b = p[at.segment + 1];
      const Eigen::Vector2d u = (b - a).normalized();
      const double along = (point - a).dot(u),
                   cross = u.x() * (point - a).y() - u.y() * (point - a).x();
      const bool beyond = (at.segment == 0 && along < 0.0) ||
                          (at.segment + 1 == route.segment_count() && along > (b - a).norm());
      const double clamped = beyond ? along : std::clamp(along, 0.0, (b - a).norm());
      const double lateral =
          beyond ? cross
                 : std::copysign(std::sqrt(route.SegmentDistanceSquared(at.segment, point)), cross);
      ASSERT_NEAR(at.s, start + clamped, 1e-9) << "point " << point.transpose();
      ASSERT_NEAR(at.lateral, lateral, 1e-9) << "point " << point.transpose();
    }
  }
}

}  // namespace
}  // namespace omniguide::sim
