#include "omniguide/vision/obstacle_detection.h"

#include <algorithm>
#include <cmath>

#include "omniguide/core/statistics.h"
#include "omniguide/core/units.h"
#include "omniguide/vision/pixel_reads.h"

namespace omniguide::vision {
namespace {

using optics::MirrorId;
constexpr MirrorId kMirrors[2] = {MirrorId::kMirror1, MirrorId::kMirror2};

// Unit direction from O_k at CCS azimuth θ (atan2(X, Y)) and elevation α.
Eigen::Vector3d CcsDirection(double azimuth, double elevation) {
  return {std::cos(elevation) * std::sin(azimuth), std::cos(elevation) * std::cos(azimuth),
          std::sin(elevation)};
}

// The samples in a row that are `want` (sidewalk or not) ending at i.
struct RunCounter {
  int count = 0;
  bool Push(bool match, int needed) {
    count = match ? count + 1 : 0;
    return count >= needed;
  }
};

}  // namespace

SidewalkStrip StripFromGuideLine(bool found, double gamma, double distance, CurbSide curb_side,
                                 double curb_distance, double width) {
  if (!found) {
    gamma = 0.0;
    distance = curb_distance;
  }
  SidewalkStrip strip;
  strip.slope = std::tan(gamma);
  const double curb = distance / std::cos(gamma), across = width / std::cos(gamma);
  const bool right = curb_side == CurbSide::kRight;
  strip.right = right ? -curb : curb - across;
  strip.left = right ? -curb + across : curb;
  return strip;
}

PavingColours PavingColours::Build(const SidewalkColourModel& sidewalk) {
  PavingColours colours;
  colours.table_.resize(std::size_t{1} << 18);
  for (int b = 0; b < 64; ++b) {
    for (int g = 0; g < 64; ++g) {
      for (int r = 0; r < 64; ++r) {
        const cv::Vec3b centre(static_cast<std::uint8_t>(4 * b + 2),
                               static_cast<std::uint8_t>(4 * g + 2),
                               static_cast<std::uint8_t>(4 * r + 2));
        colours.table_[b << 12 | g << 6 | r] = sidewalk.IsSidewalk(ToHsi(centre)) ? 1 : 0;
      }
    }
  }
  return colours;
}

bool ObstacleDetectionOptions::IsValid(std::string* error) const {
  if (!(near > 0.0 && far > near) || !(azimuth_step > 0.0 && azimuth_step < 0.1) ||
      !(sample_step_px > 0.1 && sample_step_px <= 5.0) || run_start < 1 || run_end < 1 ||
      !(edge_margin >= 0.0) || !(group_gap > 0.0) || min_scans < 1 || !(pixel_sigma >= 0.0) ||
      !(corridor_half_width > 0.0) || !(saturation_tolerance > 0.0) ||
      !(chromatic_saturation > 0.0) || !(hue_tolerance > 0.0) || !(shading_ratio > 1.0) ||
      !(dark_ratio > 0.0 && dark_ratio < 1.0) || !(bright_ratio > 1.0)) {
    if (error) {
      *error =
          "obstacle detection: 0 < near < far (m), azimuth step in (0, 0.1) rad, sample step "
          "in (0.1, 5] px, runs and min scans >= 1, margins and gaps >= 0, colour tolerances "
          "> 0, shading ratio > 1";
    }
    return false;
  }
  return measure.IsValid(error);
}

bool ObstacleMemoryOptions::IsValid(std::string* error) const {
  if (!(max_age > 0.0) || !(max_gap > 0.0) || !(behind >= 0.0) || !(max_depth > behind) ||
      !(azimuth_margin >= 0.0 && azimuth_margin < 0.1)) {
    if (error) {
      *error =
          "obstacle memory: max age and max gap > 0 s, 0 <= behind < max depth (m), azimuth "
          "margin in [0, 0.1) rad";
    }
    return false;
  }
  return true;
}

Expected<ObstacleDetector> ObstacleDetector::Create(const optics::TwoMirrorCamera& camera,
                                                    const ObstacleDetectionOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  ObstacleDetector detector(camera, options);
  const Pose3 T_base_cam = camera.T_base_cam();
  const Pose3 T_cam_base = T_base_cam.inverse();
  // The CCS azimuths of the ground ahead: the band near…far, as wide as any sidewalk (4 m).
  const Eigen::Vector3d ahead = T_cam_base * Eigen::Vector3d(options.far, 0.0, 0.0);
  const double reference = std::atan2(ahead.x(), ahead.y());
  double lo = 0.0, hi = 0.0;
  for (double x = options.near; x <= options.far + 1e-9; x += 0.05) {
    for (double y = -4.0; y <= 4.0 + 1e-9; y += 0.05) {
      const Eigen::Vector3d p = T_cam_base * Eigen::Vector3d(x, y, 0.0);
      const double relative = std::remainder(std::atan2(p.x(), p.y()) - reference, 2.0 * kPi);
      lo = std::min(lo, relative);
      hi = std::max(hi, relative);
    }
  }
  for (double relative = lo; relative <= hi + 1e-12; relative += options.azimuth_step) {
    Scan scan;
    scan.azimuth = reference + relative;
    for (int m = 0; m < 2; ++m) {
      const MirrorId id = kMirrors[m];
      const Eigen::Vector3d focus = camera.focus(id);
      const Eigen::Vector3d origin_base = T_base_cam * focus;
      const auto [elevation_lo, elevation_hi] = camera.visible_elevation_range(id);
      const auto pixel_at = [&](double elevation) {
        return camera.ProjectClosedForm(focus + 2.0 * CcsDirection(scan.azimuth, elevation), id);
      };
      // Elevation rising, one sample every sample_step_px along the image path.
      double elevation = elevation_lo + 1e-4;
      while (elevation < elevation_hi - 1e-4) {
        const Eigen::Vector2d pixel = pixel_at(elevation);
        const Eigen::Vector2d next = pixel_at(elevation + 1e-4);
        const double px_per_rad = (next - pixel).norm() / 1e-4;
        if (!pixel.allFinite() || !(px_per_rad > 1.0)) break;
        const Eigen::Vector3d direction =
            T_base_cam.linear() * CcsDirection(scan.azimuth, elevation);
        Sample sample;
        sample.pixel = cv::Point2f(static_cast<float>(pixel.x()), static_cast<float>(pixel.y()));
        const int u =
            std::clamp(static_cast<int>(std::lround(pixel.x())), 0, camera.config().width - 1);
        const int v =
            std::clamp(static_cast<int>(std::lround(pixel.y())), 0, camera.config().height - 1);
        sample.offset = v * camera.config().width + u;
        if (direction.z() < -1e-9) {
          const double t = -origin_base.z() / direction.z();
          sample.ground = (origin_base + t * direction).head<2>();
          sample.meets_ground = true;
        }
        // Scans start a little before the near end of the band (the foot may sit right at it).
        if (!sample.meets_ground || sample.ground.x() >= options.near - 0.3) {
          scan.samples[m].push_back(sample);
        }
        elevation += options.sample_step_px / px_per_rad;
      }
    }
    if (!scan.samples[0].empty() && !scan.samples[1].empty()) {
      detector.scans_.push_back(std::move(scan));
    }
  }
  if (detector.scans_.empty()) {
    return Error::InvalidInput("obstacle detection: the camera sees no ground " +
                               std::to_string(options.near) + "-" + std::to_string(options.far) +
                               " m ahead in both mirrors");
  }
  return detector;
}

void ObstacleDetector::MarkReads(cv::Mat& reads) const {
  const int width = camera_.config().width;
  for (const Scan& scan : scans_) {
    for (const std::vector<Sample>& samples : scan.samples) {
      for (const Sample& s : samples) MarkRead(reads, s.offset % width, s.offset / width);
    }
  }
}

namespace {

// One frame's look along the detector's scans (§6.2.2, Alg. 6.4 Steps 1–4): the paving's
// brightness this frame, each scan's outline (its foot and top in both mirrors, triangulated),
// and neighbouring outlines grouped into measured obstacles.
class FrameLook {
 public:
  using Sample = ObstacleDetector::Sample;
  using Scan = ObstacleDetector::Scan;

