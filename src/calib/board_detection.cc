#include "omniguide/calib/board_detection.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "omniguide/calib/board_pose.h"
#include "omniguide/calib/landmark_rig.h"
#include "omniguide/core/units.h"

namespace omniguide::calib {
namespace {

using optics::MirrorId;

// Far enough out that a design camera's single viewpoint makes it any distance (m).
constexpr double kViewDepth = 5.0;
// The step (rad) over which the frame's local resolution is measured.
constexpr double kResolutionStep = 0.005;
constexpr double kFinderGreyLevel = 128.0;  // what a view shows where its mirror shows nothing
// How much of a board around its inner corners is painted out before looking again (squares):
// the outer row of squares and the white margin beyond.
constexpr double kPaintOutSquares = 1.6;

Eigen::Vector3d Direction(double elevation, double azimuth) {
  return {std::cos(elevation) * std::sin(azimuth), std::cos(elevation) * std::cos(azimuth),
          std::sin(elevation)};
}

std::optional<Eigen::Vector2d> FramePixelOfViewPixel(const optics::TwoMirrorCamera& design,
                                                     const BoardDetector::View& view,
                                                     const Eigen::Vector2d& pixel) {
  const Eigen::Vector3d ray =
      view.R_cam_view * Eigen::Vector3d((pixel.x() - view.centre.x()) / view.focal_px,
                                        (pixel.y() - view.centre.y()) / view.focal_px, 1.0);
  return design.Project(design.focus(view.mirror) + kViewDepth * ray.normalized(), view.mirror);
}

// One board found in one view, corners numbered as the finder returned them.
struct Found {
  std::vector<std::optional<Eigen::Vector2d>> pixel;  // frame px
  double off_centre = 0.0;                            // rad from the view's axis
};

Eigen::Vector2d MeanOf(const std::vector<std::optional<Eigen::Vector2d>>& pixels) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const auto& p : pixels) {
    if (p) {
      sum += *p;
      ++n;
    }
  }
  return n > 0 ? Eigen::Vector2d(sum / n) : Eigen::Vector2d::Constant(NAN);
}

// The corner numbering turned half a turn: corner i is corner N − 1 − i.
std::vector<std::optional<Eigen::Vector2d>> Reversed(
    std::vector<std::optional<Eigen::Vector2d>> pixels) {
  std::reverse(pixels.begin(), pixels.end());
  return pixels;
}

double RotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace

std::optional<Eigen::Isometry3d> BoardPoseFromDesign(
    const optics::TwoMirrorCamera& design, MirrorId mirror,
    const std::vector<Eigen::Vector3d>& corners,
    const std::vector<std::optional<Eigen::Vector2d>>& pixels) {
  std::vector<Eigen::Vector3d> board, rays;
  for (std::size_t i = 0; i < pixels.size() && i < corners.size(); ++i) {
    if (!pixels[i] || !pixels[i]->allFinite()) continue;
    const std::optional<optics::MirrorRay> ray = design.BackProject(*pixels[i], mirror);
    if (!ray) continue;
    board.push_back(corners[i]);
    rays.push_back(ray->direction);
  }
  std::optional<Eigen::Isometry3d> pose = BoardPoseFromRays(board, rays);
  if (pose) pose->pretranslate(design.focus(mirror));
  return pose;
}

std::vector<Eigen::Vector3d> BoardLayout::InnerCorners() const {
  std::vector<Eigen::Vector3d> corners;
  for (int row = 1; row < squares_y; ++row) {
    for (int col = 1; col < squares_x; ++col) corners.emplace_back(col * square, row * square, 0.0);
  }
  return corners;
}

bool BoardLayout::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (squares_x < 3 || squares_y < 3 || squares_x > 30 || squares_y > 30)
    return fail("a board has 3 to 30 squares each way");
  if (squares_x == squares_y)
    return fail("a square board's corners can be numbered four ways: use one of n x m squares");
  if (!(square > 0.0) || square > 1.0) return fail("a square's side must be in (0, 1] m");
  return true;
}

