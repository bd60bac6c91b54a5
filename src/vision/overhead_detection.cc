#include "omniguide/vision/overhead_detection.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "omniguide/core/statistics.h"
#include "omniguide/vision/pixel_reads.h"

namespace omniguide::vision {
namespace {

using optics::MirrorId;

Eigen::Vector3d BaseDirection(double bearing, double elevation) {
  return {std::cos(elevation) * std::cos(bearing), std::cos(elevation) * std::sin(bearing),
          std::sin(elevation)};
}

// Bilinear read of a CV_32F grid at fractional (col, row); the caller keeps it inside.
float Bilinear(const cv::Mat& grid, double col, double row) {
  const int c = static_cast<int>(col), r = static_cast<int>(row);
  const float fc = static_cast<float>(col - c), fr = static_cast<float>(row - r);
  const float* top = grid.ptr<float>(r);
  const float* bottom = grid.ptr<float>(r + 1);
  return (1.0f - fr) * ((1.0f - fc) * top[c] + fc * top[c + 1]) +
         fr * ((1.0f - fc) * bottom[c] + fc * bottom[c + 1]);
}

}  // namespace

bool OverheadDetectionOptions::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& what) {
    if (error) *error = "overhead detection: " + what;
    return false;
  };
  if (!(near > 0.5 && far > near && far <= 30.0)) {
    return fail(fmt::format("near {} / far {} m must satisfy 0.5 < near < far <= 30", near, far));
  }
  if (!(min_height > 0.0 && max_height > min_height && max_height < 5.0)) {
    return fail(
        fmt::format("heights {}–{} m must satisfy 0 < min < max < 5", min_height, max_height));
  }
  if (!(half_width > 0.0 && half_width <= 5.0)) return fail("half_width must be in (0, 5] m");
  if (!(bearing_step > 0.0 && bearing_step <= DegToRad(2.0))) {
    return fail("bearing_step must be in (0, 2] deg");
  }
  if (!(row_step_px > 0.05 && row_step_px <= 2.0)) return fail("row_step_px must be in (0.05, 2]");
  if (!(edge_threshold > 0.0)) return fail("edge_threshold must be > 0");
  if (!(match_ratio > 0.0 && match_ratio <= 1.0)) return fail("match_ratio must be in (0, 1]");
  if (!(ambiguity_ratio > 0.0 && ambiguity_ratio <= 1.0)) {
    return fail("ambiguity_ratio must be in (0, 1]");
  }
  if (!(min_baseline > 0.05 && max_baseline > min_baseline)) {
    return fail("baselines must satisfy 0.05 < min_baseline < max_baseline");
  }
  if (!(same_place >= 0.0 && same_place < min_baseline)) {
    return fail("same_place must be in [0, min_baseline) m");
  }
  if (!(max_turn > 0.0 && max_turn < kPi / 2.0)) return fail("max_turn must be in (0, 90) deg");
  if (!(cluster_gap > 0.0) || min_points < 1 || min_frames < 1) {
    return fail("cluster_gap must be > 0 and min_points, min_frames >= 1");
  }
  if (!(behind >= 0.0) || !(refresh_time > 0.0)) {
    return fail("behind must be >= 0 m and refresh_time > 0 s");
  }
  if (!(person_height > 0.0) || !(corridor_half_width > 0.0)) {
    return fail("person_height and corridor_half_width must be > 0 m");
  }
  return true;
}

