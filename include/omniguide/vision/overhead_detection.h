// Overhanging obstacles (a sign board or a branch 1.2–2.0 m above the sidewalk) by
// motion stereo on Mirror 1. The two-mirror stereo band ahead tops out near the camera's
// height (0.74 m at 2 m, 1.38 m at 5 m: docs/obstacles.md), so a sign the robot fits under and
// its person does not is never seen by both mirrors. Mirror 1 alone sees it from ≈ 5 m out
// (its rim's focal plane rises forward at tan 12°), and the robot drives toward it: two Mirror
// 1 views a known baseline apart (the odometer) triangulate its edges as the two views of a
// moving camera do. The thesis has no such stage; it is this product's addition.
//
// Each frame, the part of Mirror 1 that looks ahead above the horizon is resampled on a grid
// of base-frame bearing × elevation from O₁ (through the camera model: no pixel windows). A
// horizontal edge (the sign's underside against what is behind it) at elevation e₂ now and e₁
// a baseline b back lies, for a straight drive, at horizontal range ρ = b tan e₁ / (tan e₂ −
// tan e₁) from O₁, height z = z(O₁) + ρ tan e₂. The search runs along the edge's epipolar
// curve in the older view (the full planar motion between the two odometer poses, not only
// the straight part). Points in the person's height band are kept in the odometer's frame,
// because the robot drives under Mirror 1's view of them ≈ 5 m before it reaches them, and
// are reported as obstacles (nearest distance, lateral extent, lowest and highest point) in
// the current base frame.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "omniguide/core/expected.h"
#include "omniguide/core/pose.h"
#include "omniguide/core/units.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::vision {

struct OverheadDetectionOptions {
  /// m of horizontal range from O₁ in which edges are triangulated: from where Mirror 1
  /// still sees the band's top (2.2 m at 7.8 m, 1.2 m at 3.0 m) out to where the range's σ
  /// grows past a few cm.
  double near = 3.0, far = 10.0;
  /// m above the sidewalk: the heights looked at. Overhangs the person must not walk into
  /// are 1.2–2.0 m up, and the person is 2.0 m tall; the margins are the height's
  /// error. (What stands on the sidewalk is the two-mirror stereo's: its foot is seen there.)
  double min_height = 1.1, max_height = 2.2;
  /// m either side of the axis covered at `near` (the grid's bearing span): the sidewalk's
  /// width, so a sign's far end is measured too.
  double half_width = 2.0;
  /// rad between grid columns: 2.6 cm across at 6 m.
  double bearing_step = DegToRad(0.25);
  /// px of Mirror 1's image between grid rows (finer than a pixel: the edge is interpolated).
  double row_step_px = 0.5;
  /// Grey levels (0–255, sum of channels / 3) between rows two apart that make an edge.
  double edge_threshold = 12.0;
  /// The older edge's response must be within these ratios of the newer one's.
  double match_ratio = 0.6;
  /// A second match along the epipolar curve this close to the best one (ratio) makes the
  /// edge ambiguous: it is not triangulated.
  double ambiguity_ratio = 0.85;
  /// m between the two views matched (the baseline: the longest kept, up to max_baseline),
  /// and the most the robot turned between them (rad).
  double min_baseline = 1.0, max_baseline = 2.5;
  double max_turn = DegToRad(15.0);
  /// m: views this close to the older view chosen were taken standing at its place; of
  /// those, the newest is matched. What stood in front of the camera while the robot waited
  /// there (a road-works barrier, a passer-by) may have gone since, and the oldest view
  /// would still show it: the sign behind a barrier was never triangulated.
  double same_place = 0.02;
  /// Points within cluster_gap (m, horizontally) of each other are one obstacle, reported
  /// once `min_points` from at least `min_frames` frames agree.
  double cluster_gap = 0.35;
  int min_points = 8, min_frames = 3;
  /// A point is forgotten once behind the axle by this much (m), or, while Mirror 1 still
  /// sees where it is, when no frame has confirmed it for `refresh_time` s (it moved away).
  double behind = 1.0, refresh_time = 1.5;
  /// m above the sidewalk below which an obstacle stops the person (the guided person, 2.0 m)
  /// and m either side of the axis the robot and person sweep (as ObstacleDetectionOptions).
  double person_height = 2.0, corridor_half_width = 0.35;
  bool IsValid(std::string* error) const;
};

/// An overhead obstacle in the current base frame.
struct OverheadObstacle {
  double nearest_distance = 0.0;       ///< m ahead of the axle, the nearest point (10th percentile)
  double depth = 0.0;                  ///< m, the points' extent along x
  double y_right = 0.0, y_left = 0.0;  ///< m, lateral extent
  double bottom = 0.0, top = 0.0;      ///< m above the sidewalk, lowest and highest point seen
  int points = 0, frames = 0;
  /// Lower than the person and overlapping the corridor.
  bool blocking = false;
};