Expected<BoardLayout> ParseBoardLayout(const std::string& text, const std::string& flag) {
  BoardLayout layout;
  char x1 = 0, x2 = 0;
  char rest = 0;
  const int n = std::sscanf(text.c_str(), "%d%c%d%c%lf%c", &layout.squares_x, &x1,
                            &layout.squares_y, &x2, &layout.square, &rest);
  if (n != 5 || x1 != 'x' || x2 != 'x') {
    return Error::InvalidInput(flag + " must be SQUARES_XxSQUARES_YxSIDE_M (e.g. 9x7x0.06), got '" +
                               text + "'");
  }
  std::string reason;
  if (!layout.IsValid(&reason)) return Error::InvalidInput(flag + ": " + reason);
  return layout;
}

int BoardSighting::corners_seen(int mirror) const {
  return static_cast<int>(std::count_if(pixel[mirror].begin(), pixel[mirror].end(),
                                        [](const auto& p) { return p.has_value(); }));
}

std::vector<BoardSighting> ProjectBoardsExactly(const optics::TwoMirrorCamera& camera,
                                                const BoardLayout& layout,
                                                const std::vector<Eigen::Isometry3d>& T_cam_board,
                                                double pixel_sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const std::vector<Eigen::Vector3d> corners = layout.InnerCorners();
  std::vector<BoardSighting> sightings;
  for (std::size_t b = 0; b < T_cam_board.size(); ++b) {
    BoardSighting s;
    s.frame = static_cast<int>(b);
    for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
      std::vector<std::optional<Eigen::Vector2d>>& pixels = s.pixel[MirrorIndex(id)];
      for (const Eigen::Vector3d& corner : corners) {
        // The noise is drawn whether or not the corner is seen (as DetectLandmarksExactly).
        // v's draw first, then u's: the order GCC gave the two constructor arguments (C++
        // leaves it unspecified; Clang went left to right), kept so seeded runs are unchanged.
        const double noise_v = noise(rng);
        const Eigen::Vector2d e(noise(rng), noise_v);
        const std::optional<Eigen::Vector2d> q =
            camera.Project(T_cam_board[b] * corner, id, optics::ProjectionMethod::kExactReflection);
        pixels.push_back(q ? std::optional<Eigen::Vector2d>(*q + pixel_sigma * e) : std::nullopt);
      }
    }
    sightings.push_back(std::move(s));
  }
  return sightings;
}

bool BoardDetectionOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(view_horizontal_fov > 0.2 && view_horizontal_fov < 2.6))
    return fail("the views' field of view must be in (0.2, 2.6) rad");
  if (!(view_azimuth_step > 0.0 && view_azimuth_step < view_horizontal_fov))
    return fail("the views' azimuth step must be > 0 and below their field of view");
  if (!(lowest_elevation > -kPi / 2.0 && lowest_elevation < 0.5))
    return fail("the views' lowest elevation must be in (-pi/2, 0.5) rad");
  if (!(min_view_resolution >= 0.0 && min_view_resolution <= 5000.0))
    return fail("the views' minimum resolution must be in [0, 5000] px/rad");
  if (!(subpixel_window_share > 0.05 && subpixel_window_share < 0.5))
    return fail("the sub-pixel window share must be in (0.05, 0.5)");
  if (!(rim_margin_px >= 0.0) || rim_margin_px > 50.0)
    return fail("the rim margin must be in [0, 50] px");
  if (max_boards_per_view < 1 || max_boards_per_view > 16)
    return fail("boards per view must be in [1, 16]");
  return true;
}

