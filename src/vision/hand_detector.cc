#include "omniguide/vision/hand_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "omniguide/core/pose.h"
#include "omniguide/core/units.h"
#include "omniguide/vision/pixel_reads.h"

namespace omniguide::vision {
namespace {

struct YCbCr {
  double y, cb, cr;
};
// ITU-R BT.601, 8-bit full range (the thesis's Fig. 5.13 model).
YCbCr ToYCbCr(const cv::Vec3b& bgr) {
  const double b = bgr[0], g = bgr[1], r = bgr[2];
  const double y = 0.299 * r + 0.587 * g + 0.114 * b;
  return {y, 128.0 + 0.564 * (b - y), 128.0 + 0.713 * (r - y)};
}

}  // namespace

const char* ToString(EnclosureRegion region) {
  switch (region) {
    case EnclosureRegion::kUp:
      return "up";
    case EnclosureRegion::kDown:
      return "down";
    case EnclosureRegion::kLeft:
      return "left";
    case EnclosureRegion::kRight:
      return "right";
  }
  return "?";
}

const char* ToString(HandSighting sighting) {
  switch (sighting) {
    case HandSighting::kNone:
      return "none";
    case HandSighting::kUp:
      return "up";
    case HandSighting::kDown:
      return "down";
    case HandSighting::kLeft:
      return "left";
    case HandSighting::kRight:
      return "right";
    case HandSighting::kLeftRight:
      return "left_right";
  }
  return "?";
}

bool HandDetectorOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(enclosure_clearance >= 0.0) || !std::isfinite(height_min)) {
    return fail("hand regions: clearance >= 0 and a finite lowest height");
  }
  if (!(region_half_width > 0.0 && region_half_width <= kPi / 4.0)) {
    return fail("hand regions: half width in (0, 45] degrees (regions must not overlap)");
  }
  if (!(sample_spacing > 0.0)) return fail("hand sampling spacing must be > 0");
  if (!(luminance_threshold > luminance_min && luminance_min >= 0.0 &&
        cb_ratio_min < cb_ratio_max && cr_ratio_min < cr_ratio_max)) {
    return fail("skin thresholds: threY > Y_min >= 0, Cb and Cr bounds min < max");
  }
  if (!(min_blob_fraction > 0.0 && min_blob_fraction < 1.0) ||
      !(compactness_min >= 0.0 && compactness_max > compactness_min)) {
    return fail("hand shape thresholds out of range");
  }
  return true;
}

double HandDetector::RegionAzimuth(EnclosureRegion region) {
  switch (region) {
    case EnclosureRegion::kUp:
      return kPi;
    case EnclosureRegion::kDown:
      return 0.0;
    case EnclosureRegion::kLeft:
      return -kPi / 2.0;
    case EnclosureRegion::kRight:
      return kPi / 2.0;
  }
  return 0.0;
}

std::pair<double, double> FitAxisAlignedEllipse(const std::vector<cv::Point2d>& centred) {
  // Least squares for x²·A + y²·B = 1 (A = 1/a², B = 1/b²); its normal equations solved by
  // Cramer's rule are Eq. 5.17.
  double sx2 = 0, sy2 = 0, sx4 = 0, sy4 = 0, sx2y2 = 0;
  for (const cv::Point2d& p : centred) {
    const double x2 = p.x * p.x, y2 = p.y * p.y;
    sx2 += x2, sy2 += y2, sx4 += x2 * x2, sy4 += y2 * y2, sx2y2 += x2 * y2;
  }
  const double numerator = sx2y2 * sx2y2 - sx4 * sy4;
  const double a2 = numerator / (sx2y2 * sy2 - sx2 * sy4);
  const double b2 = numerator / (sx2y2 * sx2 - sx4 * sy2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(a2 > 0.0) || !(b2 > 0.0) || !std::isfinite(a2) || !std::isfinite(b2)) return {nan, nan};
  return {std::sqrt(a2), std::sqrt(b2)};
}

