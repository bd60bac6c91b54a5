// Obstacles ahead from one omni image (thesis §6.2.2 and Alg. 6.4 Steps
// 1–3): in the frontal region of both mirrors, pixels that are not sidewalk by the learnt
// colour model (Method 2, Eq. 5.9–5.10, as the teach phase trains it), scanned outward along
// each CCS azimuth (the radial lines of Alg. 5.3, along which both mirrors image the same
// vertical-in-CCS plane): the first run of obstacle pixels met from the ground is the
// obstacle's bottom outline, where it gives way to the background again its top outline. The
// bottom (and top) of the same azimuth in the two mirrors correspond, and triangulate (Eq.
// 3.12–3.15) to the outline points MeasureObstacle (Eq. 6.1–6.2 as corrected) turns into D₀,
// DEPTH, HEIGHT and the lateral extent, in the base frame.
//
// The frontal region is not a pixel rectangle (§6.2.2's W_small and W_big fit one image size):
// it is the sidewalk strip `near`…`far` m ahead, each azimuth's scan starting where its rays
// meet that ground, derived through the camera model. Where a mirror's scan runs out before
// the obstacle's top (the stereo band's top, docs/obstacles.md), the height is a lower bound.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "omniguide/core/curb_side.h"
#include "omniguide/core/expected.h"
#include "omniguide/core/pose.h"
#include "omniguide/core/units.h"
#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/vision/colour.h"
#include "omniguide/vision/obstacle_measure.h"

namespace omniguide::vision {

struct ObstacleDetectionOptions {
  /// m ahead of the axle: the ground band in which an obstacle's foot is looked for. Stereo
  /// sees the ground from 1.4 m (docs/obstacles.md), so the near end is there.
  double near = 1.25, far = 3.5;
  /// rad of CCS azimuth between scans: 2 cm across at 3.5 m.
  double azimuth_step = 0.02 / 3.5;
  /// px between samples along a scan.
  double sample_step_px = 0.75;
  /// Samples in a row that start an obstacle run (not sidewalk) and that end it (not the
  /// obstacle's colour any more).
  int run_start = 3, run_end = 3;
  /// The obstacle's colour is its first samples' hue and saturation (faces differ in
  /// shading, not chromaticity): a sample is still the obstacle within these of it (hue only
  /// where both are saturated beyond chromatic_saturation) and within shading_ratio of its
  /// intensity.
  double saturation_tolerance = 0.15, chromatic_saturation = 0.15;
  double hue_tolerance = DegToRad(25.0), shading_ratio = 2.5;
  /// m inside the strip's edges where a foot may be (the curb's and the far edge's own
  /// colours are not obstacles).
  double edge_margin = 0.15;
  /// Neighbouring scans whose bottom points are within this range of each other (m) belong
  /// to one obstacle, and an obstacle needs `min_scans` of them.
  /// (A side face seen nearly edge-on recedes fast from scan to scan, so the gap is wide.)
  double group_gap = 1.0;
  int min_scans = 4;
  /// D₀ is this percentile of the feet's distances (the nearest face, robust to one foot).
  double nearest_percentile = 0.1;
  /// A sample is paving when the sidewalk model says so (hue and saturation, Eq. 5.10) and its
  /// intensity is within these ratios of the paving's this frame: a grey bin on grey paving
  /// differs only in brightness. Paving joints are 0.72 of the paving; a shadow (≈ 0.3) is
  /// not paving, and measures flat.
  double dark_ratio = 0.55, bright_ratio = 1.8;
  /// A scan's top counts where it lies above its foot, less than top_consistency (m) nearer
  /// or to either side of it and less than max_depth behind it.
  double top_consistency = 0.15, max_depth = 1.5;
  /// 1-σ pixel noise for the outline points' covariances (px).
  double pixel_sigma = 0.5;
  /// m either side of the robot's axis that the robot and the person behind it sweep (the
  /// robot's 0.21 m half-width and a walker's shoulders, 0.25 m, plus margin).
  double corridor_half_width = 0.35;
  ObstacleMeasureOptions measure;
  bool IsValid(std::string* error) const;
};

/// What ObstacleMemory keeps of earlier frames' feet (the extent of a box turned
/// away from the robot). A box taller than the camera that is turned hides its receding back
/// corner from near by: no foot and no top of this frame shows it. From farther out the side
/// face that ends in that corner faced the robot, and its feet were seen.
struct ObstacleMemoryOptions {
  /// s: feet older than this are forgotten, hidden or not. And when the detector was not run
  /// for longer than max_gap (avoiding, turning), the memory starts afresh.
  double max_age = 4.0, max_gap = 0.5;
  /// m: a remembered foot is hidden behind an obstacle seen now when it lies at an azimuth the
  /// obstacle spans, at least `behind` (the feet's scatter) and at most `max_depth` farther
  /// from the camera's axis than that azimuth's foot now.
  double behind = 0.03, max_depth = 1.5;
  /// rad beyond the obstacle's first and last scans that still count as its span: two scans
  /// (ObstacleDetectionOptions::azimuth_step), as the side face about to go hidden shows.
  double azimuth_margin = 2.0 * 0.02 / 3.5;
  bool IsValid(std::string* error) const;
};

/// The sidewalk colour model (Eq. 5.10 on hue and saturation) tabulated over BGR at 6 bits a
/// channel (the decision of each 4-level cell at its centre), so the per-cycle scans read a
/// table instead of converting every sample to HSI. Built once after calibration (≈ 15 ms).
class PavingColours {
 public:
  static PavingColours Build(const SidewalkColourModel& sidewalk);
  bool IsSidewalk(const cv::Vec3b& bgr) const {
    return table_[(bgr[0] >> 2) << 12 | (bgr[1] >> 2) << 6 | (bgr[2] >> 2)] != 0;
  }