Expected<BoardDetector> BoardDetector::Create(const optics::TwoMirrorCamera& camera,
                                              const BoardLayout& layout,
                                              const BoardDetectionOptions& options) {
  std::string reason;
  if (!layout.IsValid(&reason)) return Error::InvalidInput("board: " + reason);
  if (!options.IsValid(&reason)) return Error::InvalidInput("board detection: " + reason);
  const optics::TwoMirrorCamera design = camera.Nominal();
  std::vector<View> views;
  for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
    const auto [band_low, band_high] = design.visible_elevation_range(id);
    const double low = std::max(band_low, options.lowest_elevation), high = band_high;
    if (!(high > low)) continue;
    const double mid = 0.5 * (low + high);
    const double vertical_fov = std::min(high - low, options.view_horizontal_fov);
    // The frame's finest resolution over the band (px per rad of arc, radially and round):
    // the views lose none of it.
    const Eigen::Vector3d o = design.focus(id);
    const auto pixel_at = [&](double e, double a) {
      return design.Project(o + kViewDepth * Direction(e, a), id);
    };
    constexpr int kBandSamples = 9;
    double finest = 0.0;
    for (int k = 0; k < kBandSamples; ++k) {
      const double e = low + (high - low) * (k + 0.5) / kBandSamples;
      const auto r0 = pixel_at(e - kResolutionStep, 0.0), r1 = pixel_at(e + kResolutionStep, 0.0);
      const auto t0 = pixel_at(e, -kResolutionStep), t1 = pixel_at(e, kResolutionStep);
      if (!r0 || !r1 || !t0 || !t1) continue;
      finest = std::max({finest, (*r1 - *r0).norm() / (2.0 * kResolutionStep),
                         (*t1 - *t0).norm() / (2.0 * kResolutionStep * std::cos(e))});
    }
    if (!(finest > 0.0)) {
      return Error::Runtime(std::string(kMirrorKeys[MirrorIndex(id)]) +
                            ": its band is not imaged; cannot build its views");
    }
    const double focal = std::max(finest, options.min_view_resolution);
    const int width =
        static_cast<int>(std::ceil(2.0 * focal * std::tan(0.5 * options.view_horizontal_fov)));
    const int height = static_cast<int>(std::ceil(2.0 * focal * std::tan(0.5 * vertical_fov)));
    const int count = static_cast<int>(std::ceil(2.0 * kPi / options.view_azimuth_step - 1e-9));
    for (int k = 0; k < count; ++k) {
      View view;
      view.mirror = id;
      view.focal_px = focal;
      view.centre = Eigen::Vector2d(0.5 * (width - 1), 0.5 * (height - 1));
      const Eigen::Vector3d z = Direction(mid, k * 2.0 * kPi / count);
      const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d y = (-up + up.dot(z) * z).normalized();  // image down: the axis's −z
      view.R_cam_view.col(0) = y.cross(z);
      view.R_cam_view.col(1) = y;
      view.R_cam_view.col(2) = z;
      view.map_x.create(height, width, CV_32F);
      view.map_y.create(height, width, CV_32F);
      for (int v = 0; v < height; ++v) {
        auto* mx = view.map_x.ptr<float>(v);
        auto* my = view.map_y.ptr<float>(v);
        for (int u = 0; u < width; ++u) {
          const std::optional<Eigen::Vector2d> q = FramePixelOfViewPixel(design, view, {u, v});
          mx[u] = q ? static_cast<float>(q->x()) : -1.0f;
          my[u] = q ? static_cast<float>(q->y()) : -1.0f;
        }
      }
      views.push_back(std::move(view));
    }
  }
  return BoardDetector(design, layout, options, std::move(views));
}

cv::Mat BoardDetector::Unwarp(const cv::Mat& frame, int view) const {
  cv::Mat grey = frame;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  cv::Mat out;
  cv::remap(grey, out, views_[view].map_x, views_[view].map_y, cv::INTER_LINEAR,
            cv::BORDER_CONSTANT, cv::Scalar(kFinderGreyLevel));
  return out;
}