Expected<HandDetector> HandDetector::Create(const optics::TwoMirrorCamera& camera,
                                            const HandDetectorOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  HandDetector detector;
  detector.options_ = options;
  detector.width_ = camera.config().width;
  detector.height_ = camera.config().height;
  const optics::HyperbolicMirror& mirror = camera.mirror(optics::MirrorId::kMirror1);
  const Eigen::Vector3d o1 = camera.focus(optics::MirrorId::kMirror1);
  const double enclosure = mirror.rim_radius() + options.enclosure_clearance;
  const auto [visible_low, visible_high] =
      camera.visible_elevation_range(optics::MirrorId::kMirror1);
  const double low = std::max(visible_low, std::atan2(options.height_min - o1.z(), enclosure));
  if (!(low < visible_high)) {
    return Error::InvalidInput("hand regions: Mirror 1 does not see the enclosure above " +
                               std::to_string(options.height_min) + " m");
  }
  const double f = camera.focal_length_px();
  const double r_inner = f * mirror.ImageTangentFromElevation(low);
  const double r_outer = f * mirror.ImageTangentFromElevation(visible_high) - 1.0;
  // Sampling stride (px): the image distance of sample_spacing on the enclosure, measured
  // where it is smallest (across the region at the inner radius, or along it).
  const double across_px_per_m = r_inner / enclosure;
  const double along_px_per_m =
      (r_outer - r_inner) / std::max(1e-9, enclosure * (std::tan(visible_high) - std::tan(low)));
  const int stride = std::max(
      1, static_cast<int>(options.sample_spacing * std::min(across_px_per_m, along_px_per_m)));
  const Eigen::Vector2d centre = camera.principal_point();
  for (int k = 0; k < kEnclosureRegionCount; ++k) {
    const double azimuth = RegionAzimuth(static_cast<EnclosureRegion>(k));
    Region& region = detector.regions_[k];
    int grid_cols = 0, grid_rows = 0;
    const int extent = static_cast<int>(std::ceil(r_outer));
    const int u0 = static_cast<int>(std::lround(centre.x())) - extent;
    const int v0 = static_cast<int>(std::lround(centre.y())) - extent;
    for (int v = v0; v <= v0 + 2 * extent; v += stride) {
      for (int u = u0; u <= u0 + 2 * extent; u += stride) {
        const double du = u - centre.x(), dv = v - centre.y();
        const double r = std::hypot(du, dv);
        if (r < r_inner || r > r_outer) continue;
        const double offset = WrapAngle(std::atan2(du, dv) - azimuth);
        if (std::abs(offset) > options.region_half_width) continue;
        if (u < 0 || v < 0 || u >= detector.width_ || v >= detector.height_) continue;
        const double elevation = mirror.ElevationFromImageTangent(r / f);
        region.pixels.emplace_back(u, v);
        region.grid.emplace_back((u - u0) / stride, (v - v0) / stride);
        region.surface.emplace_back(enclosure * offset, o1.z() + enclosure * std::tan(elevation));
        grid_cols = std::max(grid_cols, region.grid.back().x + 1);
        grid_rows = std::max(grid_rows, region.grid.back().y + 1);
      }
    }
    region.grid_size = cv::Size(grid_cols, grid_rows);
    if (region.pixels.size() < 16) {
      return Error::InvalidInput(std::string("hand region ") +
                                 ToString(static_cast<EnclosureRegion>(k)) +
                                 " lies outside the image");
    }
  }
  return detector;
}

double HandDetector::MeanLuminance(const cv::Mat& bgr) const {
  double sum = 0.0;
  std::size_t count = 0;
  for (const Region& region : regions_) {
    for (const cv::Point& p : region.pixels) {
      sum += ToYCbCr(bgr.at<cv::Vec3b>(p)).y;
      ++count;
    }
  }
  return count ? sum / static_cast<double>(count) : 0.0;
}

void HandDetector::MarkReads(cv::Mat& reads) const {
  for (const Region& region : regions_) {
    for (const cv::Point& p : region.pixels) MarkRead(reads, p.x, p.y);
  }
}

Status HandDetector::SetBase(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_) {
    return Error::InvalidInput("hand detector base frame must be 8-bit BGR, " +
                               std::to_string(width_) + "x" + std::to_string(height_));
  }
  base_luminance_ = MeanLuminance(bgr);
  if (!(base_luminance_ > 1.0)) {
    return Error::InvalidInput("hand detector base frame is black where the hands would be");
  }
  return Status::Ok();
}

