#include "omniguide/nav/teach_control.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "omniguide/core/units.h"

namespace omniguide::nav {
namespace {

GuideObservation Line(double gamma, double distance) {
  GuideObservation o;
  o.found = true;
  o.gamma = gamma;
  o.distance = distance;
  return o;
}

TEST(CurbFollowerTest, SteersTowardTheSetDistanceAndParallel) {
  CurbFollower follower{CurbFollowerOptions{}};
  // Curb on the right, too far: turn right (negative); too near: turn left.
  EXPECT_LT(follower.Update(Line(0.0, 1.2), 0.0).command.angular, 0.0);
  EXPECT_GT(follower.Update(Line(0.0, 0.9), 0.0).command.angular, 0.0);
  // At the set distance, a line pointing left (γ > 0, the robot heads right of it): turn left.
  EXPECT_GT(follower.Update(Line(DegToRad(5.0), 1.0), 0.0).command.angular, 0.0);
  // Exactly on the line and parallel: straight at cruise speed.
  const FollowerDecision on = follower.Update(Line(0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(on.command.angular, 0.0);
  EXPECT_DOUBLE_EQ(on.command.linear, CurbFollowerOptions{}.cruise_speed);
  EXPECT_FALSE(on.in_damage_zone);
  // The mirror image for a curb on the left.
  CurbFollowerOptions left;
  left.curb_side = CurbSide::kLeft;
  CurbFollower left_follower{left};
  EXPECT_GT(left_follower.Update(Line(0.0, 1.2), 0.0).command.angular, 0.0);
}

TEST(CurbFollowerTest, SlowsInTheDamageZonesAndStopsWhenLost) {
  CurbFollower follower{CurbFollowerOptions{}};
  const CurbFollowerOptions o;
  for (const double d :
       {o.set_distance - o.damage_near - 0.05, o.set_distance + o.damage_far + 0.05}) {
    const FollowerDecision z = follower.Update(Line(0.0, d), 0.0);
    EXPECT_TRUE(z.in_damage_zone) << d;
    EXPECT_DOUBLE_EQ(z.command.linear, o.damage_speed);
  }
  const FollowerDecision lost = follower.Update(GuideObservation{}, 0.0);
  EXPECT_EQ(lost.state, FollowerState::kLost);
  EXPECT_DOUBLE_EQ(lost.command.linear, 0.0);
  EXPECT_DOUBLE_EQ(lost.command.angular, 0.0);
}

TEST(CurbFollowerTest, TurnsNinetyDegreesAtAnOuterCorner) {
  CurbFollower follower{CurbFollowerOptions{}};
  GuideObservation corner = Line(0.0, 1.0);
  corner.ahead = true;
  corner.ahead_distance = 1.2;
  const FollowerDecision start = follower.Update(corner, 0.0);
  EXPECT_TRUE(start.turning_point);
  EXPECT_GT(start.command.angular, 0.0);  // away from a right-hand curb: left
  EXPECT_DOUBLE_EQ(start.command.linear, 0.0);
  // Keeps turning (no new turning point) until the heading is 90° on, then follows again.
  double heading = 0.0;
  int cycles = 0;
  for (; cycles < 200; ++cycles) {
    const FollowerDecision d = follower.Update(Line(0.0, 1.0), heading);
    EXPECT_FALSE(d.turning_point);
    if (d.state != FollowerState::kTurningCorner) break;
    heading += d.command.angular * 0.1;
  }
  EXPECT_LT(cycles, 200);
  EXPECT_NEAR(heading, kPi / 2.0, CurbFollowerOptions{}.corner_tolerance + 0.01);
  // A curb seen far ahead is not a corner yet.
  CurbFollower other{CurbFollowerOptions{}};
  corner.ahead_distance = 2.5;
  EXPECT_FALSE(other.Update(corner, 0.0).turning_point);
}

TEST(BlindNavigatorTest, ForwardHoldsTheLineAndTurnsStopAtTheAngle) {
  BlindNavigator blind{BlindNavigatorOptions{}};
  EXPECT_FALSE(blind.moving());
  blind.Apply(BlindCommand::kForward, Pose2{0.0, 0.0, 0.3});
  const robot::VelocityCommand f = blind.Update(Pose2{0.0, 0.0, 0.32});  // turned left
  EXPECT_GT(f.linear, 0.0);
  EXPECT_LT(f.angular, 0.0);
  // Drifted left of the line with the heading still on it: steer right, back to the line.
  const robot::VelocityCommand back =
      blind.Update(Pose2{-0.1 * std::sin(0.3), 0.1 * std::cos(0.3), 0.3});
  EXPECT_LT(back.angular, 0.0);
  // A robot that drifts left by Table 4.1's amount each step is held on the line.
  Pose2 pose{0.0, 0.0, 0.0};
  blind.Apply(BlindCommand::kForward, pose);
  for (int i = 0; i < 300; ++i) {
    const robot::VelocityCommand c = blind.Update(pose);
    const double step = c.linear * 0.1;
    pose.yaw += c.angular * 0.1 + 0.001;  // the body turns left as it drives
    pose.x += step * std::cos(pose.yaw);
    pose.y += step * std::sin(pose.yaw) + 0.0095 * step;  // and crabs left (atan y'(0))
  }
  EXPECT_GT(pose.x, 9.0);
  EXPECT_LT(std::abs(pose.y), 0.03);  // holding the heading alone: ≈ 0.5 m
  blind.Apply(BlindCommand::kTurnRight, Pose2{});
  Pose2 turning;
  for (int i = 0; i < 200 && blind.moving(); ++i)
    turning.yaw += blind.Update(turning).angular * 0.1;
  EXPECT_FALSE(blind.moving());
  EXPECT_NEAR(turning.yaw, -kPi / 2.0, BlindNavigatorOptions{}.tolerance + 0.01);
  blind.Apply(BlindCommand::kStop, turning);
  EXPECT_DOUBLE_EQ(blind.Update(turning).linear, 0.0);
}

TEST(SafetySupervisorTest, StopsOnStaleOrMissingOrNonFiniteInput) {
  const SafetySupervisor supervisor{SafetyOptions{}};
  robot::Odometry odometry;
  odometry.stamp = 10.0;
  const robot::VelocityCommand go{0.4, 0.1};
  EXPECT_FALSE(supervisor.Gate(go, 10.1, 10.0, odometry).stopped);
  EXPECT_EQ(supervisor.Gate(go, 10.1, std::nullopt, odometry).reason, "no camera frame");
  EXPECT_TRUE(supervisor.Gate(go, 11.0, 10.0, odometry).stopped);  // stale frame
  robot::Odometry nan = odometry;
  nan.pose.x = std::numeric_limits<double>::quiet_NaN();
  const SafetySupervisor::Verdict v = supervisor.Gate(go, 10.1, 10.0, nan);
  EXPECT_TRUE(v.stopped);
  EXPECT_NE(v.reason.find("odometry"), std::string::npos);
  EXPECT_DOUBLE_EQ(v.command.linear, 0.0);
  EXPECT_TRUE(supervisor.Gate({std::nan(""), 0.0}, 10.1, 10.0, odometry).stopped);
}

}  // namespace
}  // namespace omniguide::nav
