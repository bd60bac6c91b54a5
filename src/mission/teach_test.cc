#include "omniguide/mission/teach.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include "omniguide/core/text_io.h"
#include "omniguide/nav/path_map.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "testing/perception_rig.h"

namespace omniguide::mission {
namespace {

// A camera that loses frames or a drive whose odometry turns NaN, from a given time on.
class FlakyCamera : public robot::OmniCamera {
 public:
  FlakyCamera(robot::OmniCamera& inner, const robot::Clock& clock, double from, double to)
      : inner_(inner), clock_(clock), from_(from), to_(to) {}
  Expected<robot::OmniFrame> Capture() override {
    const double t = clock_.Now();
    if (t >= from_ && t < to_) return Error::Runtime("camera timed out");
    return inner_.Capture();
  }
  void RequestPixels(std::shared_ptr<const cv::Mat> mask) override {
    inner_.RequestPixels(std::move(mask));
  }
  double exposure() const override { return inner_.exposure(); }
  Status SetExposure(double e) override { return inner_.SetExposure(e); }
  std::pair<double, double> exposure_range() const override { return inner_.exposure_range(); }

 private:
  robot::OmniCamera& inner_;
  const robot::Clock& clock_;
  double from_, to_;
};

class FlakyDrive : public robot::DriveBase {
 public:
  FlakyDrive(robot::DriveBase& inner, const robot::Clock& clock, double from, double to)
      : inner_(inner), clock_(clock), from_(from), to_(to) {}
  Status Command(const robot::VelocityCommand& c) override {
    last_ = c;
    if (clock_.Now() >= from_ && clock_.Now() < to_) commands_in_fault_.push_back(c);
    return inner_.Command(c);
  }
  robot::Odometry ReadOdometry() const override {
    robot::Odometry o = inner_.ReadOdometry();
    if (clock_.Now() >= from_ && clock_.Now() < to_) o.pose.x = std::nan("");
    return o;
  }
  const robot::DriveLimits& limits() const override { return inner_.limits(); }
  std::vector<robot::VelocityCommand> commands_in_fault_;