Expected<OverheadDetector> OverheadDetector::Create(const optics::TwoMirrorCamera& camera,
                                                    const OverheadDetectionOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  OverheadDetector d(camera, options);
  const Pose3 T_base_cam = camera.T_base_cam();
  const Pose3 T_cam_base = T_base_cam.inverse();
  const Eigen::Vector3d focus = camera.focus(MirrorId::kMirror1);
  d.origin_base_ = T_base_cam * focus;
  const double height = d.origin_base_.z();
  if (!(options.max_height > height)) {
    return Error::InvalidInput(fmt::format(
        "overhead detection: max_height {} m is not above Mirror 1's focus ({:.2f} m up)",
        options.max_height, height));
  }
  const auto pixel_of =
      [&](const Eigen::Vector3d& direction_base) -> std::optional<Eigen::Vector2d> {
    const Eigen::Vector3d p = T_cam_base * (d.origin_base_ + 2.0 * direction_base);
    if (camera.CheckVisibility(p, MirrorId::kMirror1) != optics::Visibility::kVisible) {
      return std::nullopt;
    }
    return camera.ProjectClosedForm(p, MirrorId::kMirror1);
  };
  // The grid: bearings spanning ±half_width at `near`, elevations from the lowest height at
  // `far` to the highest at `near` (where Mirror 1 sees them), one row every row_step_px of
  // Mirror 1's image straight ahead.
  const double span = std::atan2(options.half_width, options.near);
  d.cols_ = 2 * static_cast<int>(std::ceil(span / options.bearing_step)) + 1;
  d.bearing0_ = -0.5 * (d.cols_ - 1) * options.bearing_step;
  d.elevation0_ = std::atan2(std::max(0.0, options.min_height - height), options.far);
  const double elevation_top = std::atan2(options.max_height - height, options.near);
  const auto ahead0 = pixel_of(BaseDirection(0.0, d.elevation0_));
  const auto ahead1 = pixel_of(BaseDirection(0.0, d.elevation0_ + 1e-3));
  if (!ahead0 || !ahead1) {
    return Error::InvalidInput(
        "overhead detection: Mirror 1 does not see straight ahead above the horizon on this "
        "camera and mount");
  }
  const double px_per_rad = (*ahead1 - *ahead0).norm() / 1e-3;
  d.elevation_step_ = options.row_step_px / px_per_rad;
  // Rows up to the highest elevation any column still sees (or elevation_top).
  double seen_top = d.elevation0_;
  for (double e = d.elevation0_; e <= elevation_top; e += d.elevation_step_) {
    bool any = false;
    for (int c = 0; c < d.cols_ && !any; c += 4) {
      any = pixel_of(BaseDirection(d.bearing0_ + c * options.bearing_step, e)).has_value();
    }
    if (!any) break;
    seen_top = e;
  }
  d.rows_ = static_cast<int>(std::floor((seen_top - d.elevation0_) / d.elevation_step_)) + 1;
  if (d.rows_ < 8) {
    return Error::InvalidInput(fmt::format(
        "overhead detection: Mirror 1 sees only {:.1f} deg above {:.1f} deg ahead; too little",
        RadToDeg(seen_top - d.elevation0_), RadToDeg(d.elevation0_)));
  }
  // Cells Mirror 1 does not see read pixel (0, 0), inside the frame (no border handling in
  // the remap); valid_ marks them.
  d.map_x_ = cv::Mat(d.rows_, d.cols_, CV_32F, cv::Scalar(0.0f));
  d.map_y_ = cv::Mat(d.rows_, d.cols_, CV_32F, cv::Scalar(0.0f));
  d.valid_ = cv::Mat(d.rows_, d.cols_, CV_8U, cv::Scalar(0));
  for (int r = 0; r < d.rows_; ++r) {
    for (int c = 0; c < d.cols_; ++c) {
      const auto pixel = pixel_of(BaseDirection(d.bearing0_ + c * options.bearing_step,
                                                d.elevation0_ + r * d.elevation_step_));
      if (!pixel || !pixel->allFinite()) continue;
      d.map_x_.at<float>(r, c) = static_cast<float>(pixel->x());
      d.map_y_.at<float>(r, c) = static_cast<float>(pixel->y());
      d.valid_.at<std::uint8_t>(r, c) = 1;
    }
  }
  // Fixed-point maps (remap's fast path).
  cv::convertMaps(d.map_x_, d.map_y_, d.map_fixed_, d.map_fraction_, CV_16SC2);
  return d;
}

void OverheadDetector::MarkReads(cv::Mat& reads) const {
  // remap's fixed-point bilinear path reads the 2 × 2 pixels from the map's integer part,
  // clamped to the frame (BORDER_REPLICATE); unseen cells read pixel (0, 0).
  for (int r = 0; r < rows_; ++r) {
    const cv::Vec2s* xy = map_fixed_.ptr<cv::Vec2s>(r);
    for (int c = 0; c < cols_; ++c) {
      for (int dv = 0; dv < 2; ++dv) {
        for (int du = 0; du < 2; ++du) {
          MarkRead(reads, std::clamp(xy[c][0] + du, 0, reads.cols - 1),
                   std::clamp(xy[c][1] + dv, 0, reads.rows - 1));
        }
      }
    }
  }
}

void OverheadDetector::ForgetViews() { views_.clear(); }

void OverheadDetector::Reset() {
  views_.clear();
  points_.clear();
  frame_ = 0;
}

