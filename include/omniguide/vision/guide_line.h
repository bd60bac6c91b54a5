// The curb guide line by single-image stereo (thesis §5.3.4–5.3.5, Alg. 5.3, Alg. 5.4,
// Eq. 5.11–5.12), in two variants that share the windows, the colour rules and the line fit:
//
// - kRadial (default, see docs/perception.md for the measurements that chose it): along each
//   azimuth θ both mirrors see the same vertical plane through the optical axis (rotational
//   invariance), so the sidewalk→curb transition found outward along the radial line in
//   Mirror 1 and in Mirror 2 is the same physical point, the foot of the curb's side face.
//   Colours are sampled bilinearly and the transition interpolated to a fraction of a pixel.
// - kWindow (Alg. 5.3 as printed): classify every pixel of W_small (Mirror 2) and W_big
//   (Mirror 1), clean the curb mask with opening, closing and connected components, take per
//   row of W_small the curb pixel nearest the sidewalk as a guide-line feature F_g (Step 2),
//   and its correspondence on the same azimuth in W_big (Steps 3–4).
//
// Windows are ground rectangles in the base frame (m) turned into angles and pixels by the
// camera model (vision/windows.h) — never pixel rectangles. Each pair is triangulated
// (Eq. 3.12–3.15), moved into the base frame by the mount and fitted by Alg. 5.4 (ERRATA 12).
// The lateral window gives γ and d; the frontal window says whether a curb lies ahead
// (a corner, Alg. 5.5's turning point).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "omniguide/core/curb_side.h"
#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/vision/colour.h"
#include "omniguide/vision/windows.h"

namespace omniguide::vision {

enum class GuideLineMethod { kRadial, kWindow };

/// The colour rules: a guide-line point is where sidewalk (Method 2) gives way to curb colour
/// (Method 1). Requiring the curb's own colour keeps a disguised curb, the road or planting
/// from being reported as the guide line.
struct CurbColours {
  SidewalkColourModel sidewalk;
  HueSaturationBand curb;
  bool IsCurb(const Hsi& colour) const {
    return curb.Contains(colour) && !sidewalk.IsSidewalk(colour);
  }
};

/// The colour rules' verdicts per 24-bit BGR colour, each worked out (HSI, Eq. 5.10) the
/// first time the colour is met and looked up after that: the same verdicts, exactly, and
/// after the first frames nearly every sample of a scan is a lookup instead of an HSI
/// conversion (a sidewalk's colours recur frame after frame). 16 MiB of address space, of
/// which the OS backs only the pages of colours met. For one CurbColours; safe to use from
/// several threads at once.
class CurbColourMemo {
 public:
  CurbColourMemo();
  CurbColourMemo(const CurbColourMemo&) = delete;
  CurbColourMemo& operator=(const CurbColourMemo&) = delete;
  static constexpr std::uint8_t kSidewalk = 2, kCurb = 4;
  /// kSidewalk: Mahalanobis distance below the threshold (Method 2); kCurb: IsCurb.
  std::uint8_t Verdict(const cv::Vec3b& bgr, const CurbColours& colours) const;

 private:
  struct Free {
    void operator()(std::uint8_t* p) const;
  };
  std::unique_ptr<std::uint8_t, Free> table_;  ///< bit 0: known
};

struct GuideLineOptions {
  GuideLineMethod method = GuideLineMethod::kRadial;
  CurbSide curb_side = CurbSide::kRight;  ///< which side of the base frame the curb lies on
  // The lateral window: ground on the curb side (base frame, m). Its near edge sits inside the
  // shipped mount's stereo coverage from the side (0.69 m, docs/camera.md).
  double band_near = 0.45;  ///< m from the axle line to the curb side: where the band starts
  double band_far = 2.5;    ///< m: where it ends
  double band_back = -1.0;  ///< m along base x: the band's extent behind …
  double band_front = 1.4;  ///< … and ahead of the axle
  // The frontal window: ground ahead (a corner's curb across the path). Starts beyond the
  // stereo coverage ahead (1.30 m).
  double front_near = 1.35;       ///< m ahead of the axle
  double front_far = 3.0;         ///< m
  double front_half_width = 0.5;  ///< m either side of the heading (less than the distance
                                  ///< kept to the lateral curb, so it stays out)
  /// A line ahead must cross the heading at more than this angle (rad) to be a corner.
  double front_min_crossing = 0.7;
  int azimuth_samples = 64;        ///< radial lines across the lateral window (kRadial)
  int front_azimuth_samples = 32;  ///< radial lines across the frontal window
  double radial_step_px = 1.0;     ///< px between samples along a radial line
  int min_sidewalk_run = 4;        ///< sidewalk samples needed before a transition counts
  int min_curb_run = 3;            ///< curb-coloured samples needed after it
  double max_height_error = 0.08;  ///< m: triangulated points further from the ground are dropped
  int min_points = 5;              ///< pairs needed to report a line
  double window_margin = 0.15;     ///< m: points this far outside a window's ground are dropped
  // kWindow clean-up (Alg. 5.3 Step 1 with §5.3.4 item 2).
  int morphology_kernel_px = 3;          ///< opening then closing, square kernel
  double min_component_fraction = 0.02;  ///< curb components smaller than this × the window's
                                         ///< curb pixels are noise
  bool IsValid(std::string* error) const;
};

struct GuideLinePoint {
  Eigen::Vector2d pixel1, pixel2;  ///< the transition in Mirror 1 and Mirror 2 (sub-pixel)
  Eigen::Vector3d base;            ///< triangulated, base frame (m)
};

struct LineMeasurement {
  bool found = false;
  std::string reason;     ///< why not, when !found
  double gamma = 0.0;     ///< rad: the line's direction relative to the heading (Eq. 5.11)
  double distance = 0.0;  ///< m: from the axle centre to the line (Eq. 5.12)
  std::vector<GuideLinePoint> points;  ///< all triangulated transitions
  std::vector<Eigen::Vector2d> kept;   ///< R' of Alg. 5.4 (base xy)
};

struct GuideLineResult : LineMeasurement {
  /// The frontal window: a curb across the path ahead (a corner).
  bool ahead = false;
  double ahead_distance = 0.0;  ///< m along the heading to that line, when `ahead`
  LineMeasurement front;
  /// kWindow only: the cleaned curb masks of W_big and W_small (for figures).
  std::array<cv::Mat, 2> curb_masks;
};

/// The windows (ground rectangles) the options describe.
GroundRectangle LateralGround(const GuideLineOptions& options);
GroundRectangle FrontalGround(const GuideLineOptions& options);

/// Detects the guide line in an 8-bit BGR frame of `camera` (any size the camera model says).
/// Never throws; a frame that is empty, of the wrong size or shows no curb gives found = false
/// with a reason. With `memo` (made for `colours`) the colour verdicts are looked up there:
/// the same result.
GuideLineResult DetectGuideLine(const cv::Mat& bgr, const optics::TwoMirrorCamera& camera,
                                const CurbColours& colours, const GuideLineOptions& options,
                                const CurbColourMemo* memo = nullptr);

/// Marks on `reads` (CV_8UC1, the camera's image size) every pixel DetectGuideLine can read
/// with these options: its scans and windows depend on the camera and options alone.
void MarkGuideLineReads(const optics::TwoMirrorCamera& camera, const GuideLineOptions& options,
                        cv::Mat& reads);

}  // namespace omniguide::vision
