#include "omniguide/mission/guide.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "omniguide/core/units.h"
#include "omniguide/sim/clearance.h"
#include "omniguide/sim/simulator.h"
#include "testing/perception_rig.h"

namespace omniguide::mission {
namespace {

// straight_short's route as a perfect teach run would have planned it: the robot's start line
// y = 0 (the curb's edge is at y = −1), a node every 3 m with d_node2line 1 m, the end at 16 m.
nav::PathMap StraightShortMap() {
  nav::PathMap map;
  for (double x = 0.0; x <= 16.0 + 1e-9; x += 3.2) {
    nav::PathNode n;
    n.type = x == 0.0 ? nav::NodeType::kStart
                      : (x >= 16.0 - 1e-9 ? nav::NodeType::kEnd : nav::NodeType::kInserted);
    n.position = {x, 0.0};
    n.guide_distance = 1.0;
    n.travelled = x;
    map.planned.push_back(n);
  }
  map.nodes = map.planned;
  map.nodes.front().type = nav::NodeType::kStart;
  return map;
}

// corner.yaml taught 1 m from the curb: east along y = 0 to the turning node at x = 14.25
// (the south stretch's curb is x = 13.25), then south to the end (a hand-made map with the
// teach phase's node types and guide distances).
nav::PathMap CornerMap() {
  nav::PathMap map;
  const auto add = [&](nav::NodeType type, double x, double y, double heading, double travelled) {
    nav::PathNode n;
    n.type = type;
    n.position = {x, y};
    n.heading = heading;
    n.guide_distance = 1.0;
    n.travelled = travelled;
    map.planned.push_back(n);
  };
  add(nav::NodeType::kStart, 0.0, 0.0, 0.0, 0.0);
  for (double x = 3.2; x < 10.0; x += 3.2) add(nav::NodeType::kInserted, x, 0.0, 0.0, x);
  add(nav::NodeType::kTurning, 14.25, 0.0, -kPi / 2.0, 14.25);
  for (double y = -3.5; y > -9.9; y -= 3.5) {
    add(nav::NodeType::kInserted, 14.25, y, -kPi / 2.0, 14.25 - y);
  }
  add(nav::NodeType::kEnd, 14.25, -10.0, -kPi / 2.0, 24.25);
  map.nodes = map.planned;
  return map;
}

struct GuideRun {
  GuideResult result;
  std::vector<std::pair<double, double>> lateral;  // (m driven, |true y|) on the curb
  std::vector<std::string> stops;
  double end_x = 0.0, end_y = 0.0;
  double min_gap = 1e9;
  /// m from the robot's front edge to the nearest pedestrian solid in front of its footprint,
  /// every 10 ms (∞: none): any solid, and the legs (what stands at the robot's height; the
  /// body cylinder starts 0.85 m up, above the robot and its camera); and to the first
  /// pedestrian's leg when a leg first overlapped the footprint's width (the step in front).
  double min_front_clearance = 1e9, min_front_leg_clearance = 1e9;
  /// m between the robot's footprint and the nearest obstacle box, and from the guided
  /// person's body (0.25 m half-width) to it, every 10 ms (obstacle runs).
  double min_obstacle_clearance = 1e9, min_person_obstacle_clearance = 1e9;
  std::vector<Pose2> truth;  ///< the robot every 10 ms
  std::optional<double> clearance_when_stepped_in;
  std::vector<GuidanceEvent> cycle_events;  ///< every cycle record's events, in order
};

// The event stream is the one record of what the mission did: the records carry it cycle by
// cycle, the log is its text and the summary's counts are its kinds.
void ExpectOneEventStream(const GuideRun& run) {
  const std::vector<GuidanceEvent>& all = run.result.events;
  ASSERT_LE(run.cycle_events.size(), all.size());
  for (std::size_t i = 0; i < run.cycle_events.size(); ++i) {
    EXPECT_EQ(run.cycle_events[i].kind, all[i].kind) << i;
    EXPECT_EQ(run.cycle_events[i].text, all[i].text) << i;
  }
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_LE(all[i - 1].time, all[i].time) << i;
  EXPECT_EQ(run.result.log, LogLines(all));
  EXPECT_EQ(run.result.safety_stops, CountEvents(all, GuidanceEventKind::kSafetyStop));
  EXPECT_EQ(run.result.obstacle_stops, CountEvents(all, GuidanceEventKind::kObstacleStop));
  EXPECT_EQ(run.result.person_lost_events, CountEvents(all, GuidanceEventKind::kPersonLost));
  EXPECT_EQ(run.result.obstacles_avoided, CountEvents(all, GuidanceEventKind::kObstaclePassed));
  EXPECT_EQ(run.result.blocked_waits, CountEvents(all, GuidanceEventKind::kBlocked));
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.front().kind, GuidanceEventKind::kCalibrated);
  if (run.result.completed) {
    EXPECT_EQ(all.back().kind, GuidanceEventKind::kArrived);
    EXPECT_EQ(run.cycle_events.size(), all.size()) << "the arrival reaches the last record";
  }
}

// m from the robot's front edge to a vertical cylinder's surface when the cylinder overlaps the
// footprint's width (the robot heading along its pose), else ∞.
double FrontClearance(const Pose2& robot, const sim::VerticalCylinder& solid) {
  const Eigen::Vector2d local = robot.inverse() * solid.centre.cast<double>();
  if (local.x() <= 0.0 ||
      std::abs(local.y()) > robot::kPioneerFootprint.half_width + solid.radius) {
    return 1e9;
  }
  return local.x() - solid.radius - robot::kPioneerFootprint.front;
}

// An obstacle that appears only in the guide phase (the route was taught without it).
sim::Obstacle GuideTimeObstacle(sim::ObstacleType type, const Eigen::Vector3d& size,
                                const Eigen::Vector2d& position, const sim::Colour& colour) {
  sim::Obstacle o;
  o.type = type;
  o.size = size;
  o.position = position;
  o.colour = colour;
  o.presence.guide_only = true;
  return o;
}

// The largest |y| (m off the taught line y = 0) of the true track between from_x and to_x.
double WorstOffLine(const std::vector<Pose2>& truth, double from_x, double to_x) {
  double worst = 0.0;
  for (const Pose2& p : truth) {
    if (p.x >= from_x && p.x <= to_x) worst = std::max(worst, std::abs(p.y));
  }
  return worst;
}

// Guides the simulated person along straight_short on the half-resolution sensor (the mission
// does not care; it keeps the test fast, also under the sanitizers).
GuideRun Guide(const sim::Faults& faults = {}, const Pose2& start = {},
               const std::vector<sim::Pedestrian>& pedestrians = {}, std::uint64_t seed = 7,
               const std::vector<sim::Obstacle>& obstacles = {},
               const std::string& world_name = "straight_short",
               const nav::PathMap& map = StraightShortMap()) {
  testing::PerceptionRig rig(world_name, 2);
  sim::World world = rig.world();
  world.faults = faults;
  world.pedestrians = pedestrians;
  world.obstacles = obstacles;
  sim::SimulatorOptions sim_options;
  sim_options.guided_person = true;
  sim_options.sonar.front_polling = robot::GuideFrontPolling();
  sim_options.start_pose = start;
  std::unique_ptr<sim::Simulator> sim =
      *sim::Simulator::Create(world, rig.camera(), sim_options, seed);
  GuideOptions options;
  options.timing.max_time = 120.0;
  options.safety.max_sonar_age = 1.0;
  GuideMission mission(sim->camera(), sim->drive(), sim->sonar(), sim->clock(), rig.camera(),
                       testing::ThesisOdometerModel(), map, options);
  GuideRun run;
  const auto observe = [&](const GuideCycle& r) {
    const Pose2& pose = sim->true_pose();
    if (r.mode == GuideMode::kCurb) run.lateral.emplace_back(pose.x - start.x, std::abs(pose.y));
    if (!r.stop_reason.empty()) run.stops.push_back(r.stop_reason);
    run.min_gap = std::min(run.min_gap, sim->guided_person()->gap());
    run.cycle_events.insert(run.cycle_events.end(), r.events.begin(), r.events.end());
  };
  const auto advance = [&](double dt) {
    for (int k = 0; k < static_cast<int>(std::lround(dt / 0.01)); ++k) {
      sim->Step();
      run.truth.push_back(sim->true_pose());
      for (const sim::Obstacle& o : obstacles) {
        // The robot passes under an overhang; the person (0.25 m) does not.
        if (o.type != sim::ObstacleType::kBox && o.type != sim::ObstacleType::kOverhang) continue;
        if (o.type == sim::ObstacleType::kBox) {
          run.min_obstacle_clearance =
              std::min(run.min_obstacle_clearance,
                       sim::FootprintClearance(sim::RobotFootprint(sim->true_pose()), o));
        }
        run.min_person_obstacle_clearance =
            std::min(run.min_person_obstacle_clearance,
                     sim::DiscClearance(sim->guided_person()->position(), 0.25, o));
      }
      if (pedestrians.empty()) continue;
      const sim::DynamicState now = sim->DynamicAt(sim->true_pose(), sim->time(), 0.0, true);
      for (std::size_t i = 0; i < now.pedestrians.size(); ++i) {
        const double clearance = FrontClearance(sim->true_pose(), now.pedestrians[i]);
        run.min_front_clearance = std::min(run.min_front_clearance, clearance);
        if (now.pedestrians[i].z_min == 0.0f) {
          run.min_front_leg_clearance = std::min(run.min_front_leg_clearance, clearance);
        }
        // Stepped in: a leg (on the ground) now overlaps the footprint's width.
        if (now.pedestrian_of[i] == 0 && now.pedestrians[i].z_min == 0.0f && clearance < 1e9 &&
            !run.clearance_when_stepped_in) {
          run.clearance_when_stepped_in = clearance;
        }
      }
    }
  };
  Expected<GuideResult> result = mission.Run(advance, observe);
  EXPECT_TRUE(result) << result.error().message;
  if (result) run.result = *result;
  run.end_x = sim->true_pose().x;
  run.end_y = sim->true_pose().y;
  return run;
}

TEST(GuideMissionTest, GuidesThePersonAlongTheTaughtLineAndStopsAtTheEnd) {
  if (testing::SanitizerScaleDown() > 1) {
    GTEST_SKIP() << "accuracy is checked in the release build; the fault test runs there";
  }
  const GuideRun run = Guide();
  ASSERT_TRUE(run.result.completed) << run.result.reason;
  ExpectOneEventStream(run);
  double sum = 0.0;
  std::vector<double> errors;
  for (const auto& [x, e] : run.lateral) {
    if (x < 3.0) continue;  // settling in from the start
    sum += e * e;
    errors.push_back(e);
  }
  ASSERT_GT(errors.size(), 20u);
  const double rms = std::sqrt(sum / errors.size());
  std::printf("straight_short guide: %.1f m in %.0f s, lateral RMS %.3f m, end (%.2f, %.2f)\n",
              run.result.distance, run.result.sim_time, rms, run.end_x, run.end_y);
  EXPECT_LT(rms, 0.03);
  EXPECT_LT(testing::Percentile(errors, 0.95), 0.05);
  EXPECT_NEAR(run.end_x, 16.0, 0.2);                               // arrival at the end node
  EXPECT_GE(run.min_gap, sim::GuidedPerson{}.comfort_gap - 1e-6);  // never walked into
  EXPECT_EQ(run.result.person_lost_events, 0);
  EXPECT_TRUE(run.stops.empty());
}

TEST(GuideMissionTest, FaultsStopTheRobotWithTheirReasonAndTheRunGoesOn) {
  sim::Faults faults;
  faults.frames_lost = {{6.0, 7.0}};
  faults.odometry_nan = {{10.0, 11.0}};
  faults.sonar_silent = {{14.0, 16.0}};
  faults.frames_frozen = {{3.0, 4.0}};  // the driver repeats its last image
  const GuideRun run = Guide(faults);
  ASSERT_TRUE(run.result.completed) << run.result.reason;
  const auto stopped_for = [&](const std::string& what) {
    return std::any_of(run.stops.begin(), run.stops.end(),
                       [&](const std::string& s) { return s.find(what) != std::string::npos; });
  };
  EXPECT_TRUE(stopped_for("no camera frame"));
  EXPECT_TRUE(stopped_for("odometry reading is not finite"));
  EXPECT_TRUE(stopped_for("sonar is silent"));
  EXPECT_GE(run.result.safety_stops, 3);
  const auto logged = [&](const std::string& what) {
    return std::any_of(run.result.log.begin(), run.result.log.end(),
                       [&](const std::string& s) { return s.find(what) != std::string::npos; });
  };
  EXPECT_TRUE(logged("safety stop: sonar is silent"));
  EXPECT_TRUE(logged("going on"));
  EXPECT_TRUE(logged("camera frozen"));
}

TEST(GuideMissionTest, AStartOffTheTaughtPoseIsPulledBackWithinThreeMetres) {
  if (testing::SanitizerScaleDown() > 1) GTEST_SKIP() << "checked in the release build";
  for (const Pose2& start : {Pose2{0.0, 0.2, DegToRad(5.0)}, Pose2{0.0, -0.2, DegToRad(-5.0)}}) {
    const GuideRun run = Guide({}, start);
    ASSERT_TRUE(run.result.completed) << run.result.reason;
    for (const auto& [x, e] : run.lateral) {
      if (x >= 3.0) {
        EXPECT_LT(e, 0.05) << "start y " << start.y << ", x " << x;
      }
    }
  }
}

// Issue 11: a pedestrian steps briskly into the robot's path from beside it, a leg first in
// front of the footprint 0.8 m ahead of the front edge, stands there 4 s and goes; the robot
// must stop more than 0.35 m from them (from their legs: what is at the robot's height), on
// every seed.
TEST(GuideMissionTest, APedestrianSteppingInAheadIsStoppedForByTheFrontSonars) {
  if (testing::SanitizerScaleDown() > 1) GTEST_SKIP() << "checked in the release build";
  // From 0.9 m beside the robot's line at 1.3 m/s, while the robot cruises at ≈ the person's
  // 0.9 m/s. When a leg first overlaps the footprint's width, and where, comes from the
  // pedestrian's own gait; it appears when the robot is that much travel short of 0.8 m.
  constexpr double kAhead = 0.8, kFrom = 0.9, kSpeed = 1.3, kCruise = 0.9, kAt = 9.0;
  sim::Pedestrian pedestrian;
  pedestrian.path = {{kAt, kFrom}, {kAt, 0.0}};
  pedestrian.speed = kSpeed;
  pedestrian.presence.guide_only = true;
  double step_in_time = 0.0, leg_face_x = 0.0;
  for (double t = 0.0; leg_face_x == 0.0; t += 0.005) {
    for (const sim::VerticalCylinder& leg :
         sim::PedestrianSolids(pedestrian, sim::Follower{}, sim::PedestrianAt(pedestrian, t))) {
      if (leg.z_min == 0.0f &&
          std::abs(leg.centre.y()) <= robot::kPioneerFootprint.half_width + leg.radius) {
        step_in_time = t;
        leg_face_x = leg.centre.x() - leg.radius;
      }
    }
  }
  pedestrian.presence.from_distance =
      leg_face_x - robot::kPioneerFootprint.front - kAhead - kCruise * step_in_time;
  pedestrian.presence.duration = 4.0 + kFrom / kSpeed;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const GuideRun run = Guide({}, {}, {pedestrian}, seed);
    ASSERT_TRUE(run.result.completed) << "seed " << seed << ": " << run.result.reason;
    ASSERT_TRUE(run.clearance_when_stepped_in.has_value()) << seed;
    std::printf(
        "seed %d: stepped in %.2f m ahead; closest legs %.2f m (body, 0.85 m up: %.2f m); %d "
        "obstacle stop(s)\n",
        static_cast<int>(seed), *run.clearance_when_stepped_in, run.min_front_leg_clearance,
        run.min_front_clearance, run.result.obstacle_stops);
    EXPECT_NEAR(*run.clearance_when_stepped_in, kAhead, 0.1) << seed;  // the scenario is real
    EXPECT_GT(run.min_front_leg_clearance, 0.35) << seed;
    EXPECT_GE(run.result.obstacle_stops, 1) << seed;
    EXPECT_TRUE(std::any_of(run.result.log.begin(), run.result.log.end(), [](const std::string& l) {
      return l.find("obstacle stop: sonar") != std::string::npos;
    })) << seed;
    EXPECT_GE(run.min_gap, sim::GuidedPerson{}.comfort_gap - 1e-6) << seed;  // nor walked into
  }
}