  FrameLook(const optics::TwoMirrorCamera& camera, const ObstacleDetectionOptions& options,
            const std::vector<Scan>& scans, const cv::Mat& frame, const PavingColours& sidewalk,
            const SidewalkStrip& strip)
      : camera_(camera),
        o_(options),
        scans_(scans),
        pixels_(frame.ptr<cv::Vec3b>()),
        sidewalk_(sidewalk),
        strip_(strip),
        T_base_cam_(camera.T_base_cam()),
        R_(T_base_cam_.linear()) {
    MeasurePaving();
  }

  ObstacleDetectionResult Run() const {
    ObstacleDetectionResult result;
    std::vector<OutlineScan> outlines(scans_.size());
    std::vector<bool> has_bottom(scans_.size(), false);
    for (std::size_t j = 0; j < scans_.size(); ++j) {
      has_bottom[j] = Outline(scans_[j], outlines[j]);
      result.scans_with_outline += has_bottom[j];
    }
    // Neighbouring scans with bottoms at about the same range are one obstacle.
    std::size_t j = 0;
    while (j < scans_.size()) {
      if (!has_bottom[j]) {
        ++j;
        continue;
      }
      std::vector<OutlineScan> group{outlines[j]};
      std::size_t k = j + 1;
      while (k < scans_.size() && has_bottom[k] &&
             std::abs(outlines[k].bottom->position.x() - outlines[k - 1].bottom->position.x()) <
                 o_.group_gap) {
        group.push_back(outlines[k]);
        ++k;
      }
      j = k;
      if (static_cast<int>(group.size()) < o_.min_scans) continue;
      if (std::optional<DetectedObstacle> obstacle = Measure(std::move(group))) {
        result.obstacles.push_back(std::move(*obstacle));
      }
    }
    return result;
  }