bool OverheadDetector::GridOf(const Eigen::Vector3d& direction, double* col, double* row) const {
  const double bearing = std::atan2(direction.y(), direction.x());
  const double elevation = std::atan2(direction.z(), direction.head<2>().norm());
  *col = (bearing - bearing0_) / options_.bearing_step;
  *row = (elevation - elevation0_) / elevation_step_;
  return *col >= 0.0 && *col < cols_ - 1 && *row >= 1.0 && *row < rows_ - 2;
}

struct OverheadDetector::CurveStep {
  double col, row, log_range;
};

// What matching this frame's edges against the older view needs, once a frame.
struct OverheadDetector::Epipolar {
  const View& older;
  const View& middle;
  Pose2 T_middle_now, T_map_base;
  Eigen::Matrix2d R;  ///< of T_older_now
  Eigen::Vector2d t;  ///< of T_older_now
  Eigen::Vector2d origin_xy;
  double log_near, log_far;
};

Expected<OverheadResult> OverheadDetector::Update(const cv::Mat& bgr, const Pose2& T_map_base,
                                                  double time) {
  const optics::TwoMirrorCameraConfig& config = camera_.config();
  if (bgr.type() != CV_8UC3 || bgr.cols != config.width || bgr.rows != config.height) {
    return Error::InvalidInput(
        fmt::format("overhead detection: the frame is {}x{} (type {}), the camera's is {}x{} BGR",
                    bgr.cols, bgr.rows, bgr.type(), config.width, config.height));
  }
  if (!std::isfinite(T_map_base.x) || !std::isfinite(T_map_base.y) ||
      !std::isfinite(T_map_base.yaw) || !std::isfinite(time)) {
    return Error::InvalidInput("overhead detection: the odometer pose or time is not finite");
  }
  ++frame_;
  OverheadResult result;
  View view = MakeView(bgr, T_map_base);
  const View* older = OlderView(T_map_base);
  const View* middle = nullptr;
  if (older) {
    result.baseline = (T_map_base.translation() - older->T_map_base.translation()).norm();
    middle = MiddleView(*older, result.baseline);
  }
  if (older && middle) MatchEdges(view, *older, *middle, T_map_base, time, result);
  ForgetStale(T_map_base, time);
  // Keep the views within max_baseline of this one (and this one).
  std::erase_if(views_, [&](const View& v) {
    return (T_map_base.translation() - v.T_map_base.translation()).norm() > options_.max_baseline;
  });
  views_.push_back(std::move(view));
  result.obstacles = Cluster(T_map_base);
  return result;
}