// Issue 11: a box in mid-sidewalk that was not there when the route was taught is measured,
// stepped around on the shorter side and the route taken up again.
TEST(GuideMissionTest, ABoxInMidSidewalkIsSteppedAroundAndTheRouteTakenUpAgain) {
  if (testing::SanitizerScaleDown() > 1) GTEST_SKIP() << "checked in the release build";
  const sim::Obstacle box = GuideTimeObstacle(sim::ObstacleType::kBox, {0.5, 0.5, 0.8}, {9.0, 0.15},
                                              {0.75f, 0.31f, 0.16f});
  const GuideRun run = Guide({}, {}, {}, 7, {box});
  for (const std::string& line : run.result.log) std::printf("  %s\n", line.c_str());
  ASSERT_TRUE(run.result.completed) << run.result.reason;
  EXPECT_EQ(run.result.obstacles_avoided, 1);
  ExpectOneEventStream(run);
  // Seen, passed on one side, then back: in that order, the side named on both events.
  const std::vector<GuidanceEvent>& events = run.result.events;
  const auto at = [&](GuidanceEventKind kind) {
    return std::find_if(events.begin(), events.end(),
                        [&](const GuidanceEvent& e) { return e.kind == kind; });
  };
  const auto seen = at(GuidanceEventKind::kObstacleSeen),
             avoiding = at(GuidanceEventKind::kAvoiding),
             passed = at(GuidanceEventKind::kObstaclePassed);
  ASSERT_NE(passed, events.end());
  EXPECT_LT(seen, avoiding);
  EXPECT_LT(avoiding, passed);
  // Planned around once it came within the avoidance distance, and not on top of it.
  EXPECT_GT(avoiding->distance, 0.0);
  EXPECT_LE(avoiding->distance, GuidePassingOptions{}.avoid_distance);
  EXPECT_FALSE(avoiding->side.empty());
  EXPECT_EQ(avoiding->side, passed->side);
  EXPECT_GT(run.min_obstacle_clearance, 0.05);
  EXPECT_GT(run.min_person_obstacle_clearance, 0.15);
  // Back on the taught line (y = 0) within 5 cm no more than 4 m past the box's far side.
  const double worst_after = WorstOffLine(run.truth, box.position.x() + 0.25 + 4.0, 15.5);
  double widest = 0.0;
  for (const Pose2& p : run.truth) widest = std::max(widest, std::abs(p.y));
  std::printf("box: robot clearance %.2f m, person %.2f m, widest %.2f m, |y| after 4 m %.3f m\n",
              run.min_obstacle_clearance, run.min_person_obstacle_clearance, widest, worst_after);
  EXPECT_LT(worst_after, 0.05);
}

