// Obstacle detection and measurement per cycle (≤ 2 ms single-thread on 1600×1200),
// against a frame copy in the same process (this machine's speed drifts: report ratios):
// - BM_ObstacleDetect_Empty: the frontal scans on a sidewalk with nothing on it (each scan
//   stops at the band's far end);
// - BM_ObstacleDetect_Box: a 0.5 m box 2 m ahead (the scans through it run up its face);
// - BM_ObstacleMemory_Update: the feet of earlier frames that a box hides now (per cycle,
//   after the detection);
// - BM_ObstacleDetector_Create: the per-camera precomputation (once per run);
// - BM_OverheadUpdate_Sign: one frame of the overhead (motion stereo) detector, driving toward
//   a sign 1.6 m up (18 frames 0.18 m apart, from 9 m to 5.9 m: the sign in view throughout);
//   it runs in every guide cycle beside the frontal scans.
#include <benchmark/benchmark.h>

#include <memory>
#include <opencv2/core/utility.hpp>

#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/vision/obstacle_detection.h"
#include "omniguide/vision/overhead_detection.h"
#include "omniguide/vision/perception.h"

namespace {

using omniguide::Pose2;
namespace vision = omniguide::vision;

std::string Source(const std::string& relative) {
  return std::string(OMNIGUIDE_SOURCE_DIR) + "/" + relative;
}

struct Fixture {
  std::unique_ptr<vision::TeachPerception> perception;
  std::unique_ptr<vision::ObstacleDetector> detector;
  std::unique_ptr<vision::PavingColours> paving;
  std::unique_ptr<omniguide::optics::TwoMirrorCamera> camera;
  cv::Mat empty, box;
  const vision::SidewalkStrip strip{-1.0, 2.0, 0.0};
  Fixture() {
    auto world = *omniguide::sim::LoadWorldYaml(Source("config/worlds/straight_short.yaml"));
    world.follower.enabled = false;
    camera = std::make_unique<omniguide::optics::TwoMirrorCamera>(
        *omniguide::optics::LoadCameraYaml(Source("config/thesis_camera.yaml")));
    auto sim = *omniguide::sim::Simulator::Create(world, *camera);
    perception = std::make_unique<vision::TeachPerception>(
        *vision::TeachPerception::Calibrate(sim->RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, {}), *camera,
                                            world.route.start_curb_distance, {}));
    detector =
        std::make_unique<vision::ObstacleDetector>(*vision::ObstacleDetector::Create(*camera));
    paving = std::make_unique<vision::PavingColours>(
        vision::PavingColours::Build(perception->colours().sidewalk));
    empty = sim->RenderAt(Pose2{2.0, 0.0, 0.0}, 0.0, {});
    omniguide::sim::Obstacle o;
    o.size = {0.4, 0.6, 0.5};
    o.position = {4.2, 0.1};
    o.colour = {0.7f, 0.3f, 0.2f};
    world.obstacles = {o};
    auto with_box = *omniguide::sim::Simulator::Create(world, *camera);
    box = with_box->RenderAt(Pose2{2.0, 0.0, 0.0}, 0.0, {});
    omniguide::sim::Obstacle sign;
    sign.type = omniguide::sim::ObstacleType::kOverhang;
    sign.size = {0.1, 1.2, 0.6};
    sign.bottom = 1.6;
    sign.position = {9.05, 0.0};
    sign.colour = {0.63f, 0.35f, 0.12f};
    world.obstacles = {sign};
    auto with_sign = *omniguide::sim::Simulator::Create(world, *camera);
    for (int k = 0; k < 18; ++k) {
      approach_poses.push_back(Pose2{0.18 * k, 0.0, 0.0});
      approach.push_back(with_sign->RenderAt(approach_poses.back(), 0.2 * k, {}));
    }
  }
  std::vector<cv::Mat> approach;
  std::vector<Pose2> approach_poses;
};

Fixture& Get() {
  static Fixture fixture;
  return fixture;
}

void BM_Baseline_FrameClone(benchmark::State& state) {
  const cv::Mat frame(1200, 1600, CV_8UC3, cv::Scalar(90, 120, 150));
  for (auto _ : state) {
    cv::Mat copy = frame.clone();
    benchmark::DoNotOptimize(copy.data);
  }
}
BENCHMARK(BM_Baseline_FrameClone)->Unit(benchmark::kMicrosecond);