 private:
  cv::Vec3b BgrAt(const Sample& s) const { return pixels_[s.offset]; }
  Hsi ColourAt(const Sample& s) const { return ToHsi(BgrAt(s)); }
  static double IntensityOf(const cv::Vec3b& c) { return (c[0] + c[1] + c[2]) / (3.0 * 255.0); }

  // The paving's brightness in each mirror this frame: the median intensity of each scan's
  // first ground sample in the band that has the paving's chromaticity. Paving's own hue and
  // saturation say nothing about a grey obstacle on grey paving; its brightness does.
  void MeasurePaving() {
    for (int m = 0; m < 2; ++m) {
      std::vector<double> levels;
      for (const Scan& scan : scans_) {
        for (const Sample& s : scan.samples[m]) {
          if (!s.meets_ground || s.ground.x() < o_.near) continue;
          const cv::Vec3b c = BgrAt(s);
          if (sidewalk_.IsSidewalk(c)) levels.push_back(IntensityOf(c));
          break;
        }
      }
      if (levels.empty()) continue;
      std::nth_element(levels.begin(), levels.begin() + levels.size() / 2, levels.end());
      paving_[m] = levels[levels.size() / 2];
    }
  }
  bool IsPaving(const cv::Vec3b& c, int m) const {
    if (!sidewalk_.IsSidewalk(c)) return false;
    const double intensity = IntensityOf(c);
    return paving_[m] <= 0.0 ||
           (intensity >= o_.dark_ratio * paving_[m] && intensity <= o_.bright_ratio * paving_[m]);
  }
  // Whether a colour still belongs to the obstacle whose first samples averaged `own`: the same
  // chromaticity (its faces differ in shading, not in hue and saturation) and not sidewalk.
  // What lies behind its top (far paving, planting, road, sky) differs in one.
  bool SameObject(const Hsi& own, const cv::Vec3b& bgr_colour, int m) const {
    if (IsPaving(bgr_colour, m)) return false;
    const Hsi c = ToHsi(bgr_colour);
    if (std::abs(c.saturation - own.saturation) > o_.saturation_tolerance) return false;
    const bool chromatic = std::min(c.saturation, own.saturation) > o_.chromatic_saturation;
    if (chromatic && std::abs(HueDifference(c.hue, own.hue)) > o_.hue_tolerance) return false;
    const double ratio = (c.intensity + 1e-3) / (own.intensity + 1e-3);
    return ratio > 1.0 / o_.shading_ratio && ratio < o_.shading_ratio;
  }
  bool InsideStrip(const Eigen::Vector2d& g) const {
    return g.y() >= strip_.RightAt(g.x()) + o_.edge_margin &&
           g.y() <= strip_.LeftAt(g.x()) - o_.edge_margin;
  }
  OutlinePoint ToBase(const optics::StereoPoint& p) const {
    return OutlinePoint{T_base_cam_ * p.point, R_ * p.covariance * R_.transpose()};
  }