// A sign board 1.6 m up across the taught line: the robot would fit
// under it, its person would not. Never in two-mirror stereo; motion stereo on Mirror 1 sees it
// from ≈ 5–10 m and the robot steps around it as around a box.
TEST(GuideMissionTest, ASignAtThePersonsHeadIsSteppedAroundThoughTheRobotFitsUnderIt) {
  if (testing::SanitizerScaleDown() > 1) GTEST_SKIP() << "checked in the release build";
  sim::Obstacle sign = GuideTimeObstacle(sim::ObstacleType::kOverhang, {0.1, 1.2, 0.6},
                                         {10.05, 0.0}, {0.63f, 0.35f, 0.12f});
  sign.bottom = 1.6;
  const GuideRun run = Guide({}, {}, {}, 7, {sign});
  for (const std::string& line : run.result.log) std::printf("  %s\n", line.c_str());
  ASSERT_TRUE(run.result.completed) << run.result.reason;
  EXPECT_EQ(run.result.obstacles_avoided, 1);
  EXPECT_GT(run.min_person_obstacle_clearance, 0.15);
  const double worst_after = WorstOffLine(run.truth, sign.position.x() + 0.05 + 4.0, 18.5);
  std::printf("sign: person clearance %.2f m, |y| 4 m after %.3f m\n",
              run.min_person_obstacle_clearance, worst_after);
  EXPECT_LT(worst_after, 0.05);
}

