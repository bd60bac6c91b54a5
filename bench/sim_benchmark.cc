// Rendering a 1600×1200 frame of the campus loop, single- and two-thread, and the pixels a
// teach or guide cycle reads of it (what the simulator renders in lockstep with a mission). Report
// ratios against BM_Baseline_FrameClone (copying one frame, memory bandwidth), which runs in the
// same process: this machine's speed drifts.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/vision/obstacle_detection.h"
#include "omniguide/vision/overhead_detection.h"
#include "omniguide/vision/perception.h"
#include "omniguide/vision/pixel_reads.h"

namespace {

using omniguide::sim::Simulator;

std::string Source(const std::string& relative) {
  return std::string(OMNIGUIDE_SOURCE_DIR) + "/" + relative;
}

Simulator& Sim() {
  static std::unique_ptr<Simulator> sim = [] {
    const auto world = *omniguide::sim::LoadWorldYaml(Source("config/worlds/campus_loop.yaml"));
    const auto camera = *omniguide::optics::LoadCameraYaml(Source("config/thesis_camera.yaml"));
    return *Simulator::Create(world, camera);
  }();
  return *sim;
}

void BM_Baseline_FrameClone(benchmark::State& state) {
  const cv::Mat frame(1200, 1600, CV_8UC3, cv::Scalar(90, 120, 150));
  for (auto _ : state) {
    cv::Mat copy = frame.clone();
    benchmark::DoNotOptimize(copy.data);
  }
}
BENCHMARK(BM_Baseline_FrameClone)->Unit(benchmark::kMillisecond);

void BM_RenderCampusFrame(benchmark::State& state) {
  omniguide::sim::RenderOptions options;
  options.threads = static_cast<int>(state.range(0));
  Simulator& sim = Sim();
  const omniguide::Pose2 pose{12.0, 0.05, 0.03};
  for (auto _ : state) {
    cv::Mat image = sim.RenderAt(pose, 20.0, options);
    benchmark::DoNotOptimize(image.data);
  }
  state.counters["Mrays/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 1600.0 * 1200.0 / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderCampusFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The mission's frame in lockstep: only the pixels perception reads are traced (teach: the
// guide line, intensity and hand pixels; guide: the guide line, intensity and both obstacle
// detectors'), as the simulator renders them for an in-process mission.
struct Requests {
  cv::Mat teach, guide;
};
const Requests& Reads() {
  static const Requests reads = [] {
    const Simulator& sim = Sim();
    const omniguide::optics::TwoMirrorCamera& camera = sim.camera_model();
    const auto perception = *omniguide::vision::TeachPerception::Calibrate(
        sim.RenderAt({0.0, 0.0, 0.0}, 0.0, {}), camera,
        sim.scene().world().route.start_curb_distance, {});
    const cv::Size size(camera.config().width, camera.config().height);
    Requests r{omniguide::vision::EmptyReads(size), omniguide::vision::EmptyReads(size)};
    perception.MarkReads(r.teach, /*detect_hands=*/true);
    perception.MarkReads(r.guide, /*detect_hands=*/false);
    omniguide::vision::ObstacleDetector::Create(camera)->MarkReads(r.guide);
    omniguide::vision::OverheadDetector::Create(camera)->MarkReads(r.guide);
    return r;
  }();
  return reads;
}

void BM_RenderCampusRequestedPixels(benchmark::State& state) {
  const bool guide = state.range(0) == 1;
  const omniguide::sim::Renderer renderer(Sim().camera_model(), Sim().scene());
  const omniguide::sim::Renderer::Selection selection =
      renderer.Select(guide ? Reads().guide : Reads().teach);
  omniguide::sim::FrameState frame;
  frame.time = 20.0;
  frame.noise_key = 1;
  frame.dynamic = Sim().DynamicAt({12.0, 0.05, 0.03}, 20.0, 12.0);
  omniguide::sim::RenderOptions options;
  options.threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    cv::Mat image = renderer.Render(frame, options, &selection);
    benchmark::DoNotOptimize(image.data);
  }
  state.SetLabel(std::string(guide ? "guide" : "teach") + " reads, " +
                 std::to_string(selection.rays.size()) + " rays, " +
                 std::to_string(options.threads) + " thread(s)");
}
// {teach 0 / guide 1, render threads}: 1 thread, and 2 as the simulator renders by default.
BENCHMARK(BM_RenderCampusRequestedPixels)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 2})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A whole frame on a long winding street (80 segments, 1 km), with and without culling: the
// curb pieces far from a ray's ground hit are skipped, so a ray's cost does not grow with the
// route's length.
Simulator& WindingSim() {
  static std::unique_ptr<Simulator> sim = [] {
    auto world = *omniguide::sim::LoadWorldYaml(Source("config/worlds/campus_loop.yaml"));
    world.route.centerline = {{-3.0, 0.5}};
    double heading = 0.0;
    for (int i = 0; i < 80; ++i) {
      const Eigen::Vector2d step(12.5 * std::cos(heading), 12.5 * std::sin(heading));
      world.route.centerline.push_back(world.route.centerline.back() + step);
      heading += (i % 2 ? -0.25 : 0.2);
    }
    world.curb.disguised.clear();
    world.obstacles.clear();
    const auto camera = *omniguide::optics::LoadCameraYaml(Source("config/thesis_camera.yaml"));
    return *Simulator::Create(world, camera);
  }();
  return *sim;
}

void BM_RenderWindingStreetFrame(benchmark::State& state) {
  omniguide::sim::RenderOptions options;
  options.threads = 1;
  options.cull = state.range(0) == 1;
  Simulator& sim = WindingSim();
  const omniguide::Pose2 pose{12.0, 0.5, 0.0};
  for (auto _ : state) {
    cv::Mat image = sim.RenderAt(pose, 20.0, options);
    benchmark::DoNotOptimize(image.data);
  }
  state.SetLabel(options.cull ? "culled" : "every solid and curb piece");
}
BENCHMARK(BM_RenderWindingStreetFrame)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
