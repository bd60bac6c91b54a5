// The curb guide line by single-image stereo, radial variant (thesis §5.3.4–5.3.5, Alg. 5.3
// read along radial lines, Alg. 5.4, Eq. 5.11–5.12).
//
// The window is a band of ground on the curb side, given in the base frame (metres), turned
// into image azimuths and, per mirror, radius ranges by the camera model — no pixel windows.
// Along each azimuth θ both mirrors see the same vertical plane through the optical axis
// (rotational invariance), so the sidewalk→curb transition found outward along the radial
// line in Mirror 1 and in Mirror 2 is the same physical point: the foot of the curb's side
// face. Each pair is triangulated (Eq. 3.12–3.15), moved to the base frame by the mount, and
// the points are fitted with Alg. 5.4 (orthogonal fit, ERRATA 12).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/vision/colour.h"

namespace omniguide::vision {

struct GuideLineOptions {
  bool curb_on_right = true;  ///< which side of the base frame the curb band lies on
  double band_near = 0.45;    ///< m from the axle to the curb side: where the band starts
  double band_far = 2.5;      ///< m: where it ends
  double band_back = -1.0;    ///< m along base x: the band's extent behind …
  double band_front = 1.4;    ///< … and ahead of the axle
  int azimuth_samples = 64;   ///< radial lines across the band
  double radial_step_px = 0.5;
  int min_sidewalk_run = 4;        ///< sidewalk samples needed before a transition counts
  double max_height_error = 0.08;  ///< m: triangulated points further from the ground are dropped
  int min_points = 5;              ///< pairs needed to report a line
  bool IsValid(std::string* error) const;
};

struct GuideLinePoint {
  Eigen::Vector2d pixel1, pixel2;  ///< the transition in Mirror 1 and Mirror 2 (sub-pixel)
  Eigen::Vector3d base;            ///< triangulated, base frame (m)
};

struct GuideLineResult {
  bool found = false;
  std::string reason;     ///< why not, when !found
  double gamma = 0.0;     ///< rad: the line's direction relative to the heading (Eq. 5.11)
  double distance = 0.0;  ///< m: from the axle centre to the line (Eq. 5.12)
  std::vector<GuideLinePoint> points;  ///< all triangulated transitions
  std::vector<Eigen::Vector2d> kept;   ///< R' of Alg. 5.4 (base xy)
};

/// Detects the guide line in an 8-bit BGR frame of `camera` (any size the camera model says).
GuideLineResult DetectGuideLine(const cv::Mat& bgr, const optics::TwoMirrorCamera& camera,
                                const SidewalkColourModel& sidewalk,
                                const GuideLineOptions& options);

}  // namespace omniguide::vision