// ERRATA 20 in the closed loop: a box 1.6 m before the turning node, so that Eq. 6.4's N_VD
// (2·D₀ + DEPTH on) falls past the turn: the robot aims for the node after the turn instead,
// rounds the corner on the sidewalk and goes on along the second stretch.
TEST(GuideMissionTest, ABoxJustBeforeATurnIsPassedOnToTheNodeAfterTheTurn) {
  if (testing::SanitizerScaleDown() > 1) GTEST_SKIP() << "checked in the release build";
  const sim::Obstacle box = GuideTimeObstacle(sim::ObstacleType::kBox, {0.5, 0.5, 0.7},
                                              {12.65, 0.05}, {0.55f, 0.16f, 0.59f});
  const GuideRun run = Guide({}, {}, {}, 7, {box}, "corner", CornerMap());
  for (const std::string& line : run.result.log) std::printf("  %s\n", line.c_str());
  ASSERT_TRUE(run.result.completed) << run.result.reason;
  EXPECT_EQ(run.result.obstacles_avoided, 1);
  ASSERT_EQ(run.result.avoidances.size(), 1u);
  EXPECT_TRUE(run.result.avoidances[0].aims_past_turn);
  EXPECT_GT(run.min_obstacle_clearance, 0.05);
  EXPECT_GT(run.min_person_obstacle_clearance, 0.15);
  // On the sidewalk throughout: the east stretch's curb is y = -1.0, the south stretch's
  // x = 13.25 (the robot's half-width 0.21 m inside them).
  double worst = 1e9;
  for (const Pose2& p : run.truth) {
    const double clear = p.x < 13.25 ? p.y + 1.0 : (p.y > -1.0 ? 1e9 : p.x - 13.25);
    worst = std::min(worst, clear);
  }
  std::printf("corner box: robot %.2f m, person %.2f m, axle to curb min %.2f m\n",
              run.min_obstacle_clearance, run.min_person_obstacle_clearance, worst);
  EXPECT_GT(worst, robot::kPioneerFootprint.half_width);
}

