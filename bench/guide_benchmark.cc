// The guide cycle's cost per cycle (1600×1200 campus frame, single thread), against a frame
// copy in the same process (this machine's speed drifts: report ratios):
// - BM_GuideDecision: what the guide phase adds to perception each cycle — speed sync on a
//   rear-sonar scan (Alg. 6.1, Kalman filter), dead reckoning with the odometer model, the
//   route tracker's projection test (Alg. 6.2), curb-following steering and the anchor update;
// - BM_GuideCycle: the guide line and exposure (TeachPerception) plus the decision, as
//   GuideMission runs them.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <opencv2/core/utility.hpp>

#include "omniguide/calib/odometer_model.h"
#include "omniguide/mission/dead_reckoning.h"
#include "omniguide/mission/perception_step.h"
#include "omniguide/nav/route_tracker.h"
#include "omniguide/nav/speed_sync.h"
#include "omniguide/nav/teach_control.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/vision/perception.h"

namespace {

using omniguide::Pose2;
namespace nav = omniguide::nav;

std::string Source(const std::string& relative) {
  return std::string(OMNIGUIDE_SOURCE_DIR) + "/" + relative;
}

struct Fixture {
  std::unique_ptr<omniguide::sim::Simulator> sim;
  std::unique_ptr<omniguide::vision::TeachPerception> perception;
  omniguide::calib::OdometerDriftModel odometer;
  std::vector<nav::PathNode> route;
  cv::Mat frame;
  omniguide::robot::SonarScan scan;
  Fixture() {
    const auto world = *omniguide::sim::LoadWorldYaml(Source("config/worlds/campus_loop.yaml"));
    const auto camera = *omniguide::optics::LoadCameraYaml(Source("config/thesis_camera.yaml"));
    sim = *omniguide::sim::Simulator::Create(world, camera);
    const cv::Mat start = sim->RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, {});
    perception = std::make_unique<omniguide::vision::TeachPerception>(
        *omniguide::vision::TeachPerception::Calibrate(start, sim->camera_model(),
                                                       world.route.start_curb_distance, {}));
    frame = sim->RenderAt(Pose2{6.0, 0.0, 0.08}, 0.0, {});
    scan = sim->SonarAt(Pose2{6.0, 0.0, 0.08}, 8.0);
    const auto samples =
        *omniguide::calib::ReadOdometerCsv(Source("data/thesis/odometer_table_4_1.csv"));
    odometer = omniguide::calib::CalibrateOdometer(samples, {})->model;
    for (int i = 0; i <= 30; ++i) {  // a 90 m straight curb stretch, a node every 3 m
      nav::PathNode n;
      n.type = i == 0 ? nav::NodeType::kStart
                      : (i == 30 ? nav::NodeType::kEnd : nav::NodeType::kInserted);
      n.position = {3.0 * i, 0.0};
      n.guide_distance = 1.0;
      n.travelled = 3.0 * i;
      route.push_back(n);
    }
  }
};

Fixture& Get() {
  static Fixture fixture;
  return fixture;
}

// The decision half of a cycle, on state carried from cycle to cycle.
struct Decision {
  nav::SpeedSync sync{nav::SpeedSyncOptions{}};
  nav::RouteTracker tracker;
  omniguide::mission::DeadReckoner reckoner;
  omniguide::robot::Odometry odometry;
  double time = 0.0;
  explicit Decision(const Fixture& f)
      : tracker(f.route, nav::RouteTrackerOptions{}),
        reckoner(f.odometer, 0.02, nav::CurbAnchorOptions{}, omniguide::CurbSide::kRight) {
    reckoner.anchor().AnchorTo(tracker.CurbLineOf(0), 0.1, 0.05);
  }
  double Run(const Fixture& f, const nav::GuideObservation& seen) {
    time += 0.2;
    odometry.stamp = time;
    odometry.pose.x = std::fmod(0.16 * time, 80.0);
    odometry.distance = odometry.pose.x;
    odometry.velocity.linear = 0.8;
    omniguide::robot::SonarScan scan = f.scan;
    for (double& stamp : scan.stamps) stamp = time;
    const nav::SpeedSyncState& s = sync.Update(scan, time, 0.2, 0.8);
    Pose2 estimate = reckoner.Correct(odometry);
    tracker.Advance(estimate);
    nav::CurbFollowerOptions follower_options;
    follower_options.set_distance = tracker.SetDistance(estimate);
    nav::CurbFollower follower(follower_options);
    const nav::FollowerDecision d = follower.Update(seen, estimate.yaw);
    estimate = reckoner.Anchor(seen, true);
    return d.command.angular + s.speed + estimate.x;
  }
};

void BM_Baseline_FrameClone(benchmark::State& state) {
  const cv::Mat frame(1200, 1600, CV_8UC3, cv::Scalar(90, 120, 150));
  for (auto _ : state) {
    cv::Mat copy = frame.clone();
    benchmark::DoNotOptimize(copy.data);
  }
}
BENCHMARK(BM_Baseline_FrameClone)->Unit(benchmark::kMicrosecond);

void BM_GuideDecision(benchmark::State& state) {
  Fixture& f = Get();
  Decision decision(f);
  const nav::GuideObservation seen{true, 0.01, 1.0, false, 0.0};
  for (auto _ : state) benchmark::DoNotOptimize(decision.Run(f, seen));
}
BENCHMARK(BM_GuideDecision)->Unit(benchmark::kMicrosecond);

void BM_GuideCycle(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = Get();
  Decision decision(f);
  for (auto _ : state) {
    const omniguide::vision::PerceptionResult r = f.perception->Perceive(f.frame, 1.0);
    benchmark::DoNotOptimize(decision.Run(f, omniguide::mission::ToObservation(r.guide_line)));
    if (!r.guide_line.found) state.SkipWithError("no guide line in the benchmark frame");
  }
}
BENCHMARK(BM_GuideCycle)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
