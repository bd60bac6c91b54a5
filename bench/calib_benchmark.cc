// Model evaluations the camera calibrator repeats for every corner of every view at each
// iteration: the Mei projection and its inverse. Report ratios against
// BM_Baseline_OmnidirProjectPoints (OpenCV's implementation of the same projection, 4096 points
// a call, per point), which runs in the same process: this machine's speed drifts.
#include <benchmark/benchmark.h>

#include <opencv2/ccalib/omnidir.hpp>
#include <random>
#include <vector>

#include "omniguide/calib/mei_camera.h"

namespace {

using omniguide::calib::MeiIntrinsics;

// OpenCV's sample camera as its calibrate() fits it (data/opencv_omnidir/NOTICE.md), with a
// typical distortion.
MeiIntrinsics Camera() {
  MeiIntrinsics c;
  c.xi = 1.0534;
  c.fx = 408.9;
  c.fy = 410.5;
  c.cx = 630.3;
  c.cy = 431.9;
  c.k1 = -0.25;
  c.k2 = 0.05;
  c.p1 = 0.001;
  c.p2 = -0.001;
  return c;
}

// 4096 rays up to 80° off the axis (fixed seed), 2 m out.
const std::vector<Eigen::Vector3d>& Points() {
  static const std::vector<Eigen::Vector3d> points = [] {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> off_axis(0.0, 1.4), azimuth(-3.14, 3.14);
    std::vector<Eigen::Vector3d> out;
    while (out.size() < 4096) {
      const double a = off_axis(rng), t = azimuth(rng);
      out.emplace_back(2.0 * std::sin(a) * std::cos(t), 2.0 * std::sin(a) * std::sin(t),
                       2.0 * std::cos(a));
    }
    return out;
  }();
  return points;
}

void BM_Baseline_OmnidirProjectPoints(benchmark::State& state) {
  const MeiIntrinsics c = Camera();
  std::vector<cv::Vec3d> object;
  for (const Eigen::Vector3d& p : Points()) object.emplace_back(p.x(), p.y(), p.z());
  const cv::Matx33d K(c.fx, c.skew, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const cv::Vec4d D(c.k1, c.k2, c.p1, c.p2);
  std::vector<cv::Vec2d> image;
  for (auto _ : state) {
    cv::omnidir::projectPoints(object, image, cv::Vec3d::zeros(), cv::Vec3d::zeros(), K, c.xi, D);
    benchmark::DoNotOptimize(image.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(object.size()));
}
BENCHMARK(BM_Baseline_OmnidirProjectPoints);

void BM_ProjectMei(benchmark::State& state) {
  const MeiIntrinsics c = Camera();
  const std::vector<Eigen::Vector3d>& points = Points();
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : points) benchmark::DoNotOptimize(ProjectMei(c, p));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points.size()));
}
BENCHMARK(BM_ProjectMei);

void BM_UnprojectMei(benchmark::State& state) {
  const MeiIntrinsics c = Camera();
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& p : Points()) pixels.push_back(*ProjectMei(c, p));
  for (auto _ : state) {
    for (const Eigen::Vector2d& px : pixels) benchmark::DoNotOptimize(UnprojectMei(c, px));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(pixels.size()));
}
BENCHMARK(BM_UnprojectMei);

}  // namespace

BENCHMARK_MAIN();
