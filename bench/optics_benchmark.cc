// Hot paths of the camera model: per-point projection (closed form and exact ray trace) and
// triangulation. Report ratios against BM_Baseline_PinholeProject (a plain perspective
// projection of the same points), which runs in the same process: this machine's speed drifts.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "omniguide/optics/two_mirror_camera.h"

namespace {

using omniguide::optics::MirrorId;
using omniguide::optics::ProjectionMethod;
using omniguide::optics::TwoMirrorCamera;
using omniguide::optics::TwoMirrorCameraConfig;

const TwoMirrorCamera& Camera() {
  static const TwoMirrorCamera camera = *TwoMirrorCamera::Create(TwoMirrorCameraConfig{});
  return camera;
}

// 4096 points seen by both mirrors (fixed seed).
const std::vector<Eigen::Vector3d>& Points() {
  static const std::vector<Eigen::Vector3d> points = [] {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> elevation(-0.6, -0.05), azimuth(-3.14, 3.14),
        range(0.5, 10.0);
    std::vector<Eigen::Vector3d> out;
    while (out.size() < 4096) {
      const double a = elevation(rng), t = azimuth(rng), r = range(rng);
      const Eigen::Vector3d p(r * std::cos(a) * std::sin(t), r * std::cos(a) * std::cos(t),
                              r * std::sin(a));
      if (Camera().Project(p, MirrorId::kMirror1) && Camera().Project(p, MirrorId::kMirror2)) {
        out.push_back(p);
      }
    }
    return out;
  }();
  return points;
}

void BM_Baseline_PinholeProject(benchmark::State& state) {
  const std::vector<Eigen::Vector3d>& points = Points();
  const double f = Camera().focal_length_px();
  const Eigen::Vector2d c = Camera().principal_point();
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& p = points[i++ & 4095];
    const Eigen::Vector2d pixel = c + f * p.head<2>() / (p.z() - 1.0);
    benchmark::DoNotOptimize(pixel);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Baseline_PinholeProject);

void BM_ProjectClosedForm(benchmark::State& state) {
  const std::vector<Eigen::Vector3d>& points = Points();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(Camera().ProjectClosedForm(points[i++ & 4095], MirrorId::kMirror1));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ProjectClosedForm);

void BM_ProjectWithVisibility(benchmark::State& state) {
  const std::vector<Eigen::Vector3d>& points = Points();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(Camera().Project(points[i++ & 4095], MirrorId::kMirror1));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ProjectWithVisibility);

void BM_ProjectExactReflection(benchmark::State& state) {
  const std::vector<Eigen::Vector3d>& points = Points();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(Camera().ProjectExact(points[i++ & 4095], MirrorId::kMirror1));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ProjectExactReflection);

void BM_Triangulate(benchmark::State& state) {
  const std::vector<Eigen::Vector3d>& points = Points();
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pixels;
  for (const Eigen::Vector3d& p : points) {
    pixels.emplace_back(Camera().ProjectClosedForm(p, MirrorId::kMirror1),
                        Camera().ProjectClosedForm(p, MirrorId::kMirror2));
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [q1, q2] = pixels[i++ & 4095];
    benchmark::DoNotOptimize(Camera().Triangulate(q1, q2));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Triangulate);

void BM_TriangulateWithCovariance(benchmark::State& state) {
  const std::vector<Eigen::Vector3d>& points = Points();
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d& p = points[i++ & 4095];
    benchmark::DoNotOptimize(Camera().Triangulate(Camera().ProjectClosedForm(p, MirrorId::kMirror1),
                                                  Camera().ProjectClosedForm(p, MirrorId::kMirror2),
                                                  0.5));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TriangulateWithCovariance);

}  // namespace

BENCHMARK_MAIN();
