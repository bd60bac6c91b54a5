#include "omniguide/vision/guide_line.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "omniguide/core/floor.h"
#include "omniguide/core/units.h"
#include "omniguide/fit/line.h"
#include "omniguide/vision/pixel_reads.h"

namespace omniguide::vision {
namespace {

constexpr optics::MirrorId kMirrors[] = {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2};
int Index(optics::MirrorId id) { return id == optics::MirrorId::kMirror1 ? 0 : 1; }

// Bilinear sample of an 8-bit BGR image at (u, v); nullopt outside.
std::optional<cv::Vec3b> Sample(const cv::Mat& image, double u, double v) {
  // Outside the frame before the conversion, which needs |u|, |v| < 2^31 (and not NaN).
  if (!(u >= 0.0 && v >= 0.0 && u < image.cols && v < image.rows)) return std::nullopt;
  const int u0 = FloorToInt(u), v0 = FloorToInt(v);
  if (u0 + 1 >= image.cols || v0 + 1 >= image.rows) return std::nullopt;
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

// A ground segment in the base frame, scanned from its sidewalk end.
struct GroundSegment {
  Eigen::Vector3d sidewalk_end, far_end;
};

// A radial scan in one mirror: from radius `from` to `to` (px, either order) along azimuth θ.
// On a designed (central, coaxial) camera the plane through the axis at θ images as the
// radial line centre + r·(sin θ, cos θ). On a calibrated as-built camera it images as a
// slightly bent curve, and each mirror's curve has its own centre: `curve` then holds its
// pixels at evenly spaced radius parameters from `from` to `to` (the radius the design's
// f_r would give the same elevation), and the scan follows it.
struct RadialScan {
  double azimuth = 0.0;
  double from = 0.0, to = 0.0;
  std::vector<Eigen::Vector2d> curve;
};

// As-built scans: exact control points per scan (the curve is all but straight over a scan,
// so linear interpolation between 9 points is far inside a pixel), at a range where the
// views' non-centrality (≪ 1 mm) does not show.
constexpr int kCurvePoints = 9;
constexpr double kCurveRange = 2.0;  // m

class Geometry {
 public:
  explicit Geometry(const optics::TwoMirrorCamera& camera)
      : camera_(camera),
        T_cam_base_(camera.T_base_cam().inverse()),
        centre_(camera.principal_point()),
        r2_rim_(camera.rim_image_radius_px(optics::MirrorId::kMirror2)) {}

  Eigen::Vector2d Direction(double azimuth) const { return {std::sin(azimuth), std::cos(azimuth)}; }
  Eigen::Vector2d Pixel(double azimuth, double radius) const {
    return centre_ + radius * Direction(azimuth);
  }
  // The image radius (px) at which mirror `id` shows elevation e, clipped to what it shows.
  std::optional<double> Radius(optics::MirrorId id, double elevation) const {
    const auto [low, high] = camera_.visible_elevation_range(id);
    if (elevation < low || elevation > high) return std::nullopt;
    return camera_.focal_length_px() * camera_.mirror(id).ImageTangentFromElevation(elevation);
  }
  double Elevation(optics::MirrorId id, const Eigen::Vector3d& p_base) const {
    const Eigen::Vector3d q = T_cam_base_ * p_base - camera_.focus(id);
    return std::atan2(q.z(), q.head<2>().norm());
  }
  double Azimuth(const Eigen::Vector3d& p_base) const {
    const Eigen::Vector3d q = T_cam_base_ * p_base;
    return std::atan2(q.x(), q.y());
  }
  // The as-built camera's image of the plane through the axis at θ, at the radius parameters
  // from … to (see RadialScan): exact projections of points of that plane at kCurveRange.
  bool TraceCurve(optics::MirrorId id, RadialScan& scan) const {
    scan.curve.clear();
    if (camera_.is_nominal()) return true;
    const Eigen::Vector3d focus = camera_.focus(id);
    for (int j = 0; j < kCurvePoints; ++j) {
      const double r = scan.from + (scan.to - scan.from) * j / (kCurvePoints - 1);
      const double alpha =
          camera_.mirror(id).ElevationFromImageTangent(r / camera_.focal_length_px());
      const Eigen::Vector3d direction(std::cos(alpha) * std::sin(scan.azimuth),
                                      std::cos(alpha) * std::cos(scan.azimuth), std::sin(alpha));
      const std::optional<Eigen::Vector2d> q =
          camera_.ProjectExact(focus + kCurveRange * direction, id);
      if (!q) return false;
      scan.curve.push_back(*q);
    }
    return true;
  }
  // The pixel of a scan at radius parameter r.
  Eigen::Vector2d ScanPixel(const RadialScan& scan, double r) const {
    if (scan.curve.empty()) return Pixel(scan.azimuth, r);
    const double position = (r - scan.from) / (scan.to - scan.from) * (kCurvePoints - 1);
    const int j = std::clamp(static_cast<int>(std::floor(position)), 0, kCurvePoints - 2);
    const double t = position - j;
    return scan.curve[j] + t * (scan.curve[j + 1] - scan.curve[j]);
  }
  // The scan of `segment` in mirror `id`: its ends' elevations clipped to the mirror's view.
  std::optional<RadialScan> Scan(optics::MirrorId id, const GroundSegment& segment) const {
    const auto [low, high] = camera_.visible_elevation_range(id);
    const double e0 = Elevation(id, segment.sidewalk_end), e1 = Elevation(id, segment.far_end);
    const double c0 = std::clamp(e0, low, high), c1 = std::clamp(e1, low, high);
    if (c0 == c1) return std::nullopt;
    RadialScan scan;
    scan.azimuth = Azimuth(segment.sidewalk_end);
    const double f = camera_.focal_length_px();
    scan.from = f * camera_.mirror(id).ImageTangentFromElevation(c0);
    scan.to = f * camera_.mirror(id).ImageTangentFromElevation(c1);
    // Keep a pixel off the rims, where the two images meet and colours blend.
    const double rim = id == optics::MirrorId::kMirror1 ? r2_rim_ + 2.0 : 0.0;
    const double outer = camera_.rim_image_radius_px(id) - 1.0;
    scan.from = std::clamp(scan.from, rim, outer);
    scan.to = std::clamp(scan.to, rim, outer);
    if (std::abs(scan.to - scan.from) < 2.0) return std::nullopt;
    if (!TraceCurve(id, scan)) return std::nullopt;
    return scan;
  }
  const optics::TwoMirrorCamera& camera() const { return camera_; }

 private:
  const optics::TwoMirrorCamera& camera_;
  Pose3 T_cam_base_;
  Eigen::Vector2d centre_;
  double r2_rim_;
};

// The sample positions of a radial scan: centre + (from + k·step)·direction, k = 0…samples.
struct RadialSteps {
  RadialSteps(const Geometry& geometry, const RadialScan& scan, const GuideLineOptions& options)
      : step(scan.to > scan.from ? options.radial_step_px : -options.radial_step_px),
        samples(static_cast<int>(std::abs(scan.to - scan.from) / options.radial_step_px)),
        from(scan.from),
        direction(geometry.Direction(scan.azimuth)),
        centre(geometry.camera().principal_point()),
        geometry_(geometry),
        scan_(scan) {}
  double Radius(int k) const { return from + k * step; }
  Eigen::Vector2d Pixel(double radius) const {
    if (!scan_.curve.empty()) return geometry_.ScanPixel(scan_, radius);
    return centre + radius * direction;
  }
  double step;
  int samples;
  double from;
  Eigen::Vector2d direction, centre;

 private:
  const Geometry& geometry_;
  const RadialScan& scan_;
};

// The colour rules' verdict on one colour (CurbColourMemo's bits), from the memo or worked out.
std::uint8_t ColourVerdict(const cv::Vec3b& bgr, const CurbColours& colours,
                           const CurbColourMemo* memo) {
  if (memo) return memo->Verdict(bgr, colours);
  const Hsi hsi = ToHsi(bgr);
  std::uint8_t verdict = 0;
  if (colours.sidewalk.MahalanobisDistance(hsi) < colours.sidewalk.threshold()) {
    verdict |= CurbColourMemo::kSidewalk;
  }
  if (colours.IsCurb(hsi)) verdict |= CurbColourMemo::kCurb;
  return verdict;
}

// Along a radial scan: the first place where a run of sidewalk gives way to curb colour
// (confirmed over min_curb_run samples), interpolated between the last sidewalk sample and
// the first non-sidewalk one on the Mahalanobis distance. Returns the radius (px).
std::optional<double> FindColourTransition(const cv::Mat& image, const Geometry& geometry,
                                           const RadialScan& scan, const CurbColours& colours,
                                           const GuideLineOptions& options,
                                           const CurbColourMemo* memo) {
  const RadialSteps steps(geometry, scan, options);
  const double step = steps.step;
  int run = 0;
  cv::Vec3b previous;  // the last sidewalk sample's colour
  for (int k = 0; k <= steps.samples; ++k) {
    const double r = steps.Radius(k);
    const Eigen::Vector2d p = steps.Pixel(r);
    const std::optional<cv::Vec3b> colour = Sample(image, p.x(), p.y());
    if (!colour) return std::nullopt;
    if (ColourVerdict(*colour, colours, memo) & CurbColourMemo::kSidewalk) {
      ++run;
      previous = *colour;
      continue;
    }
    if (run >= options.min_sidewalk_run) {
      // Confirm the curb's colour over the next samples; the first one or two may blend
      // sidewalk and curb (the edge falls inside a pixel), so allow two extra.
      int curb = 0;
      for (int j = 0; j < options.min_curb_run + 2 && k + j <= steps.samples; ++j) {
        const Eigen::Vector2d q = steps.Pixel(steps.Radius(k + j));
        const std::optional<cv::Vec3b> c = Sample(image, q.x(), q.y());
        if (c && (ColourVerdict(*c, colours, memo) & CurbColourMemo::kCurb)) ++curb;
      }
      if (curb >= options.min_curb_run) {
        // The transition between the two samples, where the Mahalanobis distance (Eq. 5.10)
        // crosses the threshold: the distances of just these two are worked out.
        const double previous_d = colours.sidewalk.MahalanobisDistance(ToHsi(previous));
        const double d = colours.sidewalk.MahalanobisDistance(ToHsi(*colour));
        const double t = (colours.sidewalk.threshold() - previous_d) / (d - previous_d);
        return r - step + std::clamp(t, 0.0, 1.0) * step;
      }
    }
    run = 0;
  }
  return std::nullopt;
}

// Along a radial scan over a binary curb mask (window variant): the boundary between the last
// non-curb sample after a run and the first curb sample, as the midpoint radius.
std::optional<double> FindMaskTransition(const cv::Mat& mask, const cv::Rect& bounds,
                                         const Geometry& geometry, const RadialScan& scan,
                                         const GuideLineOptions& options) {
  const RadialSteps steps(geometry, scan, options);
  const double step = steps.step;
  int run = 0;
  for (int k = 0; k <= steps.samples; ++k) {
    const double r = steps.Radius(k);
    const Eigen::Vector2d p = steps.Pixel(r);
    const int u = static_cast<int>(std::lround(p.x())) - bounds.x;
    const int v = static_cast<int>(std::lround(p.y())) - bounds.y;
    if (u < 0 || v < 0 || u >= bounds.width || v >= bounds.height) {
      run = 0;
      continue;
    }
    if (mask.at<uchar>(v, u) == 0) {
      ++run;
      continue;
    }
    if (run >= options.min_sidewalk_run) return r - 0.5 * step;
    run = 0;
  }
  return std::nullopt;
}

// Triangulates a pair and keeps it if it lies on the ground.
std::optional<GuideLinePoint> Triangulate(const Geometry& geometry, const RadialScan& scan1,
                                          double r1, const RadialScan& scan2, double r2,
                                          const GroundRectangle& window,
                                          const GuideLineOptions& options) {
  GuideLinePoint point;
  point.pixel1 = geometry.ScanPixel(scan1, r1);
  point.pixel2 = geometry.ScanPixel(scan2, r2);
  const std::optional<optics::StereoPoint> stereo =
      geometry.camera().Triangulate(point.pixel1, point.pixel2);
  if (!stereo) return std::nullopt;
  point.base = geometry.camera().T_base_cam() * stereo->point;
  if (std::abs(point.base.z()) > options.max_height_error) return std::nullopt;
  // A radial line leaves the window's ground rectangle (the tilted axis makes its ground trace
  // a curve): what it finds outside belongs to another part of the scene.
  const double m = options.window_margin;
  if (point.base.x() < window.x_min - m || point.base.x() > window.x_max + m ||
      point.base.y() < window.y_min - m || point.base.y() > window.y_max + m) {
    return std::nullopt;
  }
  return point;
}

void FitLine(LineMeasurement& m, int min_points, const char* what) {
  if (static_cast<int>(m.points.size()) < min_points) {
    m.reason = "only " + std::to_string(m.points.size()) + " sidewalk-to-curb transitions in the " +
               what + " window were seen by both mirrors (need " + std::to_string(min_points) + ")";
    return;
  }
  std::vector<Eigen::Vector2d> xy;
  for (const GuideLinePoint& p : m.points) xy.push_back(p.base.head<2>());
  const std::optional<fit::LineRefinement> refined = fit::RefineLine(xy);
  if (!refined || static_cast<int>(refined->kept.size()) < 2) {
    m.reason = std::string("the transitions in the ") + what + " window do not form a line";
    return;
  }
  Eigen::Vector2d direction = refined->line.direction;
  if (direction.x() < 0.0) direction = -direction;  // point forward
  m.found = true;
  m.kept = refined->kept;
  m.gamma = std::atan2(direction.y(), direction.x());            // Eq. 5.11, relative to +x
  m.distance = refined->line.Distance(Eigen::Vector2d::Zero());  // Eq. 5.12
}

// Radial variant over a set of ground segments.
void DetectRadial(const cv::Mat& bgr, const Geometry& geometry,
                  const std::vector<GroundSegment>& segments, const GroundRectangle& window,
                  const CurbColours& colours, const GuideLineOptions& options,
                  const CurbColourMemo* memo, LineMeasurement& m) {
  for (const GroundSegment& segment : segments) {
    std::optional<double> radius[2];
    std::optional<RadialScan> scans[2];
    for (const optics::MirrorId id : kMirrors) {
      scans[Index(id)] = geometry.Scan(id, segment);
      if (!scans[Index(id)]) break;
      radius[Index(id)] =
          FindColourTransition(bgr, geometry, *scans[Index(id)], colours, options, memo);
      if (!radius[Index(id)]) break;
    }
    if (!radius[0] || !radius[1]) continue;
    if (std::optional<GuideLinePoint> p =
            Triangulate(geometry, *scans[0], *radius[0], *scans[1], *radius[1], window, options)) {
      m.points.push_back(*p);
    }
  }
}

// Window variant (Alg. 5.3): classification, clean-up, row scan of W_small, correspondences.
void DetectWindow(const cv::Mat& bgr, const Geometry& geometry, const GroundRectangle& ground,
                  const CurbColours& colours, const GuideLineOptions& options,
                  GuideLineResult& result) {
  const optics::TwoMirrorCamera& camera = geometry.camera();
  const AngularWindow angular = WindowOverGround(ground, camera);
  const std::array<PixelWindow, 2> windows = ToPixelWindows(angular, camera);
  const cv::Mat kernel = cv::getStructuringElement(
      cv::MORPH_RECT, cv::Size(options.morphology_kernel_px, options.morphology_kernel_px));
  for (const optics::MirrorId id : kMirrors) {
    const PixelWindow& w = windows[Index(id)];
    if (w.pixel_count == 0) return;
    // Step 1: the curb features.
    cv::Mat curb = cv::Mat::zeros(w.bounds.size(), CV_8UC1);
    for (int v = 0; v < w.bounds.height; ++v) {
      const uchar* inside = w.mask.ptr<uchar>(v);
      const cv::Vec3b* pixel = bgr.ptr<cv::Vec3b>(w.bounds.y + v) + w.bounds.x;
      uchar* out = curb.ptr<uchar>(v);
      for (int u = 0; u < w.bounds.width; ++u) {
        if (inside[u] && colours.IsCurb(ToHsi(pixel[u]))) out[u] = 255;
      }
    }
    // Clean-up: opening removes speckle, closing fills paving joints; then drop small
    // connected components.
    cv::morphologyEx(curb, curb, cv::MORPH_OPEN, kernel);
    cv::morphologyEx(curb, curb, cv::MORPH_CLOSE, kernel);
    cv::Mat labels, stats, centroids;
    const int count = cv::connectedComponentsWithStats(curb, labels, stats, centroids, 8);
    int total = 0;
    for (int c = 1; c < count; ++c) total += stats.at<int>(c, cv::CC_STAT_AREA);
    for (int v = 0; v < curb.rows; ++v) {
      for (int u = 0; u < curb.cols; ++u) {
        const int label = labels.at<int>(v, u);
        if (label > 0 &&
            stats.at<int>(label, cv::CC_STAT_AREA) < options.min_component_fraction * total) {
          curb.at<uchar>(v, u) = 0;
        }
      }
    }
    result.curb_masks[Index(id)] = curb;
  }
  // Which way along a radial line the sidewalk lies, per mirror, from the window's middle.
  const double x_mid = 0.5 * (ground.x_min + ground.x_max);
  const double side = -SideSign(options.curb_side);
  const GroundSegment probe{{x_mid, side * options.band_near, 0.0},
                            {x_mid, side * options.band_far, 0.0}};
  std::optional<RadialScan> probes[2];
  for (const optics::MirrorId id : kMirrors) probes[Index(id)] = geometry.Scan(id, probe);
  if (!probes[0] || !probes[1]) return;
  const double outward2 = probes[1]->to > probes[1]->from ? 1.0 : -1.0;
  const Eigen::Vector2d centre = camera.principal_point();
  const PixelWindow& small = windows[1];
  const cv::Mat& small_curb = result.curb_masks[1];
  // Step 2: per row of W_small, the curb pixel nearest the sidewalk.
  for (int v = 0; v < small.bounds.height; ++v) {
    int best_u = -1;
    double best_key = 1e18;
    for (int u = 0; u < small.bounds.width; ++u) {
      if (!small_curb.at<uchar>(v, u)) continue;
      const double du = small.bounds.x + u - centre.x(), dv = small.bounds.y + v - centre.y();
      const double key = outward2 * std::hypot(du, dv);
      if (key < best_key) best_key = key, best_u = u;
    }
    if (best_u < 0) continue;
    const double azimuth =
        std::atan2(small.bounds.x + best_u - centre.x(), small.bounds.y + v - centre.y());
    // Steps 3–4: along θ in both windows, from the sidewalk side.
    std::optional<double> radius[2];
    RadialScan scans[2];
    for (const optics::MirrorId id : kMirrors) {
      const int k = Index(id);
      RadialScan& scan = scans[k];
      scan = *probes[k];
      scan.azimuth = azimuth;
      // Cover the whole window along θ: its radius range, from the sidewalk side.
      const auto [low, high] = angular.elevation[k];
      const std::optional<double> ra = geometry.Radius(id, low), rb = geometry.Radius(id, high);
      const auto [vis_low, vis_high] = camera.visible_elevation_range(id);
      const double r_low = ra ? *ra : *geometry.Radius(id, vis_low);
      const double r_high = rb ? *rb : *geometry.Radius(id, vis_high);
      const bool out = probes[k]->to > probes[k]->from;
      scan.from = out ? std::min(r_low, r_high) : std::max(r_low, r_high);
      scan.to = out ? std::max(r_low, r_high) : std::min(r_low, r_high);
      if (!geometry.TraceCurve(id, scan)) break;
      radius[k] =
          FindMaskTransition(result.curb_masks[k], windows[k].bounds, geometry, scan, options);
      if (!radius[k]) break;
    }
    if (!radius[0] || !radius[1]) continue;
    if (std::optional<GuideLinePoint> p =
            Triangulate(geometry, scans[0], *radius[0], scans[1], *radius[1], ground, options)) {
      result.points.push_back(*p);
    }
  }
}

// The lateral window's radial lines: across the band on the curb side, scanned outward.
std::vector<GroundSegment> LateralSegments(const GuideLineOptions& options) {
  const double side = -SideSign(options.curb_side);
  std::vector<GroundSegment> lateral;
  for (int k = 0; k < options.azimuth_samples; ++k) {
    const double x = options.band_back +
                     (options.band_front - options.band_back) * k / (options.azimuth_samples - 1);
    lateral.push_back({{x, side * options.band_near, 0.0}, {x, side * options.band_far, 0.0}});
  }
  return lateral;
}

// The frontal window: radial lines across the path ahead, scanned away from the robot.
std::vector<GroundSegment> FrontalSegments(const GuideLineOptions& options) {
  std::vector<GroundSegment> frontal;
  for (int k = 0; k < options.front_azimuth_samples; ++k) {
    const double y = -options.front_half_width +
                     2.0 * options.front_half_width * k / (options.front_azimuth_samples - 1);
    frontal.push_back({{options.front_near, y, 0.0}, {options.front_far, y, 0.0}});
  }
  return frontal;
}

// Every sample FindColourTransition can take along the segments' scans (it may stop early:
// this is what it reads at most), as bilinear footprints.
void MarkRadialReads(const Geometry& geometry, const std::vector<GroundSegment>& segments,
                     const GuideLineOptions& options, cv::Mat& reads) {
  for (const GroundSegment& segment : segments) {
    for (const optics::MirrorId id : kMirrors) {
      const std::optional<RadialScan> scan = geometry.Scan(id, segment);
      if (!scan) break;  // DetectRadial reads no further mirror of this segment
      const RadialSteps steps(geometry, *scan, options);
      for (int k = 0; k <= steps.samples; ++k) {
        const Eigen::Vector2d p = steps.Pixel(steps.Radius(k));
        MarkBilinearRead(reads, p.x(), p.y());
      }
    }
  }
}

}  // namespace

bool GuideLineOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(band_near > 0.0 && band_far > band_near)) return fail("guide-line band: 0 < near < far");
  if (!(band_front > band_back)) return fail("guide-line band: back < front");
  if (!(front_near > 0.0 && front_far > front_near && front_half_width > 0.0)) {
    return fail("frontal window: 0 < near < far and half width > 0");
  }
  if (!(window_margin >= 0.0)) return fail("window margin must be >= 0");
  if (!(front_min_crossing >= 0.0 && front_min_crossing <= kPi / 2.0)) {
    return fail("frontal window: crossing angle in [0, 90] degrees");
  }
  if (azimuth_samples < 2 || front_azimuth_samples < 2 || !(radial_step_px > 0.0) ||
      min_points < 2 || min_sidewalk_run < 1 || min_curb_run < 1) {
    return fail("guide-line sampling options out of range");
  }
  if (morphology_kernel_px < 1 ||
      !(min_component_fraction >= 0.0 && min_component_fraction < 1.0)) {
    return fail("guide-line clean-up options out of range");
  }
  return true;
}