HandDetection HandDetector::Detect(const cv::Mat& bgr) const {
  HandDetection out;
  for (int k = 0; k < kEnclosureRegionCount; ++k) {
    out.regions[k].region = static_cast<EnclosureRegion>(k);
  }
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_) {
    out.note = "frame is not 8-bit BGR " + std::to_string(width_) + "x" + std::to_string(height_);
    return out;
  }
  // Alg. 5.8: threY' = threY + (Y_input − Y_base)/Y_base · threY (Eq. 5.20).
  out.luminance = MeanLuminance(bgr);
  const double thre_y = options_.luminance_threshold;
  out.luminance_threshold =
      base_luminance_ > 0.0 ? thre_y + (out.luminance - base_luminance_) / base_luminance_ * thre_y
                            : thre_y;
  const double scale = base_luminance_ > 0.0 ? out.luminance / base_luminance_ : 1.0;
  const double y_min = options_.luminance_min * scale;
  for (int k = 0; k < kEnclosureRegionCount; ++k) {
    const Region& region = regions_[k];
    RegionDetection& det = out.regions[k];
    det.samples = static_cast<int>(region.pixels.size());
    // Eq. 5.13–5.14 on the samples, into the region's sampling grid.
    cv::Mat skin = cv::Mat::zeros(region.grid_size, CV_8UC1);
    cv::Mat index(region.grid_size, CV_32SC1, cv::Scalar(-1));
    for (std::size_t i = 0; i < region.pixels.size(); ++i) {
      const YCbCr c = ToYCbCr(bgr.at<cv::Vec3b>(region.pixels[i]));
      index.at<int>(region.grid[i]) = static_cast<int>(i);
      if (c.y > y_min && c.y <= out.luminance_threshold &&
          (c.cb - 128.0) > options_.cb_ratio_min * c.y &&
          (c.cb - 128.0) < options_.cb_ratio_max * c.y &&
          (c.cr - 128.0) > options_.cr_ratio_min * c.y &&
          (c.cr - 128.0) < options_.cr_ratio_max * c.y) {
        skin.at<uchar>(region.grid[i]) = 255;
        ++det.skin;
      }
    }
    if (det.skin == 0) {
      det.reason = "no skin-coloured pixels";
      continue;
    }
    // Every 8-connected skin blob large enough is a candidate set S (Alg. 5.6 input); the
    // region holds a hand if one passes both strategies. Testing each blob, not only the
    // largest, keeps a skin-like strip elsewhere in the region (a shaded red curb) from
    // hiding the hand.
    cv::Mat labels, stats, centroids;
    const int count = cv::connectedComponentsWithStats(skin, labels, stats, centroids, 8);
    std::vector<std::vector<int>> members(count);
    for (int v = 0; v < labels.rows; ++v) {
      for (int u = 0; u < labels.cols; ++u) {
        const int label = labels.at<int>(v, u);
        if (label > 0) members[label].push_back(index.at<int>(v, u));
      }
    }
    std::vector<int> order;
    for (int c = 1; c < count; ++c) order.push_back(c);
    std::sort(order.begin(), order.end(), [&](int x, int y) {
      return stats.at<int>(x, cv::CC_STAT_AREA) > stats.at<int>(y, cv::CC_STAT_AREA);
    });
    for (const int label : order) {
      const int area = stats.at<int>(label, cv::CC_STAT_AREA);
      if (area < options_.min_blob_fraction * det.samples) {
        if (det.reason.empty()) {
          det.blob = area;
          det.reason = "skin blob too small (" + std::to_string(area) + " of " +
                       std::to_string(det.samples) + " samples)";
        }
        break;
      }
      RegionDetection candidate = det;
      candidate.blob = area;
      candidate.blob_pixels.clear();
      std::vector<cv::Point2d> points;
      cv::Point2d image_centre(0, 0), mean(0, 0);
      for (const int i : members[label]) {
        points.push_back(region.surface[i]);
        candidate.blob_pixels.push_back(region.pixels[i]);
        image_centre += cv::Point2d(region.pixels[i]);
        mean += region.surface[i];
      }
      candidate.centre = image_centre / static_cast<double>(points.size());
      // Alg. 5.6 Steps 1–2 (Eq. 5.15–5.16): centre the points.
      mean /= static_cast<double>(points.size());
      for (cv::Point2d& p : points) p -= mean;
      std::tie(candidate.a, candidate.b) = FitAxisAlignedEllipse(points);  // Step 3 (Eq. 5.17)
      // Alg. 5.7 (Eq. 5.18 with ERRATA 13): the mean distance to the centre.
      candidate.d_mean = 0.0;
      for (const cv::Point2d& p : points) candidate.d_mean += std::hypot(p.x, p.y);
      candidate.d_mean /= static_cast<double>(points.size());
      if (!std::isfinite(candidate.a) ||
          !(candidate.b - candidate.a >= options_.ellipse_threshold)) {
        candidate.reason = "not hand-shaped (ellipse a = " + std::to_string(candidate.a) +
                           " m, b = " + std::to_string(candidate.b) + " m)";  // Step 4
      } else if (!(candidate.d_mean > options_.compactness_min &&
                   candidate.d_mean < options_.compactness_max)) {
        candidate.reason =
            "not compact like a hand (d_mean = " + std::to_string(candidate.d_mean) + " m)";
      } else {
        candidate.reason.clear();
        candidate.hand = true;
      }
      if (candidate.hand || det.reason.empty()) det = candidate;
      if (det.hand) break;
    }
    if (!det.hand) continue;
  }
  const auto seen = [&](EnclosureRegion r) { return out.regions[static_cast<int>(r)].hand; };
  const int hands = static_cast<int>(seen(EnclosureRegion::kUp)) + seen(EnclosureRegion::kDown) +
                    seen(EnclosureRegion::kLeft) + seen(EnclosureRegion::kRight);
  if (hands == 1) {
    out.sighting = seen(EnclosureRegion::kUp)     ? HandSighting::kUp
                   : seen(EnclosureRegion::kDown) ? HandSighting::kDown
                   : seen(EnclosureRegion::kLeft) ? HandSighting::kLeft
                                                  : HandSighting::kRight;
  } else if (hands == 2 && seen(EnclosureRegion::kLeft) && seen(EnclosureRegion::kRight)) {
    out.sighting = HandSighting::kLeftRight;
  } else if (hands > 1) {
    out.note = "hands in " + std::to_string(hands) + " regions that make no command together";
  }
  return out;
}

}  // namespace omniguide::vision
