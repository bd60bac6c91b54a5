// The checkerboard calibration's costs: finding the boards in one frame (both
// mirrors' bands unwarped into pinhole views, cv::findChessboardCorners on each, corners refined
// on the frame), building those views once per camera, and the model fit with the boards' poses.
// Report ratios against BM_Baseline_OpenCvFinderOnWholeFrame, run in the same process (this
// machine's speed drifts): OpenCV's finder once on the whole omni frame, what a calibration that
// ignores the mirrors would pay (and it finds nothing there, CheckerboardSceneTest).
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "omniguide/calib/board_detection.h"
#include "omniguide/calib/two_mirror_fit.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/calibration_scene.h"

namespace {

using omniguide::calib::BoardDetector;
using omniguide::calib::BoardLayout;
using omniguide::optics::TwoMirrorCamera;

const BoardLayout kLayout{9, 7, 0.06};

const TwoMirrorCamera& AsBuilt() {
  static const TwoMirrorCamera camera =
      *omniguide::optics::LoadCameraYaml(OMNIGUIDE_SOURCE_DIR "/config/as_built_camera.yaml");
  return camera;
}

// The CLI's session (calibrate-camera --rig checkerboard): its first frame of four boards.
std::vector<std::vector<omniguide::sim::Checkerboard>> Session() {
  return omniguide::sim::CheckerboardSession(4, 4, kLayout.squares_x, kLayout.squares_y,
                                             kLayout.square, 1.4, -0.37, 0.06, 0.3);
}

const cv::Mat& Frame() {
  static const cv::Mat frame = [] {
    const omniguide::sim::World world =
        *omniguide::sim::LoadWorldYaml(OMNIGUIDE_SOURCE_DIR "/config/worlds/straight_short.yaml");
    return *omniguide::sim::RenderCalibrationScene(AsBuilt(), world, {}, {}, Session().front());
  }();
  return frame;
}

const BoardDetector& Detector() {
  static const BoardDetector detector = *BoardDetector::Create(AsBuilt().Nominal(), kLayout);
  return detector;
}

void BM_Baseline_OpenCvFinderOnWholeFrame(benchmark::State& state) {
  cv::Mat grey;
  cv::cvtColor(Frame(), grey, cv::COLOR_BGR2GRAY);
  for (auto _ : state) {
    std::vector<cv::Point2f> corners;
    benchmark::DoNotOptimize(cv::findChessboardCorners(
        grey, cv::Size(kLayout.inner_x(), kLayout.inner_y()), corners,
        cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK));
  }
}
BENCHMARK(BM_Baseline_OpenCvFinderOnWholeFrame)->Unit(benchmark::kMillisecond);

void BM_DetectBoardsInFrame(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(Detector().Detect(Frame()));
}
BENCHMARK(BM_DetectBoardsInFrame)->Unit(benchmark::kMillisecond);

void BM_BuildBoardViews(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(BoardDetector::Create(AsBuilt().Nominal(), kLayout));
}
BENCHMARK(BM_BuildBoardViews)->Unit(benchmark::kMillisecond);

void BM_FitModelToSixteenBoards(benchmark::State& state) {
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& frame : Session()) {
    for (const auto& board : frame) poses.push_back(board.T_world_board);
  }
  const auto sightings = omniguide::calib::ProjectBoardsExactly(AsBuilt(), kLayout, poses, 0.5, 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        omniguide::calib::FitTwoMirrorModelToBoards(sightings, kLayout, AsBuilt().Nominal()));
  }
}
BENCHMARK(BM_FitModelToSixteenBoards)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