OverheadDetector::View OverheadDetector::MakeView(const cv::Mat& bgr,
                                                  const Pose2& T_map_base) const {
  // The grid's grey levels and their vertical gradient (0 where a neighbour is not seen).
  cv::Mat sampled;
  cv::remap(bgr, sampled, map_fixed_, map_fraction_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::Mat grey(rows_, cols_, CV_32F);
  for (int r = 0; r < rows_; ++r) {
    const cv::Vec3b* in = sampled.ptr<cv::Vec3b>(r);
    float* out = grey.ptr<float>(r);
    for (int c = 0; c < cols_; ++c) {
      out[c] = (static_cast<float>(in[c][0]) + in[c][1] + in[c][2]) / 3.0f;
    }
  }
  View view;
  view.T_map_base = T_map_base;
  view.gradient = cv::Mat(rows_, cols_, CV_32F, cv::Scalar(0.0f));
  for (int r = 2; r + 2 < rows_; ++r) {
    const float* up = grey.ptr<float>(r + 1);
    const float* down = grey.ptr<float>(r - 1);
    // Two rows of margin: the rim's and Mirror 2's outlines are edges of the camera, not the
    // scene, and bilinear sampling smears them one row into the grid.
    const std::uint8_t* v_up = valid_.ptr<std::uint8_t>(r + 2);
    const std::uint8_t* v_down = valid_.ptr<std::uint8_t>(r - 2);
    float* g = view.gradient.ptr<float>(r);
    for (int c = 0; c < cols_; ++c) {
      if (v_up[c] && v_down[c]) g[c] = up[c] - down[c];
    }
  }
  return view;
}

const OverheadDetector::View* OverheadDetector::OlderView(const Pose2& T_map_base) const {
  // The older view to match: the oldest kept (all are within max_baseline), at least
  // min_baseline back and not turned too far. The range's resolution grows with the baseline:
  // along an edge's ray ρ, the older elevation moves by tan e₂ · b / (ρ + b)² per m of ρ,
  // 0.07° per m at b = 0.7 m and 8 m, but 0.5° at b = 2 m and 5 m.
  const auto usable = [&](const View& v) {
    const double baseline = (T_map_base.translation() - v.T_map_base.translation()).norm();
    return baseline >= options_.min_baseline && baseline <= options_.max_baseline &&
           std::abs(WrapAngle(T_map_base.yaw - v.T_map_base.yaw)) <= options_.max_turn;
  };
  const auto oldest = std::find_if(views_.begin(), views_.end(), usable);
  if (oldest == views_.end()) return nullptr;
  // The newest view taken at that place (the views are oldest first, so those taken standing
  // there follow it).
  const Eigen::Vector2d place = oldest->T_map_base.translation();
  const View* older = &*oldest;
  for (auto next = std::next(oldest); next != views_.end(); ++next) {
    if ((next->T_map_base.translation() - place).norm() > options_.same_place) break;
    if (usable(*next)) older = &*next;
  }
  return older;
}

const OverheadDetector::View* OverheadDetector::MiddleView(const View& older,
                                                           double baseline) const {
  // A view between the two, nearest halfway: a match must show there too (three views agree),
  // which a wrong match along the older view's curve seldom does.
  const View* middle = nullptr;
  double best = 1e9;
  for (const View& v : views_) {
    const double from_older = (v.T_map_base.translation() - older.T_map_base.translation()).norm();
    const double off = std::abs(from_older - 0.5 * baseline);
    if (&v != &older && off < best) {
      best = off;
      middle = &v;
    }
  }
  return middle;
}

void OverheadDetector::MatchEdges(const View& view, const View& older, const View& middle,
                                  const Pose2& T_map_base, double time, OverheadResult& result) {
  // Edges now, each searched for along its epipolar curve in the older view.
  const Pose2 T_older_now = older.T_map_base.inverse() * T_map_base;
  const Epipolar e{older,
                   middle,
                   middle.T_map_base.inverse() * T_map_base,
                   T_map_base,
                   T_older_now.rotation(),
                   T_older_now.translation(),
                   origin_base_.head<2>(),
                   std::log(options_.near),
                   std::log(options_.far)};
  std::vector<CurveStep> curve;
  std::vector<float> score;
  for (int c = 0; c < cols_; ++c) {
    for (int r = 2; r + 2 < rows_; ++r) {
      const float g = view.gradient.at<float>(r, c);
      const float a = std::abs(g);
      if (a < options_.edge_threshold || a < std::abs(view.gradient.at<float>(r - 1, c)) ||
          a <= std::abs(view.gradient.at<float>(r + 1, c))) {
        continue;
      }
      ++result.edges;
      if (const std::optional<Eigen::Vector3d> point = MatchEdge(e, view, c, r, curve, score)) {
        points_.push_back({*point, time, frame_});
        ++result.triangulated;
      }
    }
  }
}

std::optional<Eigen::Vector3d> OverheadDetector::MatchEdge(const Epipolar& e, const View& view,
                                                           int c, int r,
                                                           std::vector<CurveStep>& curve,
                                                           std::vector<float>& score) const {
  constexpr int kCoarse = 24;
  constexpr double kCurveStep = 0.5;  // range samples; the curve is densified between them
  const double bearing = bearing0_ + c * options_.bearing_step;
  const float g = view.gradient.at<float>(r, c);
  const float a = std::abs(g);
  const float polarity = g > 0 ? 1.0f : -1.0f;  // the match must be the same kind of edge
  // Sub-row peak (parabola through |g| at r−1, r, r+1).
  const double gm = std::abs(view.gradient.at<float>(r - 1, c));
  const double gp = std::abs(view.gradient.at<float>(r + 1, c));
  const double denominator = gm - 2.0 * a + gp;
  const double sub = denominator < 0.0 ? 0.5 * (gm - gp) / denominator : 0.0;
  const double elevation = elevation0_ + (r + sub) * elevation_step_;
  const Eigen::Vector3d direction = BaseDirection(bearing, elevation);
  const Eigen::Vector2d horizontal = direction.head<2>() / direction.head<2>().norm();
  const double rise = std::tan(elevation);
  // The curve, densified to ≤ kCurveStep cell per step between coarse range samples (an
  // edge's response is ≈ 3 rows wide: the peak is interpolated below).
  const auto older_cell = [&](double log_range, CurveStep* step) {
    const double range = std::exp(log_range);
    const Eigen::Vector2d p_now = e.origin_xy + range * horizontal;
    step->log_range = log_range;
    return GridOfPoint(e.R * p_now + e.t, range * rise, &step->col, &step->row);
  };
  // Only the ranges that put the edge in the height band.
  const double lowest = std::max(
      e.log_near, std::log(std::max(1e-3, (options_.min_height - origin_base_.z()) / rise)));
  const double highest =
      std::min(e.log_far, std::log((options_.max_height - origin_base_.z()) / rise));
  if (!(highest > lowest)) return std::nullopt;
  curve.clear();
  CurveStep previous{};
  bool previous_ok = false;
  for (int k = 0; k <= kCoarse; ++k) {
    CurveStep s{};
    const bool ok = older_cell(highest + (lowest - highest) * k / kCoarse, &s);
    if (ok && previous_ok) {
      const double cells = std::max(std::abs(s.col - previous.col), std::abs(s.row - previous.row));
      const int n = std::max(1, static_cast<int>(std::ceil(cells / kCurveStep)));
      for (int i = 1; i <= n; ++i) {
        const double f = static_cast<double>(i) / n;
        curve.push_back({previous.col + f * (s.col - previous.col),
                         previous.row + f * (s.row - previous.row),
                         previous.log_range + f * (s.log_range - previous.log_range)});
      }
    } else if (ok) {
      curve.push_back(s);
    }
    previous = s;
    previous_ok = ok;
  }
  if (curve.size() < 3) return std::nullopt;
  // The best same-polarity response along the curve, and the best other peak.
  score.resize(curve.size());
  for (std::size_t i = 0; i < curve.size(); ++i) {
    score[i] = Bilinear(e.older.gradient, curve[i].col, curve[i].row) * polarity;
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < score.size(); ++i) {
    if (score[i] > score[best]) best = i;
  }
  if (best == 0 || best + 1 >= score.size()) return std::nullopt;
  if (score[best] < options_.match_ratio * a || score[best] * options_.match_ratio > a) {
    return std::nullopt;
  }
  float second = 0.0f;
  for (std::size_t i = 1; i + 1 < score.size(); ++i) {
    const bool peak = score[i] >= score[i - 1] && score[i] >= score[i + 1];
    // Another peak: more than 2 cells along the curve from the best.
    if (peak &&
        std::abs(curve[i].row - curve[best].row) + std::abs(curve[i].col - curve[best].col) > 2.0) {
      second = std::max(second, score[i]);
    }
  }
  if (second > options_.ambiguity_ratio * score[best]) return std::nullopt;
  const double sm = score[best - 1], s0 = score[best], sp = score[best + 1];
  const double curvature = sm - 2.0 * s0 + sp;
  const double shift = curvature < 0.0 ? 0.5 * (sm - sp) / curvature : 0.0;
  const double step_log = shift >= 0.0 ? curve[best + 1].log_range - curve[best].log_range
                                       : curve[best].log_range - curve[best - 1].log_range;
  const double range = std::exp(curve[best].log_range + shift * step_log);
  const double z = origin_base_.z() + range * rise;
  if (z < options_.min_height || z > options_.max_height) return std::nullopt;
  const Eigen::Vector2d base_xy = e.origin_xy + range * horizontal;
  double middle_col = 0.0, middle_row = 0.0;
  if (!GridOfPoint(e.T_middle_now * base_xy, range * rise, &middle_col, &middle_row) ||
      Bilinear(e.middle.gradient, middle_col, middle_row) * polarity < options_.match_ratio * a) {
    return std::nullopt;
  }
  const Eigen::Vector2d map_xy = e.T_map_base * base_xy;
  return Eigen::Vector3d(map_xy.x(), map_xy.y(), z);
}

void OverheadDetector::ForgetStale(const Pose2& T_map_base, double time) {
  // Forget what is behind, and what Mirror 1 still sees but no recent frame confirmed.
  const Pose2 T_base_map = T_map_base.inverse();
  std::erase_if(points_, [&](const OverheadPoint& p) {
    const Eigen::Vector2d xy = T_base_map * Eigen::Vector2d(p.p_map.x(), p.p_map.y());
    if (xy.x() < -options_.behind) return true;
    if (time - p.seen <= options_.refresh_time) return false;
    const double range = (xy - origin_base_.head<2>()).norm();
    double col = 0.0, row = 0.0;
    if (range < options_.near || range > options_.far ||
        !GridOfPoint(xy, p.p_map.z() - origin_base_.z(), &col, &row)) {
      return false;
    }
    // In view only where Mirror 1 sees the cell and the rows about it.
    const int c = static_cast<int>(std::lround(col)), r = static_cast<int>(std::lround(row));
    return valid_.at<std::uint8_t>(r - 1, c) && valid_.at<std::uint8_t>(r + 1, c);
  });
}

std::vector<OverheadObstacle> OverheadDetector::Cluster(const Pose2& T_map_base) const {
  std::vector<OverheadObstacle> obstacles;
  if (points_.empty()) return obstacles;
  // Connected components on a grid of cells cluster_gap / 2 wide (neighbours two cells away
  // are within the gap).
  const Pose2 T_base_map = T_map_base.inverse();
  const double cell = 0.5 * options_.cluster_gap;
  std::vector<Eigen::Vector3d> base(points_.size());
  std::unordered_map<std::int64_t, std::vector<int>> cells;
  const auto key = [](std::int64_t i, std::int64_t j) { return (i << 32) ^ (j & 0xffffffff); };
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const Eigen::Vector2d xy =
        T_base_map * Eigen::Vector2d(points_[k].p_map.x(), points_[k].p_map.y());
    base[k] = Eigen::Vector3d(xy.x(), xy.y(), points_[k].p_map.z());
    const auto i = static_cast<std::int64_t>(std::floor(xy.x() / cell));
    const auto j = static_cast<std::int64_t>(std::floor(xy.y() / cell));
    cells[key(i, j)].push_back(static_cast<int>(k));
  }
  std::vector<int> label(points_.size(), -1);
  int next_label = 0;
  for (std::size_t seed = 0; seed < points_.size(); ++seed) {
    if (label[seed] >= 0) continue;
    std::vector<int> members{static_cast<int>(seed)};
    label[seed] = next_label;
    for (std::size_t m = 0; m < members.size(); ++m) {
      const Eigen::Vector3d& p = base[static_cast<std::size_t>(members[m])];
      const auto i = static_cast<std::int64_t>(std::floor(p.x() / cell));
      const auto j = static_cast<std::int64_t>(std::floor(p.y() / cell));
      for (std::int64_t di = -2; di <= 2; ++di) {
        for (std::int64_t dj = -2; dj <= 2; ++dj) {
          const auto found = cells.find(key(i + di, j + dj));
          if (found == cells.end()) continue;
          for (const int other : found->second) {
            if (label[static_cast<std::size_t>(other)] >= 0) continue;
            if ((base[static_cast<std::size_t>(other)].head<2>() - p.head<2>()).norm() >
                options_.cluster_gap) {
              continue;
            }
            label[static_cast<std::size_t>(other)] = next_label;
            members.push_back(other);
          }
        }
      }
    }
    ++next_label;
    if (static_cast<int>(members.size()) < options_.min_points) continue;
    std::vector<int> frames;
    std::vector<double> xs, zs;
    OverheadObstacle o;
    o.y_right = 1e9;
    o.y_left = -1e9;
    o.bottom = 1e9;
    o.top = -1e9;
    double far_x = -1e9;
    for (const int m : members) {
      const Eigen::Vector3d& p = base[static_cast<std::size_t>(m)];
      frames.push_back(points_[static_cast<std::size_t>(m)].frame);
      xs.push_back(p.x());
      far_x = std::max(far_x, p.x());
      o.y_right = std::min(o.y_right, p.y());
      o.y_left = std::max(o.y_left, p.y());
      zs.push_back(p.z());
      o.top = std::max(o.top, p.z());
    }
    std::sort(frames.begin(), frames.end());
    o.frames = static_cast<int>(std::unique(frames.begin(), frames.end()) - frames.begin());
    if (o.frames < options_.min_frames) continue;
    o.points = static_cast<int>(members.size());
    o.nearest_distance = Percentile(xs, 0.1, PercentileRule::kLowerIndex);
    o.depth = std::max(0.0, Percentile(xs, 0.9, PercentileRule::kLowerIndex) - o.nearest_distance);
    // The lowest point: a low percentile (one wrong match is not the sign's underside).
    o.bottom = Percentile(zs, 0.05, PercentileRule::kLowerIndex);
    o.blocking = o.bottom < options_.person_height && o.y_right < options_.corridor_half_width &&
                 o.y_left > -options_.corridor_half_width;
    obstacles.push_back(o);
  }
  std::sort(obstacles.begin(), obstacles.end(),
            [](const OverheadObstacle& a, const OverheadObstacle& b) {
              return a.nearest_distance < b.nearest_distance;
            });
  return obstacles;
}

}  // namespace omniguide::vision
