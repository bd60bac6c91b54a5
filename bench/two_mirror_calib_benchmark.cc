// The two-mirror calibration's hot paths: one model evaluation of the physical fit
// (the exact projection of an as-built camera, Fermat's path by Newton) and the pano-mapping
// table (ERRATA 10: f_r inverted once per radius, against Alg. 4.2 Step 4's nearest of N
// sampled radii per pixel). Report ratios against BM_Baseline_DesignClosedForm (Eq. 3.3 on the
// same points, per point), which runs in the same process: this machine's speed drifts.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "omniguide/calib/landmark_rig.h"
#include "omniguide/calib/pano_mapping.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace {

using omniguide::calib::MirrorPanoMapping;
using omniguide::optics::MirrorId;
using omniguide::optics::TwoMirrorCamera;
using omniguide::optics::TwoMirrorCameraConfig;

const TwoMirrorCamera& Design() {
  static const TwoMirrorCamera camera = *TwoMirrorCamera::Create(TwoMirrorCameraConfig{});
  return camera;
}

// Issue 12's acceptance camera (config/as_built_camera.yaml).
const TwoMirrorCamera& AsBuilt() {
  static const TwoMirrorCamera camera = [] {
    TwoMirrorCameraConfig config;
    config.as_built.principal_point_offset = {5.0, 0.0};
    config.as_built.focal_length_error = 0.01;
    config.as_built.mirror2.lateral_offset = {0.0, 0.001};
    config.as_built.mirror2.tilt = 0.5 * M_PI / 180.0;
    config.as_built.mirror2.tilt_azimuth = M_PI / 3.0;
    config.as_built.mirror1.axial_offset = 0.002;
    return *TwoMirrorCamera::Create(config);
  }();
  return camera;
}

// The ring rig's landmarks both mirrors of the design see.
const std::vector<Eigen::Vector3d>& Points() {
  static const std::vector<Eigen::Vector3d> points = [] {
    std::vector<Eigen::Vector3d> out;
    for (const Eigen::Vector3d& p : omniguide::calib::RingRigLandmarks()) {
      if (Design().Project(p, MirrorId::kMirror1) && Design().Project(p, MirrorId::kMirror2))
        out.push_back(p);
    }
    return out;
  }();
  return points;
}

void BM_Baseline_DesignClosedForm(benchmark::State& state) {
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : Points()) {
      benchmark::DoNotOptimize(Design().ProjectClosedForm(p, MirrorId::kMirror2));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(Points().size()));
}
BENCHMARK(BM_Baseline_DesignClosedForm);

// One residual of the model fit: the exact projection through a moved mirror.
void BM_AsBuiltExactProjection(benchmark::State& state) {
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : Points()) {
      benchmark::DoNotOptimize(AsBuilt().ProjectExact(p, MirrorId::kMirror2));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(Points().size()));
}
BENCHMARK(BM_AsBuiltExactProjection);

// The design's own exact ray trace (meridional Brent root) for comparison.
void BM_DesignExactProjection(benchmark::State& state) {
  for (auto _ : state) {
    for (const Eigen::Vector3d& p : Points()) {
      benchmark::DoNotOptimize(Design().ProjectExact(p, MirrorId::kMirror2));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(Points().size()));
}
BENCHMARK(BM_DesignExactProjection);

const omniguide::calib::PanoMapping& Mapping() {
  static const omniguide::calib::PanoMapping mapping =
      *omniguide::calib::FitPanoMapping(omniguide::calib::DetectLandmarksExactly(
                                            Design(), omniguide::calib::RingRigLandmarks(), 0.5, 1),
                                        Design());
  return mapping;
}

// The whole elevation table of Mirror 1 (ERRATA 10), per table entry.
void BM_BuildElevationTable(benchmark::State& state) {
  MirrorPanoMapping mirror = Mapping().mirror[0];
  for (auto _ : state) {
    benchmark::DoNotOptimize(omniguide::calib::BuildElevationTable(mirror, "mirror1"));
  }
  state.SetItemsProcessed(state.iterations() *
                          static_cast<std::int64_t>(mirror.elevation_by_radius.size()));
}
BENCHMARK(BM_BuildElevationTable);

std::vector<double> Radii() {
  const MirrorPanoMapping& m = Mapping().mirror[0];
  std::vector<double> radii;
  for (int k = 0; k < 4096; ++k)
    radii.push_back(m.radius_min + (m.radius_max - m.radius_min) * k / 4096.0);
  return radii;
}

// A pixel's elevation from the table.
void BM_ElevationPerPixel_Table(benchmark::State& state) {
  const MirrorPanoMapping& m = Mapping().mirror[0];
  const std::vector<double> radii = Radii();
  for (auto _ : state) {
    for (const double r : radii) benchmark::DoNotOptimize(m.ElevationAtRadius(r));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(radii.size()));
}
BENCHMARK(BM_ElevationPerPixel_Table);

// A pixel's elevation by Alg. 4.2 Step 4 as printed: the nearest of N = 1000 sampled radii.
void BM_ElevationPerPixel_Step4(benchmark::State& state) {
  const MirrorPanoMapping& m = Mapping().mirror[0];
  constexpr int kSamples = 1000;
  std::vector<double> alpha(kSamples), radius(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    alpha[i] = m.elevation_min + (m.elevation_max - m.elevation_min) * i / kSamples;
    radius[i] = m.f_r(alpha[i]);
  }
  const std::vector<double> radii = Radii();
  for (auto _ : state) {
    for (const double r : radii) {
      int best = 0;
      for (int i = 1; i < kSamples; ++i) {
        if (std::abs(radius[i] - r) < std::abs(radius[best] - r)) best = i;
      }
      benchmark::DoNotOptimize(alpha[best]);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(radii.size()));
}
BENCHMARK(BM_ElevationPerPixel_Step4);

}  // namespace

BENCHMARK_MAIN();