namespace {

using Boards = std::array<std::vector<Found>, 2>;  // per mirror

// What Detect's steps share.
struct BoardFrame {
  const optics::TwoMirrorCamera& design;
  const BoardLayout& layout;
  const BoardDetectionOptions& options;
  int index(int col, int row) const { return row * layout.inner_x() + col; }
};

// The finder on one unwarped view, as often as it finds a board there: each board found is
// painted out (its inner corners' quad grown by the outer squares and margin) and the view
// searched again, since a view can hold more than one board.
void FindInView(const BoardFrame& b, const BoardDetector::View& view, cv::Mat image,
                Boards& found) {
  const cv::Size pattern(b.layout.inner_x(), b.layout.inner_y());
  const int n = b.layout.corner_count();
  for (int attempt = 0; attempt < b.options.max_boards_per_view; ++attempt) {
    std::vector<cv::Point2f> view_corners;
    if (!cv::findChessboardCorners(image, pattern, view_corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE |
                                       cv::CALIB_CB_FAST_CHECK)) {
      break;
    }
    Found f;
    Eigen::Vector2d mean_view = Eigen::Vector2d::Zero();
    for (const cv::Point2f& c : view_corners) {
      f.pixel.push_back(FramePixelOfViewPixel(b.design, view, {c.x, c.y}));
      mean_view += Eigen::Vector2d(c.x, c.y) / n;
    }
    f.off_centre = std::atan((mean_view - view.centre).norm() / view.focal_px);
    found[MirrorIndex(view.mirror)].push_back(std::move(f));
    const auto at = [&](int col, int row) {
      const cv::Point2f& c = view_corners[b.index(col, row)];
      return Eigen::Vector2d(c.x, c.y);
    };
    const int cx = b.layout.inner_x() - 1, cy = b.layout.inner_y() - 1;
    std::vector<cv::Point> quad;
    for (const auto& [col, row] : {std::pair{0, 0}, {cx, 0}, {cx, cy}, {0, cy}}) {
      const Eigen::Vector2d along_x = (at(cx - col, row) - at(col, row)) / cx;
      const Eigen::Vector2d along_y = (at(col, cy - row) - at(col, row)) / cy;
      const Eigen::Vector2d outer = at(col, row) - kPaintOutSquares * (along_x + along_y);
      quad.emplace_back(static_cast<int>(std::lround(outer.x())),
                        static_cast<int>(std::lround(outer.y())));
    }
    cv::fillConvexPoly(image, quad, cv::Scalar(kFinderGreyLevel));
  }
}

// One board seen in two neighbouring views is one board: keep the view it is nearer the
// middle of (the least stretched).
void DropDuplicates(Boards& found) {
  for (auto& list : found) {
    std::sort(list.begin(), list.end(),
              [](const Found& a, const Found& b) { return a.off_centre < b.off_centre; });
    std::vector<Found> kept;
    for (Found& f : list) {
      const Eigen::Vector2d mean = MeanOf(f.pixel);
      const bool duplicate = std::any_of(kept.begin(), kept.end(), [&](const Found& g) {
        // Within a quarter of the board's own extent in the frame.
        const Eigen::Vector2d a = MeanOf(g.pixel);
        double extent = 0.0;
        for (const auto& p : g.pixel) {
          if (p) extent = std::max(extent, (*p - a).norm());
        }
        return (mean - a).norm() < 0.5 * extent;
      });
      if (!duplicate) kept.push_back(std::move(f));
    }
    list = std::move(kept);
  }
}

// Sub-pixel corners on the frame itself, each with a window a share of its local square,
// kept where the window stays inside its mirror's ring and the frame.
void RefineCorners(const BoardFrame& b, const cv::Mat& grey, Boards& found) {
  const int width = b.design.config().width, height = b.design.config().height;
  const double rim1 = b.design.rim_image_radius_px(MirrorId::kMirror1);
  const double rim2 = b.design.rim_image_radius_px(MirrorId::kMirror2);
  for (int m = 0; m < 2; ++m) {
    for (Found& f : found[m]) {
      std::vector<std::optional<Eigen::Vector2d>> refined(b.layout.corner_count());
      for (int row = 0; row < b.layout.inner_y(); ++row) {
        for (int col = 0; col < b.layout.inner_x(); ++col) {
          const std::optional<Eigen::Vector2d>& p = f.pixel[b.index(col, row)];
          if (!p) continue;
          double side = std::numeric_limits<double>::infinity();
          for (const auto& [dc, dr] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
            const int c = col + dc, r = row + dr;
            if (c < 0 || r < 0 || c >= b.layout.inner_x() || r >= b.layout.inner_y()) continue;
            if (const auto& q = f.pixel[b.index(c, r)]) side = std::min(side, (*q - *p).norm());
          }
          if (!std::isfinite(side)) continue;
          const int half =
              std::max(2, static_cast<int>(std::lround(b.options.subpixel_window_share * side)));
          const double radius = (*p - b.design.principal_point()).norm();
          const double reach = half + b.options.rim_margin_px;
          const bool inside =
              m == 0 ? radius > rim2 + reach && radius < rim1 - reach : radius < rim2 - reach;
          if (!inside || p->x() < reach || p->y() < reach || p->x() > width - 1 - reach ||
              p->y() > height - 1 - reach) {
            continue;
          }
          std::vector<cv::Point2f> point = {
              cv::Point2f(static_cast<float>(p->x()), static_cast<float>(p->y()))};
          cv::cornerSubPix(
              grey, point, cv::Size(half, half), cv::Size(-1, -1),
              cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
          const Eigen::Vector2d q(point[0].x, point[0].y);
          if (q.allFinite() && (q - *p).norm() <= half) refined[b.index(col, row)] = q;
        }
      }
      f.pixel = std::move(refined);
    }
  }
}

// Each Mirror 2 board paired with the Mirror 1 board at its place, numbered the same way.
std::vector<BoardSighting> PairMirrors(const BoardFrame& b, const Boards& found, int frame_number) {
  const std::vector<Eigen::Vector3d> corners = b.layout.InnerCorners();
  const int n = b.layout.corner_count();
  const double board_extent = b.layout.square * std::hypot(b.layout.squares_x, b.layout.squares_y);
  // Board centres: the same point whichever way a view numbered the corners.
  const Eigen::Vector3d centre(0.5 * b.layout.squares_x * b.layout.square,
                               0.5 * b.layout.squares_y * b.layout.square, 0.0);
  std::vector<std::optional<Eigen::Isometry3d>> pose1;
  for (const Found& f : found[0]) {
    pose1.push_back(BoardPoseFromDesign(b.design, MirrorId::kMirror1, corners, f.pixel));
  }
  std::vector<BoardSighting> sightings;
  for (const Found& f : found[0]) {
    BoardSighting s;
    s.frame = frame_number;
    s.pixel[0] = f.pixel;
    s.pixel[1].assign(n, std::nullopt);
    sightings.push_back(std::move(s));
  }
  std::vector<bool> paired(found[0].size(), false);
  for (const Found& f : found[1]) {
    const std::optional<Eigen::Isometry3d> as_found =
        BoardPoseFromDesign(b.design, MirrorId::kMirror2, corners, f.pixel);
    const std::vector<std::optional<Eigen::Vector2d>> turned = Reversed(f.pixel);
    const std::optional<Eigen::Isometry3d> as_turned =
        BoardPoseFromDesign(b.design, MirrorId::kMirror2, corners, turned);
    int best = -1;
    double best_distance = 0.5 * board_extent;
    for (std::size_t j = 0; j < found[0].size(); ++j) {
      if (paired[j] || !pose1[j] || !as_found) continue;
      const double d = (*pose1[j] * centre - *as_found * centre).norm();
      if (d < best_distance) {
        best = static_cast<int>(j);
        best_distance = d;
      }
    }
    if (best < 0) {
      BoardSighting s;
      s.frame = frame_number;
      s.pixel[0].assign(n, std::nullopt);
      s.pixel[1] = f.pixel;
      sightings.push_back(std::move(s));
      continue;
    }
    paired[best] = true;
    const bool turn = as_turned && RotationAngle(pose1[best]->linear(), as_turned->linear()) <
                                       RotationAngle(pose1[best]->linear(), as_found->linear());
    sightings[best].pixel[1] = turn ? turned : f.pixel;
  }
  return sightings;
}

}  // namespace

Expected<std::vector<BoardSighting>> BoardDetector::Detect(const cv::Mat& frame,
                                                           int frame_number) const {
  const int width = design_.config().width, height = design_.config().height;
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3) ||
      frame.cols != width || frame.rows != height) {
    return Error::InvalidInput("a checkerboard frame must be 8-bit grey or BGR " +
                               std::to_string(width) + "x" + std::to_string(height) + ", got " +
                               std::to_string(frame.cols) + "x" + std::to_string(frame.rows));
  }
  cv::Mat grey = frame;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  const BoardFrame b{design_, layout_, options_};
  Boards found;
  for (int k = 0; k < view_count(); ++k) FindInView(b, views_[k], Unwarp(grey, k), found);
  DropDuplicates(found);
  RefineCorners(b, grey, found);
  return PairMirrors(b, found, frame_number);
}

}  // namespace omniguide::calib
