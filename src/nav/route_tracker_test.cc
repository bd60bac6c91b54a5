#include "omniguide/nav/route_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "omniguide/core/units.h"

namespace omniguide::nav {
namespace {

PathNode Node(double x, double y, std::optional<double> guide_distance,
              NodeType type = NodeType::kGeneral) {
  PathNode n;
  n.type = type;
  n.position = {x, y};
  n.guide_distance = guide_distance;
  return n;
}

// A curb on the right 1 m from the route along +x to x = 10, a left turn, and on along +y with
// the curb 1 m to the right of that leg (the line x = 11): an outer corner.
std::vector<PathNode> LeftCorner() {
  return {Node(0, 0, 1.0, NodeType::kStart), Node(10, 0, 1.0, NodeType::kTurning),
          Node(10, 10, 1.0, NodeType::kEnd)};
}

TEST(RouteTrackerTest, TheProjectionTestPassesNodesAndAStraightBendIsNotATurn) {
  // Alg. 6.2: N_i → N_{i+1} is passed once the projection of P − N_i reaches |V|.
  RouteTracker tracker({Node(0, 0, 1.0, NodeType::kStart), Node(5, 0, 1.0), Node(10, 0.5, 1.0),
                        Node(15, 0.5, 1.0, NodeType::kEnd)},
                       RouteTrackerOptions{});
  EXPECT_EQ(tracker.Advance({4.9, 0.3, 0.0}), 0);
  EXPECT_NEAR(tracker.Remaining({4.9, 0.3, 0.0}), 0.1, 1e-12);
  EXPECT_FALSE(tracker.TurnAtEnd());  // a 5.7° bend is followed, not turned in place
  EXPECT_EQ(tracker.Advance({5.1, -0.2, 0.0}), 1);
  EXPECT_EQ(tracker.segment(), 1);
  // Past both remaining nodes at once: arrived.
  EXPECT_EQ(tracker.Advance({15.2, 0.5, 0.0}), 2);
  EXPECT_TRUE(tracker.arrived());
}

TEST(RouteTrackerTest, ATurningNodeIsNotPassedUntilTheTurnIsDone) {
  RouteTracker tracker(LeftCorner(), RouteTrackerOptions{});
  ASSERT_TRUE(tracker.TurnAtEnd());
  EXPECT_NEAR(tracker.TurnHeading(), kPi / 2.0, 1e-12);
  EXPECT_EQ(tracker.Advance({10.3, 0.0, 0.0}), 0);  // overshot, but the turn comes first
  EXPECT_EQ(tracker.segment(), 0);
  EXPECT_GT(tracker.TurnCommand(0.0).angular, 0.0);  // a left turn
  EXPECT_FALSE(tracker.TurnDone(1.0));
  EXPECT_TRUE(tracker.TurnDone(kPi / 2.0 - 0.01));
  tracker.FinishTurn();
  EXPECT_EQ(tracker.segment(), 1);
}

TEST(RouteTrackerTest, CornersAreTheTurningNodesAndTheNodesTurnedInPlaceAt) {
  // A general node where the route turns by 90° is a corner too (turned in place at); a
  // turning node on a straight line is one by its type; the start and end are not.
  RouteTracker tracker({Node(0, 0, 1.0, NodeType::kStart), Node(5, 0, 1.0),
                        Node(5, 5, 1.0, NodeType::kTurning), Node(5, 10, 1.0, NodeType::kEnd)},
                       RouteTrackerOptions{});
  EXPECT_TRUE(tracker.NearCorner({4.0, 0.0, 0.0}, 1.01));
  EXPECT_FALSE(tracker.NearCorner({3.9, 0.0, 0.0}, 1.0));
  EXPECT_TRUE(tracker.NearCorner({5.0, 4.5, 0.0}, 0.6));
  EXPECT_FALSE(tracker.NearCorner({0.0, 0.0, 0.0}, 0.5));
  EXPECT_FALSE(tracker.NearCorner({5.0, 10.0, 0.0}, 0.5));
  // The corner zone: along a segment that starts or ends at a turning node.
  RouteTracker corner(LeftCorner(), RouteTrackerOptions{});
  EXPECT_TRUE(corner.InCornerZone({8.6, 0.0, 0.0}, 1.5));   // 1.4 m before the turning node
  EXPECT_FALSE(corner.InCornerZone({8.4, 0.0, 0.0}, 1.5));  // 1.6 m before it
  corner.FinishTurn();
  EXPECT_TRUE(corner.InCornerZone({10.0, 1.4, kPi / 2.0}, 1.5));  // 1.4 m after it
  EXPECT_FALSE(corner.InCornerZone({10.0, 1.6, kPi / 2.0}, 1.5));
}

TEST(RouteTrackerTest, TheTaughtCurbLineLiesTheNodesGuideDistanceToTheCurbSide) {
  const RouteTracker tracker(LeftCorner(), RouteTrackerOptions{});
  const CurbLine first = tracker.CurbLineOf(0), second = tracker.CurbLineOf(1);
  EXPECT_NEAR(first.point.y(), -1.0, 1e-12);  // curb on the right of +x
  EXPECT_NEAR(first.direction, 0.0, 1e-12);
  EXPECT_NEAR(second.point.x(), 11.0, 1e-12);  // curb on the right of +y
  EXPECT_NEAR(second.direction, kPi / 2.0, 1e-12);
}

TEST(RouteTrackerTest, TheTurnSweepClearanceIsTheNearestCornerOfTheTurningBody) {
  const RouteTracker tracker(LeftCorner(), RouteTrackerOptions{});
  // At the node heading +x: the front corners reach furthest toward the next leg's curb
  // (x = 11) at 45° into the turn, r = √(0.210² + 0.2125²) from the axle; the rear corners
  // swing toward the first leg's curb (y = −1) by up to √(0.301² + 0.2125²) ≈ 0.368 m.
  const double front_reach =
      std::hypot(robot::kPioneerFootprint.front, robot::kPioneerFootprint.half_width);
  const double rear_reach =
      std::hypot(robot::kPioneerFootprint.rear, robot::kPioneerFootprint.half_width);
  EXPECT_NEAR(tracker.TurnSweepClearance({10.0, 0.0, 0.0}),
              std::min(1.0 - front_reach, 1.0 - rear_reach), 2e-3);
  // Nearer the next curb, it is that curb's distance minus the front corners' reach.
  EXPECT_NEAR(tracker.TurnSweepClearance({10.5, 0.0, 0.0}), 0.5 - front_reach, 2e-3);
  // Part-way into the turn the sweep left is shorter: from 60° on, the front corner's reach
  // toward the next curb is its reach at 60°.
  EXPECT_NEAR(tracker.TurnSweepClearance({10.3, 0.3, DegToRad(60.0)}),
              0.7 - (robot::kPioneerFootprint.front * 0.5 +
                     robot::kPioneerFootprint.half_width * std::sin(DegToRad(60.0))),
              2e-3);
  // An inner corner (turning right, toward the curb): the next leg's curb line (x = 9)
  // extended behind the robot is the pavement it came along, not curb. Short of that line
  // the only curb near the body is the first leg's (y = −1).
  const RouteTracker inner({Node(0, 0, 1.0, NodeType::kStart), Node(10, 0, 1.0, NodeType::kTurning),
                            Node(10, -10, 1.0, NodeType::kEnd)},
                           RouteTrackerOptions{});
  EXPECT_NEAR(inner.CurbLineOf(1).point.x(), 9.0, 1e-12);
  EXPECT_GT(inner.TurnSweepClearance({9.5, 0.0, 0.0}), 0.6);
  // Only the next leg known at an inner corner: no bound (its extension may be pavement).
  const RouteTracker blind_then_inner(
      {Node(0, 0, std::nullopt, NodeType::kStart), Node(10, 0, 1.0, NodeType::kTurning),
       Node(10, -10, 1.0, NodeType::kEnd)},
      RouteTrackerOptions{});
  EXPECT_TRUE(std::isinf(blind_then_inner.TurnSweepClearance({9.5, 0.0, 0.0})));
  // With the last node ahead there is no turn.
  RouteTracker at_end(LeftCorner(), RouteTrackerOptions{});
  at_end.FinishTurn();
  EXPECT_TRUE(std::isinf(at_end.TurnSweepClearance({10.0, 5.0, kPi / 2.0})));
}

TEST(RouteTrackerTest, LeavingAnInnerCornerTheStraightLegBeyondIsTheLine) {
  // The corner world's shape: the teacher's robot followed the curb round a right turn, so the
  // turning node lies on its curve (0.3 m short of the next leg's line, measured 0.8 m from the
  // curb mid-curve) and the chord to the next node cuts inside the taught path.
  const RouteTracker tracker({Node(0, 0, 1.0, NodeType::kStart), Node(10, 0, 1.0),
                              Node(10.9, -0.2, 0.8, NodeType::kTurning), Node(11.2, -3.4, 1.0),
                              Node(11.2, -6.6, 1.0), Node(11.2, -10, 1.0, NodeType::kEnd)},
                             RouteTrackerOptions{});
  EXPECT_EQ(tracker.Reference(0), 0);
  EXPECT_EQ(tracker.Reference(1), 1);  // toward the turn: its own chord
  EXPECT_EQ(tracker.Reference(2), 3);  // leaving the turn: the straight leg beyond
  EXPECT_EQ(tracker.Reference(3), 3);
  // Its curb line is that leg's (x = 10.2, the curb 1 m right of the southward leg), not
  // tilted through the turning node's mid-curve measurement.
  const CurbLine after = tracker.CurbLineOf(2);
  EXPECT_NEAR(after.point.x(), 10.2, 1e-12);
  EXPECT_NEAR(after.direction, -kPi / 2.0, 1e-12);
  RouteTracker moving = tracker;
  moving.Advance({10.9, -0.2, 0.0});
  ASSERT_EQ(moving.segment(), 1);
  ASSERT_TRUE(moving.TurnAtEnd());
  moving.FinishTurn();
  ASSERT_EQ(moving.segment(), 2);
  // The guide distance to keep is the leg's 1.0 m all along, not 0.8 m rising to 1.0 m.
  EXPECT_NEAR(moving.SetDistance({10.9, -0.2, -kPi / 2.0}), 1.0, 1e-12);
  EXPECT_NEAR(moving.SetDistance({11.1, -1.7, -kPi / 2.0}), 1.0, 1e-12);
  // On the chord and along it, the robot still steers left, out onto the leg's line.
  const double chord = std::atan2(-3.2, 0.3);
  EXPECT_GT(moving.SteerAlongSegment({10.9, -0.2, chord}), 0.05);
  // On the leg's line, along it: straight on.
  EXPECT_NEAR(moving.SteerAlongSegment({11.2, -1.0, -kPi / 2.0}), 0.0, 1e-12);
  // Where the turn is followed by another turn there is no straight leg to take: its own.
  EXPECT_EQ(RouteTracker(LeftCorner(), RouteTrackerOptions{}).Reference(1), 1);
}

}  // namespace
}  // namespace omniguide::nav
