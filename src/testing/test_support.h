// Shared helpers for the unit tests (not part of the library).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <opencv2/ccalib/omnidir.hpp>
#include <random>
#include <string>
#include <vector>

#include "omniguide/calib/mei_camera.h"
#include "omniguide/calib/odometer_model.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::testing {

/// The repository root (compiled into src/testing/source_dir.cc by CMake).
std::string SourceDir();

/// A path under the repository root, for shipped data and configs.
inline std::string SourcePath(const std::string& relative) { return SourceDir() + "/" + relative; }

/// The odometer drift model the missions use by default: fitted to the thesis's Table 4.1.
inline calib::OdometerDriftModel ThesisOdometerModel() {
  const calib::OdometerSamples samples =
      *calib::ReadOdometerCsv(SourcePath("data/thesis/odometer_table_4_1.csv"));
  return calib::CalibrateOdometer(samples, {})->model;
}

/// The thesis camera (Table 3.1 read as ERRATA 4) on the 1600×1200 sensor, default mount.
/// A vector of independent draws, the last component first. Eigen::Vector2d(d(rng), d(rng))
/// leaves the order to the compiler (GCC went right to left, Clang left to right), so the
/// same seed gave different tests; this is GCC's order, which the seeded tests were tuned in.
template <typename Distribution, typename Generator>
Eigen::Vector2d Draw2(Distribution& d, Generator& rng) {
  Eigen::Vector2d v;
  for (int i = 1; i >= 0; --i) v[i] = d(rng);
  return v;
}
template <typename Distribution, typename Generator>
Eigen::Vector3d Draw3(Distribution& d, Generator& rng) {
  Eigen::Vector3d v;
  for (int i = 2; i >= 0; --i) v[i] = d(rng);
  return v;
}

/// The camera on a sensor `scale_down` times smaller each way: the same optics, cheaper frames.
inline optics::TwoMirrorCameraConfig ScaledDown(optics::TwoMirrorCameraConfig config,
                                                int scale_down) {
  config.width /= scale_down;
  config.height /= scale_down;
  config.focal_length_px /= scale_down;
  // Pixel centres: (u + 0.5) / s − 0.5.
  config.principal_point = (config.principal_point.array() + 0.5) / scale_down - 0.5;
  config.as_built.principal_point_offset /= scale_down;
  return config;
}

inline optics::TwoMirrorCamera ThesisCamera() {
  return *optics::TwoMirrorCamera::Create(optics::TwoMirrorCameraConfig{});
}

/// The thesis camera as the acceptance builds it: principal point 5 px off, focal length
/// 1 % long, Mirror 2 tilted 0.5° and shifted 1 mm across the axis, Mirror 1 2 mm up the axis.
inline optics::TwoMirrorCameraConfig AsBuiltThesisConfig() {
  optics::TwoMirrorCameraConfig config;
  config.as_built.principal_point_offset = {5.0, 0.0};
  config.as_built.focal_length_error = 0.01;
  config.as_built.mirror2.lateral_offset = {0.0, 0.001};
  config.as_built.mirror2.tilt = 0.5 * M_PI / 180.0;
  config.as_built.mirror2.tilt_azimuth = 60.0 * M_PI / 180.0;
  config.as_built.mirror1.axial_offset = 0.002;
  return config;
}
inline optics::TwoMirrorCamera AsBuiltThesisCamera() {
  return *optics::TwoMirrorCamera::Create(AsBuiltThesisConfig());
}

/// `count` random CCS points that both mirrors see: elevations from O₁ in the band both show,
/// ranges 0.4–20 m, any azimuth. Fixed seed.
inline std::vector<Eigen::Vector3d> RandomStereoPoints(const optics::TwoMirrorCamera& camera,
                                                       int count, unsigned seed = 20101) {
  std::mt19937_64 rng(seed);
  const auto [elevation_min, elevation_max] =
      camera.visible_elevation_range(optics::MirrorId::kMirror1);
  std::uniform_real_distribution<double> elevation(elevation_min, elevation_max);
  std::uniform_real_distribution<double> azimuth(-M_PI, M_PI);
  std::uniform_real_distribution<double> log_range(std::log(0.4), std::log(20.0));
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < count) {
    const double a = elevation(rng), t = azimuth(rng), r = std::exp(log_range(rng));
    const Eigen::Vector3d p(r * std::cos(a) * std::sin(t), r * std::cos(a) * std::cos(t),
                            r * std::sin(a));
    if (camera.CheckVisibility(p, optics::MirrorId::kMirror1) == optics::Visibility::kVisible &&
        camera.CheckVisibility(p, optics::MirrorId::kMirror2) == optics::Visibility::kVisible) {
      points.push_back(p);
    }
  }
  return points;
}

/// Projects CCS points through mirror k with OpenCV's unified (Mei) model, the independent
/// implementation the camera model is checked against (docs/camera.md).
inline std::vector<Eigen::Vector2d> ProjectWithOmnidir(const optics::TwoMirrorCamera& camera,
                                                       optics::MirrorId id,
                                                       const std::vector<Eigen::Vector3d>& points) {
  const optics::UnifiedModel mei = camera.Unified(id);
  std::vector<cv::Vec3d> object;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = mei.ToMeiFrame(p);
    object.emplace_back(q.x(), q.y(), q.z());
  }
  const cv::Matx33d K(mei.gamma, 0, mei.principal_point.x(), 0, mei.gamma, mei.principal_point.y(),
                      0, 0, 1);
  std::vector<cv::Vec2d> image;
  cv::omnidir::projectPoints(object, image, cv::Vec3d::zeros(), cv::Vec3d::zeros(), K, mei.xi,
                             cv::Vec4d::zeros());
  std::vector<Eigen::Vector2d> pixels;
  for (const cv::Vec2d& q : image) pixels.emplace_back(q[0], q[1]);
  return pixels;
}

/// A Mei camera like OpenCV's real omnidir sample as cv::omnidir::calibrate fits it
/// (data/opencv_omnidir/NOTICE.md: ξ 1.053, f ≈ 410 px, 1280×960), with distortion and skew.
inline calib::MeiIntrinsics SampleLikeMeiCamera() {
  calib::MeiIntrinsics c;
  c.xi = 1.05;
  c.fx = 409.0;
  c.fy = 410.5;
  c.skew = 0.3;
  c.cx = 630.0;
  c.cy = 432.0;
  c.k1 = -0.25;
  c.k2 = 0.05;
  c.p1 = 0.001;
  c.p2 = -0.0015;
  return c;
}

}  // namespace omniguide::testing