 private:
  std::vector<std::uint8_t> table_;
};

/// The sidewalk ahead in the base frame: its two edges as lines y = lateral + slope·x (m),
/// right (negative y) and left. From the guide line and the sidewalk's width at guide time.
struct SidewalkStrip {
  double right = -1.0, left = 2.0;  ///< m, at x = 0
  double slope = 0.0;               ///< tan of the edges' angle to the heading
  double RightAt(double x) const { return right + slope * x; }
  double LeftAt(double x) const { return left + slope * x; }
};

/// The strip as the robot knows it: the curb's edge from the guide line (Eq. 5.11–5.12:
/// direction γ relative to the heading, distance d from the axle), or, without one,
/// `curb_distance` straight along the heading; the other edge `width` beyond the curb's.
SidewalkStrip StripFromGuideLine(bool found, double gamma, double distance, CurbSide curb_side,
                                 double curb_distance, double width);

/// Whether a measured obstacle blocks the corridor ±half_width m about the robot's axis that
/// the robot and its person sweep: not flat, and its extent overlapping the corridor.
inline bool BlocksCorridor(const ObstacleMeasurement& m, double half_width) {
  return !m.flat && m.y_right <= half_width && m.y_left >= -half_width;
}

/// One scan's outline in both mirrors.
struct OutlineScan {
  double azimuth = 0.0;  ///< CCS (rad)
  Eigen::Vector2d bottom_pixel[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  Eigen::Vector2d top_pixel[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  bool top_open = false;                    ///< a scan ran out before the top
  std::optional<OutlinePoint> bottom, top;  ///< triangulated, base frame
};

struct DetectedObstacle {
  std::vector<OutlineScan> scans;
  ObstacleMeasurement measurement;
  /// The top was not seen in stereo: HEIGHT is a lower bound (m), from the highest point
  /// both mirrors still saw at the obstacle's distance.
  bool height_open = false;
  /// Not flat and overlapping the corridor the robot and its person sweep.
  bool blocking = false;
  /// Feet of earlier frames that this obstacle hides now, counted into its extent
  /// (ObstacleMemory; 0 from Detect alone).
  int remembered_feet = 0;
};

struct ObstacleDetectionResult {
  std::vector<DetectedObstacle> obstacles;
  int scans_with_outline = 0;  ///< scans where both mirrors had a bottom
};

class ObstacleDetector {
 public:
  /// Precomputes each azimuth's sample path in both mirrors (the camera is fixed).
  static Expected<ObstacleDetector> Create(const optics::TwoMirrorCamera& camera,
                                           const ObstacleDetectionOptions& options = {});

  /// Fails on a frame of the wrong size or type.
  Expected<ObstacleDetectionResult> Detect(const cv::Mat& bgr, const PavingColours& paving,
                                           const SidewalkStrip& strip) const;
  const ObstacleDetectionOptions& options() const { return options_; }
  const optics::TwoMirrorCamera& camera() const { return camera_; }
  /// Marks on `reads` (CV_8UC1, the camera's image size) the pixels Detect reads: its scans'.
  void MarkReads(cv::Mat& reads) const;

  struct Sample {
    cv::Point2f pixel;
    int offset = 0;  ///< of the nearest pixel in a row-major frame of the camera's size
    Eigen::Vector2d ground = Eigen::Vector2d::Zero();  ///< base frame, where the ray meets z = 0
    bool meets_ground = false;
  };
  struct Scan {
    double azimuth = 0.0;
    std::vector<Sample> samples[2];  ///< per mirror, elevation rising
  };

 private:
  ObstacleDetector(const optics::TwoMirrorCamera& camera, const ObstacleDetectionOptions& options)
      : camera_(camera), options_(options) {}
  optics::TwoMirrorCamera camera_;
  ObstacleDetectionOptions options_;
  std::vector<Scan> scans_;
};

/// Feet seen in earlier frames, kept in the odometer frame while an obstacle seen now hides
/// them, and counted into that obstacle's lateral extent. A foot that is neither seen again
/// nor hidden is forgotten: it was never there (a mismatch) or has moved (a pedestrian), so
/// what is remembered is only ever what the robot cannot check from where it stands.
class ObstacleMemory {
 public:
  static Expected<ObstacleMemory> Create(const ObstacleDetector& detector,
                                         const ObstacleMemoryOptions& options = {});
  /// `result` was detected at `T_map_base` at `time` (s): widens each of its obstacles by
  /// the remembered feet it hides (and marks it blocking if that makes it overlap the
  /// corridor), then remembers its feet and those. Fails on a non-finite pose or time.
  Status Update(const Pose2& T_map_base, double time, ObstacleDetectionResult* result);
  std::size_t size() const { return feet_.size(); }

 private:
  ObstacleMemory(const Pose3& T_base_cam, double corridor_half_width,
                 const ObstacleMemoryOptions& options)
      : T_cam_base_(T_base_cam.inverse()),
        corridor_half_width_(corridor_half_width),
        options_(options) {}
  struct Foot {
    Eigen::Vector2d p_map;  ///< m, map frame, on the ground
    double seen = 0.0;      ///< s, when a frame last showed it
  };
  Pose3 T_cam_base_;
  double corridor_half_width_;
  ObstacleMemoryOptions options_;
  std::vector<Foot> feet_;
  double last_update_ = 0.0;
  bool any_update_ = false;
};

}  // namespace omniguide::vision