  // Along one mirror's samples of a scan: the foot (a run of non-paving on the strip's ground
  // in the band) and the top (where a run stops being the same object). Returns whether a
  // foot was found; `closed` whether the top was.
  bool TraceMirror(const Scan& scan, int m, OutlineScan& outline, bool& closed) const {
    const std::vector<Sample>& samples = scan.samples[m];
    RunCounter obstacle_run, other_run;
    int start = -1;
    Hsi own;
    for (int i = 0; i < static_cast<int>(samples.size()); ++i) {
      const Sample& s = samples[i];
      if (start < 0) {
        // Looking for a foot: only on the sidewalk strip's ground in the band.
        if (!s.meets_ground || s.ground.x() > o_.far || !InsideStrip(s.ground)) break;
        if (obstacle_run.Push(!IsPaving(BgrAt(s), m), o_.run_start)) {
          start = i - o_.run_start + 1;
          // The edge: midway between the last sidewalk sample and the first obstacle one.
          const cv::Point2f before = samples[std::max(0, start - 1)].pixel;
          const cv::Point2f first = samples[start].pixel;
          outline.bottom_pixel[m] = {0.5 * (before.x + first.x), 0.5 * (before.y + first.y)};
          if (samples[start].ground.x() < o_.near) {
            start = -2;  // the run began before the band: something nearer, not judged here
            break;
          }
          double sin_sum = 0.0, cos_sum = 0.0;
          for (int r = start; r <= i; ++r) {
            const Hsi c = ColourAt(samples[r]);
            own.saturation += c.saturation / o_.run_start;
            own.intensity += c.intensity / o_.run_start;
            sin_sum += std::sin(c.hue);
            cos_sum += std::cos(c.hue);
          }
          own.hue = std::atan2(sin_sum, cos_sum);
          if (own.hue < 0.0) own.hue += 2.0 * kPi;
        }
      } else if (other_run.Push(!SameObject(own, BgrAt(s), m), o_.run_end)) {
        const int last = i - o_.run_end;  // the last obstacle sample
        const cv::Point2f a = samples[last].pixel, b = samples[last + 1].pixel;
        outline.top_pixel[m] = {0.5 * (a.x + b.x), 0.5 * (a.y + b.y)};
        closed = true;
        break;
      }
    }
    const bool found = start >= 0;
    if (found && !closed) {
      const cv::Point2f last = samples.back().pixel;
      outline.top_pixel[m] = {last.x, last.y};
    }
    return found;
  }

  // Where Mirror 1's ray through `pixel` meets the ground (base frame).
  std::optional<Eigen::Vector3d> GroundHit(const Eigen::Vector2d& pixel) const {
    const std::optional<optics::MirrorRay> ray = camera_.BackProject(pixel, MirrorId::kMirror1);
    if (!ray) return std::nullopt;
    const Eigen::Vector3d origin = T_base_cam_ * ray->origin, direction = R_ * ray->direction;
    if (direction.z() > -1e-6) return std::nullopt;
    return origin - (origin.z() / direction.z()) * direction;
  }

