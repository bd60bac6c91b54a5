// Alg. 6.3–6.5 as corrected (ERRATA 20–21): avoidance points, the virtual node, the side.
#include "omniguide/nav/avoidance.h"

#include <gtest/gtest.h>

#include "omniguide/core/units.h"

namespace omniguide::nav {
namespace {

// A straight taught segment along +x on y = 0, the curb's edge 1.0 m to the right and the
// sidewalk's other edge 2.0 m to the left (a 3 m sidewalk); the robot on it at x = 10.
RouteContext Straight() {
  RouteContext route;
  route.from = {0.0, 0.0};
  route.to = {20.0, 0.0};
  route.after = Eigen::Vector2d(40.0, 0.0);
  route.curb_offset = -1.0;
  route.far_offset = 2.0;
  return route;
}

ObstacleSighting Seen(double d0, double depth, double y_right, double y_left,
                      const Pose2& from = {10.0, 0.0, 0.0}) {
  return {from, d0, depth, y_right, y_left};
}

TEST(AvoidanceTest, Eq65PointsBesideTheExtentAndTheShorterSideInMidSidewalk) {
  const AvoidanceOptions options;
  const AvoidancePlan plan = PlanAvoidance(Seen(2.0, 0.5, -0.1, 0.4), Straight(), options);
  const double offset = options.passer_half_width + options.clearance;  // 0.5 m
  EXPECT_TRUE(plan.ap1.isApprox(Eigen::Vector2d(12.0, 0.4 + offset)));
  EXPECT_TRUE(plan.ap2.isApprox(Eigen::Vector2d(12.0, -0.1 - offset)));
  EXPECT_TRUE(plan.ap1_fits && plan.ap2_fits);
  EXPECT_FALSE(plan.blocked);
  // The box reaches further left than right: passing on the right is shorter.
  EXPECT_LT(plan.d2, plan.d1);
  EXPECT_EQ(plan.side, AvoidSide::kRight);
  EXPECT_TRUE(plan.chosen.isApprox(plan.ap2));
}

TEST(AvoidanceTest, ErrataTwentyOneTheVirtualNodeIsTwoD0PlusDepthFromTheVehiclesProjection) {
  // The robot 0.3 m off the line: N_VD is on the segment, 2·D₀ + DEPTH past its projection
  // (not past NODE_F, as Eq. 6.3 read literally puts it), and past the obstacle's far side.
  const AvoidancePlan plan = PlanAvoidance(Seen(2.0, 0.5, -0.1, 0.4, {10.0, 0.3, 0.0}), Straight());
  EXPECT_TRUE(plan.virtual_node.isApprox(Eigen::Vector2d(10.0 + 2 * 2.0 + 0.5, 0.0)));
  EXPECT_GT(plan.virtual_node.x(), 10.0 + 2.0 + 0.5);
  EXPECT_FALSE(plan.aims_past_turn);
  EXPECT_TRUE(plan.aim.isApprox(plan.virtual_node));
}

TEST(AvoidanceTest, TheOffsetIsHeldPastTheFarSideAndTheReturnIsNotSteeperThanTheApproach) {
  AvoidanceOptions options;
  options.return_angle = 0.35;  // 20°: shallower than Eq. 6.4's N_VD here
  // DEPTH 0 (the top's far edge hidden): the offset is held min_depth + hold_past past the AP.
  const AvoidancePlan plan = PlanAvoidance(Seen(2.0, 0.0, -0.1, 0.4), Straight(), options);
  ASSERT_EQ(plan.side, AvoidSide::kRight);
  EXPECT_TRUE(plan.pass.isApprox(plan.chosen +
                                 Eigen::Vector2d(options.min_depth + options.hold_past, 0.0)));
  // 2·D₀ + DEPTH = 4 m past the robot would come back at 0.6 m / 1.1 m: N_VD moves out to
  // the return angle's length past the pass point.
  const double lateral = std::abs(plan.pass.y());
  EXPECT_NEAR(plan.virtual_node.x(), plan.pass.x() + lateral / std::tan(options.return_angle),
              1e-9);
  EXPECT_NEAR(plan.virtual_node.y(), 0.0, 1e-12);
}

TEST(AvoidanceTest, NearTheCurbItPassesOnTheFarSide) {
  const AvoidancePlan plan = PlanAvoidance(Seen(2.0, 0.5, -0.7, -0.2), Straight());
  EXPECT_FALSE(plan.ap2_fits);  // 1.2 m right of the line: over the curb
  EXPECT_TRUE(plan.ap1_fits);
  EXPECT_EQ(plan.side, AvoidSide::kLeft);
  EXPECT_NE(plan.reason.find("right side refused"), std::string::npos) << plan.reason;
}

TEST(AvoidanceTest, NearTheOtherEdgeItPassesCurbSideStillOnTheSidewalk) {
  const AvoidanceOptions options;
  const AvoidancePlan plan = PlanAvoidance(Seen(2.0, 0.6, 0.0, 1.8), Straight(), options);
  EXPECT_FALSE(plan.ap1_fits);
  ASSERT_TRUE(plan.ap2_fits);
  EXPECT_EQ(plan.side, AvoidSide::kRight);
  // The passer's right side stays inside the curb by the margin.
  EXPECT_GE(plan.chosen.y() - options.passer_half_width, -1.0 + options.edge_margin - 1e-9);
}

TEST(AvoidanceTest, AFullyBlockedSidewalkIsBlockedWithTheReasonForEachSide) {
  const AvoidancePlan plan = PlanAvoidance(Seen(2.5, 0.4, -1.0, 2.0), Straight());
  EXPECT_TRUE(plan.blocked);
  EXPECT_EQ(plan.side, AvoidSide::kNone);
  EXPECT_NE(plan.reason.find("sidewalk blocked"), std::string::npos);
  EXPECT_NE(plan.reason.find("left side"), std::string::npos);
  EXPECT_NE(plan.reason.find("right side"), std::string::npos);
}

TEST(AvoidanceTest, ErrataTwentyPastATurningNodeItAimsForTheNodeAfterTheTurn) {
  RouteContext corner = Straight();
  corner.to = {12.0, 0.0};
  corner.to_is_turning = true;
  corner.after = Eigen::Vector2d(12.0, 10.0);
  // An obstacle 1 m ahead, just before the corner: N_VD at 10 + 2.5 = 12.5 > 12 m.
  const AvoidancePlan plan = PlanAvoidance(Seen(1.0, 0.5, -0.2, 0.2), corner);
  EXPECT_TRUE(plan.aims_past_turn);
  EXPECT_TRUE(plan.aim.isApprox(Eigen::Vector2d(12.0, 10.0)));
  // The same node not a turn: straight on to N_VD.
  corner.to_is_turning = false;
  const AvoidancePlan straight_on = PlanAvoidance(Seen(1.0, 0.5, -0.2, 0.2), corner);
  EXPECT_FALSE(straight_on.aims_past_turn);
  EXPECT_NEAR(straight_on.aim.y(), 0.0, 1e-12);
  EXPECT_GE(straight_on.aim.x(), 12.5);
  // N_VD short of the turning node: no change.
  const AvoidancePlan early = PlanAvoidance(Seen(0.6, 0.2, -0.2, 0.2, {8.0, 0.0, 0.0}), Straight());
  EXPECT_FALSE(early.aims_past_turn);
}

TEST(AvoidanceTest, TheObstacleIsPlacedFromThePoseItWasSeenFrom) {
  // Heading +y on a segment along +y (curb on the right, i.e. at +x): the obstacle's left is
  // toward −x.
  RouteContext route;
  route.from = {0.0, 0.0};
  route.to = {0.0, 20.0};
  route.curb_offset = -1.0;
  route.far_offset = 2.0;
  const AvoidancePlan plan =
      PlanAvoidance(Seen(2.0, 0.5, -0.1, 0.4, {0.0, 10.0, DegToRad(90.0)}), route);
  EXPECT_TRUE(plan.o_left.isApprox(Eigen::Vector2d(-0.4, 12.0)));
  EXPECT_TRUE(plan.o_right.isApprox(Eigen::Vector2d(0.1, 12.0)));
  EXPECT_EQ(plan.side, AvoidSide::kRight);
  EXPECT_GT(plan.chosen.x(), 0.1);  // to the robot's right: +x
}

TEST(AvoidanceTest, OptionsAreValidated) {
  std::string error;
  EXPECT_TRUE(AvoidanceOptions{}.IsValid(&error));
  AvoidanceOptions bad;
  bad.passer_half_width = 0.0;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("avoidance"), std::string::npos);
}

}  // namespace
}  // namespace omniguide::nav
