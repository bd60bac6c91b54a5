#include "omniguide/calib/mei_export.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>
#include <opencv2/ccalib/omnidir.hpp>
#include <vector>

#include "omniguide/core/units.h"

namespace omniguide::calib {
namespace {

constexpr int kAzimuths = 36, kElevations = 12;
constexpr double kRanges[] = {1.0, 4.0};  // m
constexpr double kEdgeShare = 0.03;       // keep off the ends of the mirror's elevation range

Eigen::Vector3d Reflect(const Eigen::Vector3d& p) { return {p.x(), p.y(), -p.z()}; }

struct ExportResidual {
  Eigen::Vector3d reflected;  // D·p
  Eigen::Vector2d pixel;      // the exact model's
  template <typename T>
  bool operator()(const T* intrinsics, const T* pose, T* residual) const {
    const T p[3] = {T(reflected.x()), T(reflected.y()), T(reflected.z())};
    T x[3];
    ceres::AngleAxisRotatePoint(pose, p, x);
    for (int k = 0; k < 3; ++k) x[k] += pose[3 + k];
    T q[2];
    if (!ProjectMeiGeneric(intrinsics, x, q)) return false;
    residual[0] = q[0] - T(pixel.x());
    residual[1] = q[1] - T(pixel.y());
    return true;
  }
};

}  // namespace

Expected<MeiExport> ExportMei(const optics::TwoMirrorCamera& camera, optics::MirrorId id) {
  const optics::TwoMirrorCamera design = camera.Nominal();
  const auto [low, high] = design.visible_elevation_range(id);
  const double margin = kEdgeShare * (high - low);
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
  const Eigen::Vector3d focus = camera.focus(id);
  for (int a = 0; a < kAzimuths; ++a) {
    const double azimuth = 2.0 * kPi * a / kAzimuths;
    for (int e = 0; e < kElevations; ++e) {
      const double elevation = low + margin + (high - low - 2.0 * margin) * e / (kElevations - 1);
      for (const double range : kRanges) {
        const Eigen::Vector3d p =
            focus + range * Eigen::Vector3d(std::cos(elevation) * std::sin(azimuth),
                                            std::cos(elevation) * std::cos(azimuth),
                                            std::sin(elevation));
        const std::optional<Eigen::Vector2d> q = camera.ProjectExact(p, id);
        if (!q || camera.MirrorAtPixel(*q) != id) continue;
        points.push_back(p);
        pixels.push_back(*q);
      }
    }
  }
  if (points.size() < 50) {
    return Error::InvalidInput("Mei export: the mirror shows too few points to fit");
  }
  // First guess: the design's exact unified camera (ξ, γ), the fitted camera's centre and focus.
  const optics::UnifiedModel unified = design.Unified(id);
  MeiIntrinsics guess;
  guess.xi = unified.xi;
  guess.fx = guess.fy = unified.gamma * camera.focal_length_px() / design.focal_length_px();
  guess.cx = camera.principal_point().x();
  guess.cy = camera.principal_point().y();
  double intrinsics[kMeiParameterCount];
  ToArray(guess, intrinsics);
  double pose[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const Eigen::Vector3d t = -Reflect(focus);
  for (int k = 0; k < 3; ++k) pose[3 + k] = t(k);
  ceres::Problem problem;
  for (std::size_t i = 0; i < points.size(); ++i) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ExportResidual, 2, kMeiParameterCount, 6>(
            new ExportResidual{Reflect(points[i]), pixels[i]}),
        nullptr, intrinsics, pose);
  }
  problem.SetParameterLowerBound(intrinsics, kXi, 0.0);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (summary.termination_type == ceres::FAILURE) {
    return Error::Runtime("Mei export did not converge: " + summary.message);
  }
  MeiExport result;
  result.intrinsics = FromArray(intrinsics);
  result.rvec = {pose[0], pose[1], pose[2]};
  result.tvec = {pose[3], pose[4], pose[5]};
  result.points = static_cast<int>(points.size());
  // Our Mei projection, and OpenCV's, against the exact model.
  const Eigen::AngleAxisd rotation(
      result.rvec.norm(), result.rvec.norm() > 0.0 ? Eigen::Vector3d(result.rvec.normalized())
                                                   : Eigen::Vector3d::UnitX());
  std::vector<cv::Vec3d> object;
  double sum = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d reflected = Reflect(points[i]);
    object.emplace_back(reflected.x(), reflected.y(), reflected.z());
    const std::optional<Eigen::Vector2d> q =
        ProjectMei(result.intrinsics, rotation * reflected + result.tvec);
    const double e = q ? (*q - pixels[i]).norm() : 1e9;
    sum += e * e;
    result.max_px = std::max(result.max_px, e);
  }
  result.rms_px = std::sqrt(sum / points.size());
  const MeiIntrinsics& c = result.intrinsics;
  const cv::Matx33d K(c.fx, c.skew, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const cv::Vec4d D(c.k1, c.k2, c.p1, c.p2);
  std::vector<cv::Vec2d> image;
  cv::omnidir::projectPoints(
      object, image, cv::Vec3d(result.rvec.x(), result.rvec.y(), result.rvec.z()),
      cv::Vec3d(result.tvec.x(), result.tvec.y(), result.tvec.z()), K, c.xi, D);
  sum = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double e = (Eigen::Vector2d(image[i][0], image[i][1]) - pixels[i]).norm();
    sum += e * e;
    result.opencv_max_px = std::max(result.opencv_max_px, e);
  }
  result.opencv_rms_px = std::sqrt(sum / points.size());
  return result;
}

}  // namespace omniguide::calib