  // One scan's outline: both mirrors' foot and top, the foot placed on the ground, the top
  // triangulated where both mirrors closed it. Returns whether the scan has a foot.
  bool Outline(const Scan& scan, OutlineScan& outline) const {
    outline.azimuth = scan.azimuth;
    bool found[2] = {false, false}, closed[2] = {false, false};
    for (int m = 0; m < 2; ++m) found[m] = TraceMirror(scan, m, outline, closed[m]);
    if (!found[0] || !found[1]) return false;
    const std::optional<optics::StereoPoint> bottom =
        camera_.Triangulate(outline.bottom_pixel[0], outline.bottom_pixel[1], o_.pixel_sigma);
    if (!bottom) return false;
    const OutlinePoint bottom_base = ToBase(*bottom);
    // A foot is on the ground, in the band: anything else was two different things matched.
    if (std::abs(bottom_base.position.z()) > 0.2 || bottom_base.position.x() < o_.near - 0.4 ||
        bottom_base.position.x() > o_.far + 0.6) {
      return false;
    }
    // The foot is on the ground: where Mirror 1's ray (the finer of the two) meets z = 0 is the
    // better place for it than the triangulation, whose range σ grows as the distance squared
    // (11.8 cm at 3 m). The stereo point stays the check above that it is a foot.
    const std::optional<Eigen::Vector3d> foot = GroundHit(outline.bottom_pixel[0]);
    if (foot) {
      OutlinePoint on_ground{*foot, Eigen::Matrix3d::Zero()};
      for (const Eigen::Vector2d& step : {Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 1.0)}) {
        const std::optional<Eigen::Vector3d> moved = GroundHit(outline.bottom_pixel[0] + step);
        if (!moved) continue;
        const Eigen::Vector3d d = (*moved - *foot) * o_.pixel_sigma;
        on_ground.covariance += d * d.transpose();
      }
      outline.bottom = on_ground;
    } else {
      outline.bottom = bottom_base;
    }
    outline.top_open = !closed[0] || !closed[1];
    if (!outline.top_open) {
      const std::optional<optics::StereoPoint> top =
          camera_.Triangulate(outline.top_pixel[0], outline.top_pixel[1], o_.pixel_sigma);
      // The same azimuth's top lies above its foot and not far behind it; an edge scan can pair
      // a side face in one mirror with the background in the other.
      const OutlinePoint top_base = top ? ToBase(*top) : OutlinePoint{};
      const Eigen::Vector3d rise = top_base.position - outline.bottom->position;
      if (top && rise.z() > 0.0 && rise.x() > -o_.top_consistency && rise.x() < o_.max_depth &&
          std::abs(rise.y()) < o_.top_consistency) {
        outline.top = top_base;
      } else if (!top) {
        outline.top_open = true;
      }
    }
    return true;
  }

  // The top above what both mirrors see: the height at least that of the highest point both
  // still saw (their scans' last samples) at the obstacle's distance, above the mean foot.
  double HeightBound(const std::vector<OutlineScan>& group,
                     const std::vector<OutlinePoint>& bottom) const {
    std::vector<double> bounds;
    for (const OutlineScan& s : group) {
      if (!s.top_open) continue;
      double lowest = 1e9;
      for (int mm = 0; mm < 2; ++mm) {
        const std::optional<optics::MirrorRay> ray =
            camera_.BackProject(s.top_pixel[mm], kMirrors[mm]);
        if (!ray) continue;
        const Eigen::Vector3d origin = T_base_cam_ * ray->origin;
        const Eigen::Vector3d direction = R_ * ray->direction;
        const double horizontal = direction.head<2>().norm();
        const double reach = (s.bottom->position.head<2>() - origin.head<2>()).norm();
        if (horizontal > 1e-9) {
          lowest = std::min(lowest, origin.z() + direction.z() * reach / horizontal);
        }
      }
      if (lowest < 1e8) bounds.push_back(lowest);
    }
    double foot_z = 0.0;
    for (const OutlinePoint& p : bottom) foot_z += p.position.z() / bottom.size();
    if (bounds.empty()) return 0.0;
    std::nth_element(bounds.begin(), bounds.begin() + bounds.size() / 2, bounds.end());
    return std::max(0.0, bounds[bounds.size() / 2] - foot_z);
  }