GroundRectangle LateralGround(const GuideLineOptions& o) {
  const double side = -SideSign(o.curb_side);
  const double y0 = side * o.band_near, y1 = side * o.band_far;
  return {o.band_back, o.band_front, std::min(y0, y1), std::max(y0, y1)};
}

GroundRectangle FrontalGround(const GuideLineOptions& o) {
  return {o.front_near, o.front_far, -o.front_half_width, o.front_half_width};
}

CurbColourMemo::CurbColourMemo()
    : table_(static_cast<std::uint8_t*>(std::calloc(std::size_t{1} << 24, 1))) {
  if (!table_) throw std::bad_alloc();
}

void CurbColourMemo::Free::operator()(std::uint8_t* p) const { std::free(p); }

std::uint8_t CurbColourMemo::Verdict(const cv::Vec3b& bgr, const CurbColours& colours) const {
  std::uint8_t& cell = table_.get()[static_cast<std::size_t>(bgr[0]) << 16 |
                                    static_cast<std::size_t>(bgr[1]) << 8 | bgr[2]];
  // Relaxed: two threads meeting a new colour at once both work out the same verdict.
  std::atomic_ref<std::uint8_t> shared(cell);
  std::uint8_t verdict = shared.load(std::memory_order_relaxed);
  if (verdict == 0) {
    verdict = 1 | ColourVerdict(bgr, colours, nullptr);
    shared.store(verdict, std::memory_order_relaxed);
  }
  return verdict;
}

