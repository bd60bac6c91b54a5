// Rendering a 1600×1200 frame of the campus loop, single- and two-thread. Report ratios
// against BM_Baseline_FrameClone (copying one frame, memory bandwidth), which runs in the same
// process: this machine's speed drifts.
#include <benchmark/benchmark.h>

#include <memory>

#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"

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

}  // namespace

BENCHMARK_MAIN();