 private:
  robot::DriveBase& inner_;
  const robot::Clock& clock_;
  double from_, to_;
  robot::VelocityCommand last_;
};

struct TeachRun {
  TeachResult result;
  std::vector<double> lateral_errors;  // |true curb distance − set| while following
  double node_error_max = 0.0;
  std::vector<std::string> stop_reasons;
};

// Teaches straight_short on a half-resolution sensor (the mission does not care; it keeps
// the test fast, also under the sanitizers).
TeachRun Teach(double camera_fault_from = -1, double camera_fault_to = -1,
               double odo_fault_from = -1, double odo_fault_to = -1,
               const std::function<void(const CycleRecord&, const Pose2&)>& watch = {},
               double heading_walk = -1) {
  testing::PerceptionRig rig("straight_short", 2);
  sim::World world = rig.world();
  if (heading_walk >= 0.0) world.noise.odometry_heading = heading_walk;
  std::unique_ptr<sim::Simulator> sim = *sim::Simulator::Create(world, rig.camera());
  FlakyCamera camera(sim->camera(), sim->clock(), camera_fault_from, camera_fault_to);
  FlakyDrive drive(sim->drive(), sim->clock(), odo_fault_from, odo_fault_to);
  TeachOptions options;
  options.max_time = 80.0;
  TeachMission mission(camera, drive, sim->clock(), rig.camera(), testing::ThesisOdometerModel(),
                       options);
  TeachRun run;
  std::vector<std::pair<double, Eigen::Vector2d>> truth;
  const auto observe = [&](const CycleRecord& r) {
    const Pose2& pose = sim->true_pose();
    truth.emplace_back(r.odometry.distance, pose.translation());
    const double curb_distance = pose.y - (-1.0);  // straight_short's curb edge: y = −1
    if (r.mode == TeachMode::kGuideLine && r.follower == nav::FollowerState::kFollowing &&
        pose.x > 3.0) {
      run.lateral_errors.push_back(std::abs(curb_distance - options.follower.set_distance));
    }
    if (!r.stop_reason.empty()) run.stop_reasons.push_back(r.stop_reason);
    if (watch) watch(r, pose);
  };
  const auto advance = [&](double dt) {
    for (int k = 0; k < static_cast<int>(std::lround(dt / 0.01)); ++k) sim->Step();
  };
  Expected<TeachResult> result = mission.Run(world.route.start_curb_distance, advance, observe);
  EXPECT_TRUE(result) << result.error().message;
  if (!result) return run;
  run.result = *result;
  for (const nav::PathNode& n : run.result.map.nodes) {
    for (const auto& [distance, position] : truth) {
      if (std::abs(distance - n.travelled) < 1e-9) {
        run.node_error_max = std::max(run.node_error_max, (n.position - position).norm());
      }
    }
  }
  return run;
}

TEST(TeachMissionTest, TeachesStraightShortToTheEnd) {
  if (testing::SanitizerScaleDown() > 1) {
    // The accuracy figures need the half-resolution sensor; under the sanitizers the rig's
    // sensor is smaller still. The fault test below runs the same mission code there.
    GTEST_SKIP() << "accuracy is checked in the release build";
  }
  const TeachRun run = Teach();
  const TeachResult& r = run.result;
  ASSERT_TRUE(r.completed) << r.reason;
  EXPECT_GT(r.distance, 14.0);
  ASSERT_GE(r.map.nodes.size(), 20u);
  EXPECT_EQ(r.map.nodes.front().type, nav::NodeType::kStart);
  EXPECT_EQ(r.map.nodes.back().type, nav::NodeType::kEnd);
  EXPECT_LT(r.map.planned.size(), r.map.nodes.size());
  EXPECT_EQ(r.map.planned.front().type, nav::NodeType::kStart);
  EXPECT_EQ(r.map.planned.back().type, nav::NodeType::kEnd);
  const double p95 = testing::Percentile(run.lateral_errors, 0.95);
  std::printf(
      "straight_short: %.1f m, %zu nodes -> %zu planned, lateral p95 %.3f m, node error "
      "max %.3f m\n",
      r.distance, r.map.nodes.size(), r.map.planned.size(), p95, run.node_error_max);
  EXPECT_LT(p95, 0.05);
  EXPECT_LT(run.node_error_max, 0.10);
  // One straight curb: one anchor line, placed at the start and kept to the end.
  EXPECT_EQ(r.curb_lines, 1);
  EXPECT_GT(r.anchor_readings_used, 100);
  EXPECT_NE(std::find_if(r.log.begin(), r.log.end(),
                         [](const std::string& l) {
                           return l.find("curb line 1 placed") != std::string::npos;
                         }),
            r.log.end());
  // The map is a valid map.json.
  std::string error;
  EXPECT_TRUE(r.map.IsValid(&error)) << error;
}

TEST(TeachMissionTest, TheCurbAnchorKeepsThePathOnTheCurbWhenTheOdometerWalks) {
  if (testing::SanitizerScaleDown() > 1) GTEST_SKIP() << "accuracy is checked in the release build";
  // An odometer whose heading walks 4× the reference's: the odometer model alone lets the
  // recorded path wander off sideways; anchored on the guide line it stays beside the curb.
  double worst_anchored = 0.0, worst_model_only = 0.0;
  int anchored_cycles = 0;
  const TeachRun run = Teach(
      -1, -1, -1, -1,
      [&](const CycleRecord& r, const Pose2& truth) {
        worst_anchored = std::max(worst_anchored, std::abs(r.corrected.y - truth.y));
        worst_model_only = std::max(worst_model_only, std::abs(r.model_only.y - truth.y));
        anchored_cycles += r.anchored ? 1 : 0;
      },
      4.0 * 0.0075);
  ASSERT_TRUE(run.result.completed) << run.result.reason;
  std::printf("cross-track error max: anchored %.3f m, odometer model alone %.3f m\n",
              worst_anchored, worst_model_only);
  EXPECT_GT(anchored_cycles, 100);
  // What is left is the first line's direction error (its readings' odometer walked too).
  EXPECT_LT(worst_anchored, 0.08);
  EXPECT_LT(worst_anchored, 0.4 * worst_model_only);
}

TEST(TeachMissionTest, MissingFramesAndNanOdometryStopSafelyAndSayWhy) {
  // Frames lost for 1 s and odometry NaN for 1 s: every command in those windows is a stop,
  // the log says why, and the lesson still completes afterwards.
  const TeachRun run = Teach(8.0, 9.0, 12.0, 13.0);
  ASSERT_TRUE(run.result.completed) << run.result.reason;
  bool saw_frame = false, saw_odometry = false;
  for (const std::string& reason : run.stop_reasons) {
    saw_frame = saw_frame || reason == "no camera frame";
    saw_odometry = saw_odometry || reason.find("odometry") != std::string::npos;
  }
  EXPECT_TRUE(saw_frame);
  EXPECT_TRUE(saw_odometry);
  bool logged = false;
  for (const std::string& line : run.result.log)
    logged = logged || line.find("safety stop") != std::string::npos;
  EXPECT_TRUE(logged);
}

TEST(TeachMissionTest, InterruptedMapWriteKeepsThePreviousFile) {
  nav::PathMap map;
  map.nodes.resize(2);
  map.nodes[0].type = nav::NodeType::kStart;
  map.nodes[1].type = nav::NodeType::kEnd;
  map.nodes[1].travelled = 1.0;
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "teach_map";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "map.json";
  ASSERT_TRUE(nav::SaveMap(map, path));
  const std::string before = *ReadFile(path);
  // The disk fills up mid-write: a file-size limit below the map's size makes write(2) fail
  // part way (EFBIG, as a full disk gives ENOSPC), in this process only and undone after.
  rlimit limit{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &limit), 0);
  const rlimit saved = limit;
  limit.rlim_cur = 64;
  const auto previous_handler = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
  map.nodes[1].travelled = 2.0;
  const Status saved_map = nav::SaveMap(map, path);
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, previous_handler);
  ASSERT_FALSE(saved_map);
  EXPECT_NE(saved_map.error().message.find("write failed"), std::string::npos)
      << saved_map.error().message;
  EXPECT_EQ(*ReadFile(path), before);
  // Nothing is left beside it.
  int entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) entries += entry.exists();
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace omniguide::mission
