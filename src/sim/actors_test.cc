#include "omniguide/sim/actors.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omniguide/robot/interfaces.h"

namespace omniguide::sim {
namespace {

constexpr double kDt = 0.01;

// Drives a robot straight along +x at `speed` (m/s) for `seconds`, stepping the person.
void Drive(GuidedPersonModel& person, Pose2& robot, double& time, double speed, double seconds,
           double* min_gap = nullptr) {
  for (double t = 0.0; t < seconds - 1e-9; t += kDt) {
    robot.x += speed * kDt;
    time += kDt;
    person.Step(kDt, time, robot);
    if (min_gap) *min_gap = std::min(*min_gap, person.gap());
  }
}

TEST(GuidedPersonTest, WalksBehindASlowerRobotNeverCloserThanTheComfortGap) {
  GuidedPerson p;
  p.speed = 1.0;
  GuidedPersonModel person(p, Follower{}, Pose2{}, robot::kPioneerFootprint.rear);
  EXPECT_NEAR(person.gap(), p.start_gap, 1e-9);
  Pose2 robot;
  double time = 0.0, min_gap = 1e9;
  Drive(person, robot, time, 0.5, 30.0, &min_gap);
  EXPECT_GE(min_gap, p.comfort_gap - 1e-6);
  EXPECT_NEAR(person.speed(), 0.5, 0.01);  // matches the robot's pace
  EXPECT_EQ(person.activity(), PersonActivity::kWalking);
  // The robot stops: so does the person, short of it.
  Drive(person, robot, time, 0.0, 5.0, &min_gap);
  EXPECT_NEAR(person.speed(), 0.0, 1e-9);
  EXPECT_GE(min_gap, p.comfort_gap - 1e-6);
  // Walking along the robot's own track: on the line it drove.
  EXPECT_NEAR(person.position().y(), 0.0, 1e-9);
}

TEST(GuidedPersonTest, FallsBehindARobotFasterThanTheyWalk) {
  GuidedPerson p;
  p.speed = 0.7;
  GuidedPersonModel person(p, Follower{}, Pose2{}, robot::kPioneerFootprint.rear);
  Pose2 robot;
  double time = 0.0;
  Drive(person, robot, time, 1.0, 10.0);
  EXPECT_NEAR(person.speed(), 0.7, 1e-9);
  EXPECT_GT(person.gap(), p.start_gap + 2.5);
}

TEST(GuidedPersonTest, ThePauseSlowAndStepAsideEventsRunAsScripted) {
  GuidedPerson p;
  p.speed = 0.9;
  p.events = {{std::nullopt, 2.0, PersonEventType::kPause, 3.0, 0.0, 0.0},
              {std::nullopt, 6.0, PersonEventType::kSlow, 4.0, 0.5, 0.0},
              {20.0, std::nullopt, PersonEventType::kStepAside, 4.0, 0.0, 1.2}};
  GuidedPersonModel person(p, Follower{}, Pose2{}, robot::kPioneerFootprint.rear);
  Pose2 robot;
  double time = 0.0;
  bool paused = false, slowed = false, aside = false, returned = false;
  double slow_from = -1.0;
  double max_aside = 0.0;
  // A robot that keeps 0.8 m/s whatever happens (so the person is never held back by it).
  while (time < 40.0) {
    Drive(person, robot, time, 0.8, 0.1);
    if (person.activity() == PersonActivity::kPaused) {
      paused = true;
      EXPECT_LE(person.speed(), 0.9);
    }
    if (person.current_event() == std::size_t{1}) {
      if (slow_from < 0.0) slow_from = time;
      // Down to the slow stretch's pace within a second (a walker's deceleration).
      if (time - slow_from > 1.0) {
        EXPECT_NEAR(person.speed(), 0.5, 1e-9);
      }
      slowed = true;
    }
    if (person.activity() == PersonActivity::kAside) aside = true;
    if (aside && person.activity() == PersonActivity::kWalking) returned = true;
    max_aside = std::max(max_aside, person.position().y());
  }
  EXPECT_TRUE(paused);
  EXPECT_TRUE(slowed);
  EXPECT_TRUE(aside);
  EXPECT_TRUE(returned);
  EXPECT_NEAR(max_aside, 1.2, 1e-6);  // to the left of the track, out of the rear lane
  EXPECT_NEAR(person.position().y(), 0.0, 1e-6);
}

TEST(GuidedPersonTest, TwoShanksAtThePersonSwingingWithTheGaitTheNearerOneIsWhatSonarSees) {
  GuidedPerson p;
  const Follower gait;
  GuidedPersonModel person(p, gait, Pose2{}, robot::kPioneerFootprint.rear);
  Pose2 robot;
  double time = 0.0;
  double spread_max = 0.0, ahead_max = 0.0;
  for (int k = 0; k < 300; ++k) {
    Drive(person, robot, time, 0.8, 0.05);
    const std::vector<VerticalCylinder> legs = person.Legs();
    ASSERT_EQ(legs.size(), 2u);
    const Eigen::Vector2d mid = 0.5 * (legs[0].centre + legs[1].centre).cast<double>();
    EXPECT_NEAR((mid - person.position()).norm(), 0.0, 1e-4);
    spread_max = std::max(spread_max, double{std::abs(legs[0].centre.x() - legs[1].centre.x())});
    EXPECT_NEAR(legs[0].radius, 0.5 * gait.shank_diameter, 1e-6);
    // The nearer shank is never behind the body centre, and at most half a step (plus the
    // shank's radius, the surface the echo comes from) ahead of it. (gap() runs along the
    // robot's recorded track, a point every 2 cm, so it may lag the robot by that much.)
    const double ahead = person.gap() - person.LegGap(robot);
    constexpr double kTrackLag = 0.02;
    EXPECT_GE(ahead, 0.5 * gait.shank_diameter - kTrackLag);
    EXPECT_LE(ahead, 0.5 * gait.step_length + 0.5 * gait.shank_diameter + kTrackLag);
    ahead_max = std::max(ahead_max, ahead);
  }
  EXPECT_NEAR(spread_max, gait.step_length, 0.02);  // ± half a step each
  EXPECT_GT(ahead_max, 0.25 * gait.step_length);    // the swing shows in the nearer shank
  // Turned about, the robot has the person in front of it: the gap along its axis is negative.
  Pose2 facing = robot;
  facing.yaw = 3.14159265358979;
  EXPECT_LT(person.LegGap(facing), 0.0);
}

TEST(GuidedPersonTest, StandsAtTheStartUntilTheRobotSetsOff) {
  GuidedPerson p;
  GuidedPersonModel person(p, Follower{}, Pose2{}, robot::kPioneerFootprint.rear);
  Pose2 robot;
  double time = 0.0;
  Drive(person, robot, time, 0.0, 2.0);  // the robot waits for its person
  EXPECT_EQ(person.speed(), 0.0);
  EXPECT_NEAR(person.gap(), p.start_gap, 1e-9);
  Drive(person, robot, time, 0.5, 2.0);  // it goes: so do they
  EXPECT_GT(person.speed(), 0.3);
  EXPECT_GT(person.walked(), 0.3);
}

TEST(PedestrianTest, StandsForItsWaitThenWalksThePathAtItsSpeedAndStaysAtTheEnd) {
  Pedestrian pedestrian;
  pedestrian.path = {{10.0, 0.0}, {10.0, 2.0}, {12.0, 2.0}};
  pedestrian.speed = 1.0;
  pedestrian.wait = 5.0;
  EXPECT_EQ(PedestrianAt(pedestrian, 0.0).position, Eigen::Vector2d(10.0, 0.0));
  EXPECT_EQ(PedestrianAt(pedestrian, 4.9).position, Eigen::Vector2d(10.0, 0.0));
  EXPECT_NEAR(PedestrianAt(pedestrian, 4.9).heading, M_PI / 2, 1e-12);  // facing the path
  EXPECT_TRUE(PedestrianAt(pedestrian, 6.5).position.isApprox(Eigen::Vector2d(10.0, 1.5)));
  const PedestrianState turned = PedestrianAt(pedestrian, 8.0);
  EXPECT_TRUE(turned.position.isApprox(Eigen::Vector2d(11.0, 2.0)));
  EXPECT_NEAR(turned.heading, 0.0, 1e-12);
  EXPECT_NEAR(turned.walked, 3.0, 1e-12);
  EXPECT_TRUE(PedestrianAt(pedestrian, 60.0).position.isApprox(Eigen::Vector2d(12.0, 2.0)));
  // Two shanks and the body above them, to the pedestrian's height.
  const std::vector<VerticalCylinder> solids =
      PedestrianSolids(pedestrian, Follower{}, PedestrianAt(pedestrian, 0.0));
  ASSERT_EQ(solids.size(), 3u);
  EXPECT_FLOAT_EQ(solids[2].z_max, static_cast<float>(pedestrian.height));
  EXPECT_FLOAT_EQ(solids[2].z_min, solids[0].z_max);
  EXPECT_FLOAT_EQ(solids[2].radius, static_cast<float>(pedestrian.body_radius));
}

TEST(PresenceTest, TriggersByTimeOrDistanceOnlyInTheirPhaseAndGoAfterTheirDuration) {
  Presence always;
  EXPECT_EQ(AppearanceTime(always, 3.0, 0.0, false), 0.0);
  Presence guide;
  guide.guide_only = true;
  EXPECT_FALSE(AppearanceTime(guide, 3.0, 0.0, false).has_value());  // taught without it
  EXPECT_EQ(AppearanceTime(guide, 3.0, 0.0, true), 0.0);
  Presence timed;
  timed.from_time = 4.0;
  EXPECT_FALSE(AppearanceTime(timed, 3.9, 100.0, true).has_value());
  EXPECT_EQ(AppearanceTime(timed, 9.0, 0.0, true), 4.0);
  Presence near;
  near.from_distance = 20.0;
  near.duration = 12.0;
  EXPECT_FALSE(AppearanceTime(near, 30.0, 19.9, true).has_value());
  EXPECT_EQ(AppearanceTime(near, 30.0, 20.0, true), 30.0);
  EXPECT_FALSE(PresentFor(near, std::nullopt, 31.0).has_value());
  EXPECT_FALSE(PresentFor(near, 30.0, 29.0).has_value());
  EXPECT_EQ(PresentFor(near, 30.0, 41.0), 11.0);
  EXPECT_FALSE(PresentFor(near, 30.0, 42.0).has_value());  // cleared
}

}  // namespace
}  // namespace omniguide::sim