  // A group of neighbouring outlines measured as one obstacle (Eq. 6.1–6.2 as corrected):
  // none when the measurement fails.
  std::optional<DetectedObstacle> Measure(std::vector<OutlineScan> group) const {
    DetectedObstacle obstacle;
    // The first and last scans straddle the obstacle's side edges (mixed pixels, a side face
    // in one mirror only): their feet give the lateral extent, not the distance.
    std::vector<OutlinePoint> top, bottom;
    double y_min = 1e9, y_max = -1e9;
    int open = 0;
    for (std::size_t i = 0; i < group.size(); ++i) {
      const OutlineScan& s = group[i];
      y_min = std::min(y_min, s.bottom->position.y());
      y_max = std::max(y_max, s.bottom->position.y());
      const bool edge = i == 0 || i + 1 == group.size();
      if (!edge) bottom.push_back(*s.bottom);
      if (s.top) top.push_back(*s.top);
      open += s.top_open;
    }
    obstacle.height_open = 2 * open >= static_cast<int>(group.size()) ||
                           static_cast<int>(top.size()) < o_.measure.min_points_per_portion;
    if (!obstacle.height_open) {
      Expected<ObstacleMeasurement> measured = MeasureObstacle(top, bottom, o_.measure);
      if (!measured) return std::nullopt;
      obstacle.measurement = *measured;
    } else {
      // D₀ and the extent from the feet; the height a lower bound.
      Expected<ObstacleMeasurement> from_feet = MeasureObstacle(bottom, bottom, o_.measure);
      if (!from_feet) return std::nullopt;
      ObstacleMeasurement& m = obstacle.measurement;
      m = *from_feet;
      m.height = HeightBound(group, bottom);
      m.depth = 0.0;
      m.flat = false;
    }
    // The extent over every scan's foot: ERRATA 14's extent of the outline, on the portion
    // that lies on the ground (adding the tops made it 4-10 cm too wide: their lateral scatter
    // at the side edges; a back corner that no foot shows is missed instead).
    obstacle.measurement.y_right = y_min;
    obstacle.measurement.y_left = y_max;
    // D₀: the nearest face, not the mean foot (Eq. 6.1's x̄_B lies behind the nearest corner of
    // a box turned to the robot or of a cylinder's front arc): a low percentile of the feet,
    // which one noisy foot does not move.
    std::vector<double> feet_x;
    for (const OutlinePoint& p : bottom) feet_x.push_back(p.position.x());
    obstacle.measurement.nearest_distance =
        Percentile(feet_x, o_.nearest_percentile, PercentileRule::kLowerIndex);
    obstacle.measurement.nearest_distance_sigma = std::sqrt(bottom[0].covariance(0, 0));
    obstacle.blocking = BlocksCorridor(obstacle.measurement, o_.corridor_half_width);
    obstacle.scans = std::move(group);
    return obstacle;
  }

  const optics::TwoMirrorCamera& camera_;
  const ObstacleDetectionOptions& o_;
  const std::vector<Scan>& scans_;
  const cv::Vec3b* pixels_;
  const PavingColours& sidewalk_;
  const SidewalkStrip& strip_;
  const Pose3 T_base_cam_;
  const Eigen::Matrix3d R_;
  double paving_[2] = {0.0, 0.0};
};

}  // namespace

Expected<ObstacleDetectionResult> ObstacleDetector::Detect(const cv::Mat& bgr,
                                                           const PavingColours& sidewalk,
                                                           const SidewalkStrip& strip) const {
  const cv::Size expected(camera_.config().width, camera_.config().height);
  if (bgr.type() != CV_8UC3 || bgr.size() != expected) {
    return Error::InvalidInput("obstacle detection: expected a " + std::to_string(expected.width) +
                               "x" + std::to_string(expected.height) + " BGR frame, got " +
                               std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows));
  }
  // Frames of the camera's size, continuous (a view of a larger frame is copied once).
  const cv::Mat frame = bgr.isContinuous() ? bgr : bgr.clone();
  return FrameLook(camera_, options_, scans_, frame, sidewalk, strip).Run();
}