void Detect(benchmark::State& state, const cv::Mat& frame, std::size_t expected,
            const vision::ObstacleDetector* detector = nullptr) {
  cv::setNumThreads(1);
  Fixture& f = Get();
  if (!detector) detector = f.detector.get();
  for (auto _ : state) {
    const auto r = detector->Detect(frame, *f.paving, f.strip);
    if (!r || r->obstacles.size() != expected) {
      state.SkipWithError("unexpected detection in the benchmark frame");
      break;
    }
    benchmark::DoNotOptimize(r->scans_with_outline);
  }
}

void BM_ObstacleDetect_Empty(benchmark::State& state) { Detect(state, Get().empty, 0); }
BENCHMARK(BM_ObstacleDetect_Empty)->Unit(benchmark::kMicrosecond);

void BM_ObstacleDetect_Box(benchmark::State& state) { Detect(state, Get().box, 1); }
BENCHMARK(BM_ObstacleDetect_Box)->Unit(benchmark::kMicrosecond);

// The same without the outline points' covariances (pixel_sigma 0: no Jacobians): what the
// uncertainty costs.
void BM_ObstacleDetect_Box_NoCovariance(benchmark::State& state) {
  vision::ObstacleDetectionOptions options;
  options.pixel_sigma = 0.0;
  const auto detector = *vision::ObstacleDetector::Create(*Get().camera, options);
  Detect(state, Get().box, 1, &detector);
}
BENCHMARK(BM_ObstacleDetect_Box_NoCovariance)->Unit(benchmark::kMicrosecond);

// The obstacle memory's update alone, on the box's detection every cycle (the robot standing):
// each update tests the previous frame's feet against this frame's scans of the box.
void BM_ObstacleMemory_Update(benchmark::State& state) {
  Fixture& f = Get();
  const auto detected = f.detector->Detect(f.box, *f.paving, f.strip);
  if (!detected || detected->obstacles.size() != 1) {
    state.SkipWithError("unexpected detection in the benchmark frame");
    return;
  }
  double time = 0.0;
  auto memory = *vision::ObstacleMemory::Create(*f.detector);
  for (auto _ : state) {
    state.PauseTiming();
    vision::ObstacleDetectionResult r = *detected;
    state.ResumeTiming();
    time += 0.2;
    if (!memory.Update(Pose2{0.0, 0.0, 0.0}, time, &r)) {
      state.SkipWithError("memory update failed");
      break;
    }
    benchmark::DoNotOptimize(r.obstacles[0].measurement.y_left);
  }
  state.counters["feet"] = static_cast<double>(memory.size());
}
BENCHMARK(BM_ObstacleMemory_Update)->Unit(benchmark::kMicrosecond);

void BM_OverheadUpdate_Sign(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = Get();
  auto detector = *vision::OverheadDetector::Create(*f.camera);
  std::size_t k = 0;
  std::size_t found = 0;
  for (auto _ : state) {
    if (k == f.approach.size()) {
      state.PauseTiming();
      detector.Reset();
      k = 0;
      state.ResumeTiming();
    }
    const auto r =
        detector.Update(f.approach[k], f.approach_poses[k], 0.2 * static_cast<double>(k));
    if (!r) {
      state.SkipWithError("overhead detection failed");
      break;
    }
    found += r->obstacles.size();
    ++k;
  }
  if (state.iterations() > static_cast<benchmark::IterationCount>(f.approach.size()) &&
      found == 0) {
    state.SkipWithError("the sign was never found");
  }
}
BENCHMARK(BM_OverheadUpdate_Sign)->Unit(benchmark::kMicrosecond);

void BM_ObstacleDetector_Create(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) {
    auto detector = vision::ObstacleDetector::Create(*f.camera);
    benchmark::DoNotOptimize(detector.has_value());
  }
}
BENCHMARK(BM_ObstacleDetector_Create)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_PavingColours_Build(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) {
    auto table = vision::PavingColours::Build(f.perception->colours().sidewalk);
    benchmark::DoNotOptimize(table.IsSidewalk(cv::Vec3b(120, 120, 120)));
  }
}
BENCHMARK(BM_PavingColours_Build)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