GuideLineResult DetectGuideLine(const cv::Mat& bgr, const optics::TwoMirrorCamera& camera,
                                const CurbColours& colours, const GuideLineOptions& options,
                                const CurbColourMemo* memo) {
  GuideLineResult result;
  std::string reason;
  if (!options.IsValid(&reason)) {
    result.reason = reason;
    return result;
  }
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    result.reason = bgr.empty() ? "no frame (empty image)" : "not an 8-bit BGR image";
    return result;
  }
  if (bgr.cols != camera.config().width || bgr.rows != camera.config().height) {
    result.reason = "frame is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                    ", the camera model expects " + std::to_string(camera.config().width) + "x" +
                    std::to_string(camera.config().height);
    return result;
  }
  const Geometry geometry(camera);
  if (options.method == GuideLineMethod::kRadial) {
    DetectRadial(bgr, geometry, LateralSegments(options), LateralGround(options), colours, options,
                 memo, result);
  } else {
    DetectWindow(bgr, geometry, LateralGround(options), colours, options, result);
  }
  FitLine(result, options.min_points, "lateral");

  DetectRadial(bgr, geometry, FrontalSegments(options), FrontalGround(options), colours, options,
               memo, result.front);
  FitLine(result.front, options.min_points, "frontal");
  if (result.front.found) {
    const double crossing = std::abs(result.front.gamma);
    if (crossing >= options.front_min_crossing) {
      result.ahead = true;
      // Where the line crosses the heading (y = 0): the point on the line nearest the axle
      // moved along the line; a line at angle γ crosses x at d / sin|γ|.
      result.ahead_distance = result.front.distance / std::max(std::sin(crossing), 1e-6);
    }
  }
  return result;
}

void MarkGuideLineReads(const optics::TwoMirrorCamera& camera, const GuideLineOptions& options,
                        cv::Mat& reads) {
  if (!options.IsValid(nullptr)) return;
  const Geometry geometry(camera);
  if (options.method == GuideLineMethod::kRadial) {
    MarkRadialReads(geometry, LateralSegments(options), options, reads);
  } else {
    // DetectWindow classifies every pixel of both windows; its radial scans read the masks.
    const std::array<PixelWindow, 2> windows =
        ToPixelWindows(WindowOverGround(LateralGround(options), camera), camera);
    for (const PixelWindow& w : windows) {
      if (w.pixel_count == 0) continue;
      cv::Mat roi = reads(w.bounds);
      roi.setTo(255, w.mask);
    }
  }
  MarkRadialReads(geometry, FrontalSegments(options), options, reads);
}

}  // namespace omniguide::vision
