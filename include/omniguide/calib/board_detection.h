// Checkerboard corners found in each mirror's view of a two-mirror frame.
//
// OpenCV's finders need a view that is close to perspective: on the whole omni frame the
// classic finder finds nothing and the sector finder mixes the two mirrors' views
// (CheckerboardSceneTest). So each mirror's region is unwarped through the *design* camera
// into pinhole views around the axis, `cv::findChessboardCorners` runs on each, and the
// corners found are mapped back through the same design camera. The mapping there and back is
// one function, so a corner lands where it is in the frame however far the camera as built is
// from its design (that only bends the view's straight lines a little). `cv::cornerSubPix`
// then refines each corner on the frame itself, with a window a fraction of the local square.
//
// A board's inner corners are numbered as `sim::Checkerboard::InnerCorners` numbers them: row
// by row, (col·s, row·s, 0) for col in 1…squares_x−1, row in 1…squares_y−1. A view's finder
// cannot tell a board from itself turned half a turn; each sighting is numbered the way that
// agrees with the other mirror's sighting of the same board (their poses from the design's
// rays then agree), so both mirrors' corners of one board share one pose in a fit.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::calib {

/// A checkerboard's layout: squares across and down, and the square's side.
struct BoardLayout {
  int squares_x = 9, squares_y = 7;  ///< the simulator's default board (sim::Checkerboard)
  double square = 0.06;              ///< m
  int inner_x() const { return squares_x - 1; }
  int inner_y() const { return squares_y - 1; }
  int corner_count() const { return inner_x() * inner_y(); }
  /// The inner corners in the board frame (m, z = 0), row by row.
  std::vector<Eigen::Vector3d> InnerCorners() const;
  /// 3–30 squares each way, not square (a square board's finder ordering is ambiguous by a
  /// quarter turn), a side in (0, 1] m.
  bool IsValid(std::string* error) const;
};

/// Parses "9x7x0.06" (squares across × down × side in m); errors name `flag`.
Expected<BoardLayout> ParseBoardLayout(const std::string& text, const std::string& flag);

/// One board in one frame: its corners' pixels in each mirror (nullopt: not seen there).
struct BoardSighting {
  int frame = 0;                                                     ///< the caller's frame number
  std::array<std::vector<std::optional<Eigen::Vector2d>>, 2> pixel;  ///< [mirror][corner]
  int corners_seen(int mirror) const;
};

/// T_cam_board from the design's rays of a sighting's corners in one mirror (pixels[i] is
/// corners[i], nullopt: not seen), the view point at the mirror's focus; nullopt for fewer
/// than 4 corners or a degenerate layout. The first guess of a board's pose.
std::optional<Eigen::Isometry3d> BoardPoseFromDesign(
    const optics::TwoMirrorCamera& design, optics::MirrorId mirror,
    const std::vector<Eigen::Vector3d>& corners,
    const std::vector<std::optional<Eigen::Vector2d>>& pixels);

/// Boards posed at T_cam_board as `camera` (usually as built) images their corners, each pixel
/// with Gaussian noise of `pixel_sigma` px per axis (fixed `seed`), one sighting per pose: a
/// checkerboard session without the rendering and the finder. A corner a mirror does not show
/// has no pixel there.
std::vector<BoardSighting> ProjectBoardsExactly(const optics::TwoMirrorCamera& camera,
                                                const BoardLayout& layout,
                                                const std::vector<Eigen::Isometry3d>& T_cam_board,
                                                double pixel_sigma, std::uint64_t seed);

struct BoardDetectionOptions {
  /// The pinhole views: one every `view_azimuth_step` of azimuth, `view_horizontal_fov` wide,
  /// spanning the mirror's visible elevations from `lowest_elevation` up (below it Mirror 2
  /// sees the camera's own stand). A board narrower than fov − step is whole in some view.
  double view_azimuth_step = 0.5236;    ///< rad (30°)
  double view_horizontal_fov = 1.3963;  ///< rad (80°)
  double lowest_elevation = -1.0472;    ///< rad (−60°)
  /// The views sample the frame at its finest resolution over the band (px per rad), and at
  /// least at this: Mirror 2 images at half Mirror 1's scale (≈ 280 against 580 px/rad), and
  /// there a 6 cm square 1.4 m out came to 12 px and the finder missed half its boards; at 400
  /// px/rad it is 17 px and it finds them all. Mirror 1 is not resampled finer than it is.
  double min_view_resolution = 400.0;  ///< px per rad
  /// cornerSubPix's half window as a share of the local square side (px) in the frame, at
  /// least 2 px. A corner that moves farther than the half window is dropped (the refinement
  /// found another corner or a rim).
  double subpixel_window_share = 0.35;
  /// Corners whose window reaches within this of a mirror's rim image are dropped (px).
  double rim_margin_px = 3.0;
  int max_boards_per_view = 4;
  bool IsValid(std::string* error) const;
};

/// The frame's views, built once for a camera design and reused for every frame.
class BoardDetector {
 public:
  static Expected<BoardDetector> Create(const optics::TwoMirrorCamera& design,
                                        const BoardLayout& layout,
                                        const BoardDetectionOptions& options = {});
  /// The boards in one frame (BGR or grey, the design's size). Nothing found is not an error.
  Expected<std::vector<BoardSighting>> Detect(const cv::Mat& frame, int frame_number = 0) const;
  int view_count() const { return static_cast<int>(views_.size()); }
  /// View k unwarped from a frame (a figure, and the tests' look at what the finder sees).
  cv::Mat Unwarp(const cv::Mat& frame, int view) const;

  struct View {
    optics::MirrorId mirror = optics::MirrorId::kMirror1;
    Eigen::Matrix3d R_cam_view = Eigen::Matrix3d::Identity();  ///< columns: view x, y, z
    double focal_px = 0.0;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    cv::Mat map_x, map_y;  ///< CV_32F: the frame pixel each view pixel samples (−1: none)
  };

 private:
  BoardDetector(optics::TwoMirrorCamera design, BoardLayout layout, BoardDetectionOptions options,
                std::vector<View> views)
      : design_(std::move(design)), layout_(layout), options_(options), views_(std::move(views)) {}
  optics::TwoMirrorCamera design_;
  BoardLayout layout_;
  BoardDetectionOptions options_;
  std::vector<View> views_;
};

}  // namespace omniguide::calib
