// One teach-perception cycle on a 1600×1200 campus frame (exposure measure + hand check +
// guide line, lateral and frontal windows), single thread, against the classic pipeline of the
// thesis's references [10], [23] in the same process: full-frame HSV, cv::remap of both mirror
// rings to panoramas, cv::StereoSGBM on them. Report ours vs classic as a ratio (this machine's
// speed drifts); BM_Baseline_FrameClone is the same-process yardstick used by sim_benchmark.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/vision/perception.h"

namespace {

using omniguide::Pose2;

std::string Source(const std::string& relative) {
  return std::string(OMNIGUIDE_SOURCE_DIR) + "/" + relative;
}

struct Fixture {
  std::unique_ptr<omniguide::sim::Simulator> sim;
  std::unique_ptr<omniguide::vision::TeachPerception> perception;
  cv::Mat frame;
  Fixture() {
    const auto world = *omniguide::sim::LoadWorldYaml(Source("config/worlds/campus_loop.yaml"));
    const auto camera = *omniguide::optics::LoadCameraYaml(Source("config/thesis_camera.yaml"));
    sim = *omniguide::sim::Simulator::Create(world, camera);
    const cv::Mat start = sim->RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, {});
    perception = std::make_unique<omniguide::vision::TeachPerception>(
        *omniguide::vision::TeachPerception::Calibrate(start, sim->camera_model(),
                                                       world.route.start_curb_distance, {}));
    frame = sim->RenderAt(Pose2{6.0, 0.0, 0.08}, 0.0, {});
  }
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

void BM_TeachPerceptionCycle(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = Get();
  for (auto _ : state) {
    const omniguide::vision::PerceptionResult r = f.perception->Perceive(f.frame, 1.0);
    benchmark::DoNotOptimize(r.guide_line.gamma);
    if (!r.guide_line.found) state.SkipWithError("no guide line in the benchmark frame");
  }
}
BENCHMARK(BM_TeachPerceptionCycle)->Unit(benchmark::kMicrosecond);

// The window variant (Alg. 5.3 as printed) for comparison.
void BM_TeachPerceptionCycleWindowVariant(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = Get();
  omniguide::vision::GuideLineOptions options = f.perception->options().guide_line;
  options.method = omniguide::vision::GuideLineMethod::kWindow;
  for (auto _ : state) {
    const auto r = omniguide::vision::DetectGuideLine(f.frame, f.perception->camera(),
                                                      f.perception->colours(), options);
    benchmark::DoNotOptimize(r.gamma);
  }
}
BENCHMARK(BM_TeachPerceptionCycleWindowVariant)->Unit(benchmark::kMicrosecond);

// Panorama maps for one mirror ring: rows = azimuth (0.25°), columns = radius from r0 to r1
// in `columns` samples (so the stereo search runs along the radial direction).
void PanoramaMaps(const omniguide::optics::TwoMirrorCamera& camera, double r0, double r1,
                  int columns, cv::Mat& map_x, cv::Mat& map_y) {
  const int rows = 1440;
  map_x.create(rows, columns, CV_32FC1);
  map_y.create(rows, columns, CV_32FC1);
  const Eigen::Vector2d c = camera.principal_point();
  for (int row = 0; row < rows; ++row) {
    const double theta = 2.0 * M_PI * row / rows;
    for (int col = 0; col < columns; ++col) {
      const double r = r0 + (r1 - r0) * col / (columns - 1);
      map_x.at<float>(row, col) = static_cast<float>(c.x() + r * std::sin(theta));
      map_y.at<float>(row, col) = static_cast<float>(c.y() + r * std::cos(theta));
    }
  }
}

void BM_ClassicPipeline(benchmark::State& state) {
  cv::setNumThreads(1);
  Fixture& f = Get();
  const auto& camera = f.perception->camera();
  const double r2 = camera.rim_image_radius_px(omniguide::optics::MirrorId::kMirror2);
  const double r1 = camera.rim_image_radius_px(omniguide::optics::MirrorId::kMirror1);
  const int columns = 320;
  cv::Mat m1x, m1y, m2x, m2y;
  PanoramaMaps(camera, r2 + 2.0, r1 - 1.0, columns, m1x, m1y);
  PanoramaMaps(camera, 0.25 * r2, r2 - 1.0, columns, m2x, m2y);
  const cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, 64, 5);
  cv::Mat hsv, pano1, pano2, grey1, grey2, disparity;
  for (auto _ : state) {
    cv::cvtColor(f.frame, hsv, cv::COLOR_BGR2HSV);  // classification input, whole frame
    cv::remap(f.frame, pano1, m1x, m1y, cv::INTER_LINEAR);
    cv::remap(f.frame, pano2, m2x, m2y, cv::INTER_LINEAR);
    cv::cvtColor(pano1, grey1, cv::COLOR_BGR2GRAY);
    cv::cvtColor(pano2, grey2, cv::COLOR_BGR2GRAY);
    sgbm->compute(grey1, grey2, disparity);
    benchmark::DoNotOptimize(disparity.data);
  }
}
BENCHMARK(BM_ClassicPipeline)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