// Road works across the whole sidewalk that never clear: the robot stops before them, waits
// blocked_timeout and gives up with the reason ("stops with the reason").
TEST(GuideMissionTest, ASidewalkBlockedForGoodIsWaitedAtThenGivenUpWithTheReason) {
  if (testing::SanitizerScaleDown() > 1) GTEST_SKIP() << "checked in the release build";
  const sim::Obstacle works =
      GuideTimeObstacle(sim::ObstacleType::kBox, {0.4, 3.4, 1.0}, {9.0, 0.5}, {0.12f, 0.47f, 0.9f});
  const GuideRun run = Guide({}, {}, {}, 7, {works});
  for (const std::string& line : run.result.log) std::printf("  %s\n", line.c_str());
  EXPECT_FALSE(run.result.completed);
  EXPECT_NE(run.result.reason.find("sidewalk blocked for 60 s, gave up"), std::string::npos)
      << run.result.reason;
  EXPECT_EQ(run.result.blocked_waits, 1);
  EXPECT_EQ(run.result.obstacles_avoided, 0);
  EXPECT_GT(run.min_obstacle_clearance, 0.3);
  ExpectOneEventStream(run);
  ASSERT_FALSE(run.result.events.empty());
  EXPECT_EQ(run.result.events.back().kind, GuidanceEventKind::kGaveUp);
  EXPECT_EQ(run.result.events.back().reason, run.result.reason);
}

TEST(GuideMissionTest, AMapWithoutPlannedNodesIsRefused) {
  testing::PerceptionRig rig("straight_short", 2);
  sim::SimulatorOptions sim_options;
  sim_options.guided_person = true;
  sim_options.sonar.front_polling = robot::GuideFrontPolling();
  std::unique_ptr<sim::Simulator> sim =
      *sim::Simulator::Create(rig.world(), rig.camera(), sim_options);
  nav::PathMap map = StraightShortMap();
  map.planned.clear();
  GuideMission mission(sim->camera(), sim->drive(), sim->sonar(), sim->clock(), rig.camera(),
                       testing::ThesisOdometerModel(), map, GuideOptions{});
  const Expected<GuideResult> result = mission.Run([&](double) { sim->Step(); });
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("no planned nodes"), std::string::npos);
}

}  // namespace
}  // namespace omniguide::mission