Expected<ObstacleMemory> ObstacleMemory::Create(const ObstacleDetector& detector,
                                                const ObstacleMemoryOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  return ObstacleMemory(detector.camera().T_base_cam(), detector.options().corridor_half_width,
                        options);
}

Status ObstacleMemory::Update(const Pose2& T_map_base, double time,
                              ObstacleDetectionResult* result) {
  if (!std::isfinite(T_map_base.x) || !std::isfinite(T_map_base.y) ||
      !std::isfinite(T_map_base.yaw) || !std::isfinite(time)) {
    return Error::InvalidInput("obstacle memory: non-finite pose or time");
  }
  if (any_update_ && !(time - last_update_ <= options_.max_gap && time >= last_update_)) {
    feet_.clear();  // frames were not looked at in between: nothing to follow across
  }
  any_update_ = true;
  last_update_ = time;
  const Pose2 T_base_map = T_map_base.inverse();
  // A ground point's CCS azimuth (the scans' atan2(X, Y)) and its distance from the axis.
  const auto in_camera = [&](const Eigen::Vector2d& base) {
    const Eigen::Vector3d c = T_cam_base_ * Eigen::Vector3d(base.x(), base.y(), 0.0);
    return std::pair<double, double>{std::atan2(c.x(), c.y()), std::hypot(c.x(), c.y())};
  };
  std::vector<Foot> kept;
  for (DetectedObstacle& obstacle : result->obstacles) {
    if (obstacle.measurement.flat || obstacle.scans.empty()) continue;
    const std::vector<OutlineScan>& scans = obstacle.scans;
    // The scans' azimuths relative to the first (rising), and each foot's distance now.
    std::vector<double> relative(scans.size()), reach(scans.size());
    for (std::size_t i = 0; i < scans.size(); ++i) {
      relative[i] = std::remainder(scans[i].azimuth - scans[0].azimuth, 2.0 * kPi);
      reach[i] = in_camera(scans[i].bottom->position.head<2>()).second;
    }
    for (Foot& foot : feet_) {
      if (foot.seen < 0.0 || time - foot.seen > options_.max_age) continue;
      const Eigen::Vector2d base = T_base_map * foot.p_map;
      const auto [azimuth, distance] = in_camera(base);
      const double at = std::remainder(azimuth - scans[0].azimuth, 2.0 * kPi);
      // Just beyond the first or last scan counts too: a side face seen nearly edge-on shows
      // few feet before it is hidden (its last scans fail the stereo check on the foot), and
      // the corner it ends in would be forgotten one frame before it goes behind the box.
      if (at < -options_.azimuth_margin || at > relative.back() + options_.azimuth_margin) {
        continue;
      }
      const std::size_t i = static_cast<std::size_t>(
          std::lower_bound(relative.begin(), relative.end(), at) - relative.begin());
      const std::size_t nearest =
          i > 0 && (i == relative.size() || at - relative[i - 1] < relative[i] - at) ? i - 1 : i;
      const double behind = distance - reach[nearest];
      if (behind < options_.behind || behind > options_.max_depth) continue;
      ObstacleMeasurement& m = obstacle.measurement;
      m.y_right = std::min(m.y_right, base.y());
      m.y_left = std::max(m.y_left, base.y());
      ++obstacle.remembered_feet;
      kept.push_back(foot);
      foot.seen = -1.0;  // taken: one obstacle hides it
    }
    obstacle.blocking = BlocksCorridor(obstacle.measurement, corridor_half_width_);
    for (const OutlineScan& scan : scans) {
      kept.push_back({T_map_base * Eigen::Vector2d(scan.bottom->position.head<2>()), time});
    }
  }
  feet_ = std::move(kept);
  return Status::Ok();
}

}  // namespace omniguide::vision