struct OverheadResult {
  std::vector<OverheadObstacle> obstacles;
  int edges = 0;          ///< this frame's edges in the grid
  int triangulated = 0;   ///< of them, triangulated into the height band this frame
  double baseline = 0.0;  ///< m to the older view matched (0: none far enough back yet)
};

/// One triangulated edge point (exposed for tests and figures).
struct OverheadPoint {
  Eigen::Vector3d p_map = Eigen::Vector3d::Zero();  ///< in the map frame (z up, m)
  double seen = 0.0;                                ///< s, the newest frame that confirmed it
  int frame = 0;
};

class OverheadDetector {
 public:
  /// Precomputes the grid's pixels in Mirror 1 (the camera is fixed).
  static Expected<OverheadDetector> Create(const optics::TwoMirrorCamera& camera,
                                           const OverheadDetectionOptions& options = {});

  /// Adds a frame taken at T_map_base (time in s) and returns the obstacles known now. The map
  /// frame is any frame fixed to the ground the caller keeps (the guide's: the taught route's,
  /// by the odometer model's estimate). Fails on a frame of the wrong size or type or a non-finite
  /// pose.
  Expected<OverheadResult> Update(const cv::Mat& bgr, const Pose2& T_map_base, double time);
  /// Forgets the views kept for matching, not the points: they are out of date (the guide
  /// calls it when a blocked wait ends, its views showing the blocker). Triangulation starts
  /// again once the robot has moved min_baseline.
  void ForgetViews();
  /// Forgets everything (a new run).
  void Reset();
  int views() const { return static_cast<int>(views_.size()); }

  const OverheadDetectionOptions& options() const { return options_; }
  /// Marks on `reads` (CV_8UC1, the camera's image size) the pixels Update reads: the bilinear
  /// footprints of its grid's pixels.
  void MarkReads(cv::Mat& reads) const;
  const std::vector<OverheadPoint>& points() const { return points_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }

 private:
  OverheadDetector(const optics::TwoMirrorCamera& camera, const OverheadDetectionOptions& options)
      : camera_(camera), options_(options) {}
  struct View {
    Pose2 T_map_base;
    cv::Mat gradient;  ///< CV_32F rows × cols: grey(r+1) − grey(r−1), 0 where invalid
  };
  /// Grid coordinates (fractional col, row) of a base-frame direction from O₁; false outside.
  bool GridOf(const Eigen::Vector3d& direction_base, double* col, double* row) const;
  /// The same for a point at `xy` (base frame, m) `rise` m above O₁.
  bool GridOfPoint(const Eigen::Vector2d& xy, double rise, double* col, double* row) const {
    return GridOf({xy.x() - origin_base_.x(), xy.y() - origin_base_.y(), rise}, col, row);
  }
  std::vector<OverheadObstacle> Cluster(const Pose2& T_map_base) const;
  // Update's steps: this frame's view, the older and middle views to match against, the edges
  // matched along their epipolar curves, and forgetting what is behind or unconfirmed.
  struct Epipolar;   // one frame's matching context (overhead_detection.cc)
  struct CurveStep;  // a point of an edge's epipolar curve in the older view
  View MakeView(const cv::Mat& bgr, const Pose2& T_map_base) const;
  const View* OlderView(const Pose2& T_map_base) const;
  const View* MiddleView(const View& older, double baseline) const;
  void MatchEdges(const View& view, const View& older, const View& middle, const Pose2& T_map_base,
                  double time, OverheadResult& result);
  std::optional<Eigen::Vector3d> MatchEdge(const Epipolar& e, const View& view, int c, int r,
                                           std::vector<CurveStep>& curve,
                                           std::vector<float>& score) const;
  void ForgetStale(const Pose2& T_map_base, double time);

  optics::TwoMirrorCamera camera_;
  OverheadDetectionOptions options_;
  Eigen::Vector3d origin_base_ = Eigen::Vector3d::Zero();  ///< O₁ in the base frame
  double bearing0_ = 0.0, elevation0_ = 0.0, elevation_step_ = 0.0;
  int rows_ = 0, cols_ = 0;
  cv::Mat map_x_, map_y_;             ///< CV_32F: the Mirror 1 pixel of each grid cell
  cv::Mat map_fixed_, map_fraction_;  ///< the same as remap's fixed-point maps
  cv::Mat valid_;                     ///< CV_8U: the cell is seen through Mirror 1
  std::vector<View> views_;
  std::vector<OverheadPoint> points_;
  int frame_ = 0;
};

}  // namespace omniguide::vision
