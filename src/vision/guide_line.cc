#include "omniguide/vision/guide_line.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "omniguide/core/units.h"
#include "omniguide/fit/line.h"

namespace omniguide::vision {
namespace {

// Bilinear sample of an 8-bit BGR image at (u, v); nullopt outside.
std::optional<cv::Vec3b> Sample(const cv::Mat& image, double u, double v) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= image.cols || v0 + 1 >= image.rows) return std::nullopt;
  const double fu = u - u0, fv = v - v0;
  const cv::Vec3b& a = image.at<cv::Vec3b>(v0, u0);
  const cv::Vec3b& b = image.at<cv::Vec3b>(v0, u0 + 1);
  const cv::Vec3b& c = image.at<cv::Vec3b>(v0 + 1, u0);
  const cv::Vec3b& d = image.at<cv::Vec3b>(v0 + 1, u0 + 1);
  cv::Vec3b out;
  for (int k = 0; k < 3; ++k) {
    const double top = a[k] + fu * (b[k] - a[k]), bottom = c[k] + fu * (d[k] - c[k]);
    out[k] = static_cast<uchar>(std::clamp(top + fv * (bottom - top) + 0.5, 0.0, 255.0));
  }
  return out;
}

// Outward along the radial line at unit direction e, from r_begin to r_end (px): the first
// radius where the colour stops being sidewalk after a run of sidewalk, interpolated between
// the two samples on the Mahalanobis distance.
std::optional<double> FindTransition(const cv::Mat& image, const Eigen::Vector2d& centre,
                                     const Eigen::Vector2d& e, double r_begin, double r_end,
                                     const SidewalkColourModel& sidewalk,
                                     const GuideLineOptions& options) {
  int run = 0;
  double previous_r = 0.0, previous_d = 0.0;
  for (double r = r_begin; r <= r_end; r += options.radial_step_px) {
    const Eigen::Vector2d p = centre + r * e;
    const std::optional<cv::Vec3b> colour = Sample(image, p.x(), p.y());
    if (!colour) return std::nullopt;
    const double d = sidewalk.MahalanobisDistance(ToHsi(*colour));
    if (d < sidewalk.threshold()) {
      ++run;
    } else {
      if (run >= options.min_sidewalk_run) {
        const double t = (sidewalk.threshold() - previous_d) / (d - previous_d);
        return previous_r + std::clamp(t, 0.0, 1.0) * (r - previous_r);
      }
      run = 0;
    }
    previous_r = r;
    previous_d = d;
  }
  return std::nullopt;
}

}  // namespace

bool GuideLineOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(band_near > 0.0 && band_far > band_near)) return fail("guide-line band: 0 < near < far");
  if (!(band_front > band_back)) return fail("guide-line band: back < front");
  if (azimuth_samples < 2 || !(radial_step_px > 0.0) || min_points < 2 || min_sidewalk_run < 1) {
    return fail("guide-line sampling options out of range");
  }
  return true;
}

GuideLineResult DetectGuideLine(const cv::Mat& bgr, const optics::TwoMirrorCamera& camera,
                                const SidewalkColourModel& sidewalk,
                                const GuideLineOptions& options) {
  GuideLineResult result;
  std::string reason;
  if (!options.IsValid(&reason)) {
    result.reason = reason;
    return result;
  }
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    result.reason = "not an 8-bit BGR image";
    return result;
  }
  if (bgr.cols != camera.config().width || bgr.rows != camera.config().height) {
    result.reason = "frame is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                    ", the camera model expects " + std::to_string(camera.config().width) + "x" +
                    std::to_string(camera.config().height);
    return result;
  }
  const Pose3 T_base_cam = camera.T_base_cam();
  const Pose3 T_cam_base = T_base_cam.inverse();
  const double side = options.curb_on_right ? -1.0 : 1.0;
  const Eigen::Vector2d centre = camera.principal_point();
  const double f = camera.focal_length_px();
  const auto [m1_low, m1_high] = camera.visible_elevation_range(optics::MirrorId::kMirror1);
  const double r2_rim = camera.rim_image_radius_px(optics::MirrorId::kMirror2);

  for (int k = 0; k < options.azimuth_samples; ++k) {
    const double x = options.band_back +
                     (options.band_front - options.band_back) * k / (options.azimuth_samples - 1);
    // The band's near and far ground points on this line of sight, in the CCS.
    const Eigen::Vector3d near_ccs = T_cam_base * Eigen::Vector3d(x, side * options.band_near, 0.0);
    const Eigen::Vector3d far_ccs = T_cam_base * Eigen::Vector3d(x, side * options.band_far, 0.0);
    const double azimuth = std::atan2(near_ccs.x(), near_ccs.y());
    const Eigen::Vector2d e(std::sin(azimuth), std::cos(azimuth));
    // Radius range per mirror from the elevations of the band's ends (seen from O_k).
    std::optional<double> transition[2];
    for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
      const Eigen::Vector3d o = camera.focus(id);
      const auto elevation = [&](const Eigen::Vector3d& p) {
        const Eigen::Vector3d q = p - o;
        return std::atan2(q.z(), q.head<2>().norm());
      };
      const optics::HyperbolicMirror& m = camera.mirror(id);
      double a0 = elevation(near_ccs), a1 = elevation(far_ccs);
      if (a0 > a1) std::swap(a0, a1);
      a1 = std::min(a1, m.rim_elevation());
      if (id == optics::MirrorId::kMirror1) a0 = std::max(a0, m1_low);
      if (a0 >= a1) break;
      double r0 = f * m.ImageTangentFromElevation(a0), r1 = f * m.ImageTangentFromElevation(a1);
      if (id == optics::MirrorId::kMirror1) r0 = std::max(r0, r2_rim + 2.0);
      transition[id == optics::MirrorId::kMirror1 ? 0 : 1] =
          FindTransition(bgr, centre, e, r0, r1 - 1.0, sidewalk, options);
    }
    if (!transition[0] || !transition[1]) continue;
    GuideLinePoint point;
    point.pixel1 = centre + *transition[0] * e;
    point.pixel2 = centre + *transition[1] * e;
    const std::optional<optics::StereoPoint> stereo =
        camera.Triangulate(point.pixel1, point.pixel2);
    if (!stereo) continue;
    point.base = T_base_cam * stereo->point;
    if (std::abs(point.base.z()) > options.max_height_error) continue;
    result.points.push_back(point);
  }
  if (static_cast<int>(result.points.size()) < options.min_points) {
    result.reason = "only " + std::to_string(result.points.size()) +
                    " sidewalk-to-curb transitions were seen by both mirrors (need " +
                    std::to_string(options.min_points) + ")";
    return result;
  }
  std::vector<Eigen::Vector2d> xy;
  for (const GuideLinePoint& p : result.points) xy.push_back(p.base.head<2>());
  const std::optional<fit::LineRefinement> refined = fit::RefineLine(xy);
  if (!refined || static_cast<int>(refined->kept.size()) < 2) {
    result.reason = "the transitions do not form a line";
    return result;
  }
  Eigen::Vector2d direction = refined->line.direction;
  if (direction.x() < 0.0) direction = -direction;  // point forward
  result.found = true;
  result.kept = refined->kept;
  result.gamma = std::atan2(direction.y(), direction.x());            // Eq. 5.11, relative to +x
  result.distance = refined->line.Distance(Eigen::Vector2d::Zero());  // Eq. 5.12
  return result;
}

}  // namespace omniguide::vision
