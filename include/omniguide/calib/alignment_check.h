// The thesis's alignment checks (§4.3, Purposes 1–2), measured instead of eyeballed.
//
// Purpose 1 (the lens on the mirrors' axis): in one image, the circles of Mirror 1's rim
// (against the enclosure), Mirror 2's rim (where the two views meet) and the lens's own
// reflection (the camera body, the dark disc at Mirror 2's centre) are found along radial
// lines from the design's image centre and fitted; their centres coincide on an aligned
// camera. Mirror 1's rim off the lens's reflection is a mirror off the lens axis: Mirror 1
// (7.3 px/mm) or Mirror 2, which carries the reflection with it (its rim and the disc stay
// concentric to 1.4 px/mm, and its shift moves the disc ≈ 20 px/mm against Mirror 1's rim).
// The millimetres are given as a Mirror 1 shift; the invariance test below sizes Mirror 2's.
//
// Purpose 2 (the mirrors parallel, rotational invariance): a scene point's images in the two
// mirrors lie on one radial line of an aligned camera. From landmarks seen in both mirrors,
// the angular residual between the two image directions, per azimuth; a tilt or a lateral
// offset of one mirror makes it vary once per turn. Its amplitude, divided by what a 1° tilt
// (or a 1 mm shift) of Mirror 2 gives on the design, is the implied tilt (or shift).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "omniguide/calib/landmark_rig.h"
#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::calib {

struct ImageCircle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< px
  double radius = 0.0;                               ///< px
  double rms_px = 0.0;                               ///< edge points about the circle
  int points = 0;                                    ///< edge points kept
  double centre_sigma_px = 0.0;                      ///< ≈ rms / √(points / 2)
};

struct AlignmentCheckOptions {
  int azimuths = 360;  ///< radial lines
  /// Half-width of the edge search about each design rim, as a share of its radius: 0.08 is
  /// ≈ 1 mm of Mirror 2 off the axis (22 px) or 6 mm of Mirror 1. Past it the scene's own
  /// edges compete with the rim's, and a wider search finds them instead.
  double search_share = 0.08;
  /// An offset or an implied misalignment is flagged beyond this many standard deviations of
  /// its own measurement.
  double flag_sigmas = 3.0;
  bool IsValid(std::string* error) const;
};

struct RadialResidual {
  double azimuth = 0.0;   ///< rad (the Mirror 1 image direction)
  double residual = 0.0;  ///< rad: Mirror 2's image direction minus Mirror 1's
};

struct AlignmentReport {
  // Purpose 1.
  ImageCircle rim1, rim2, lens;
  Eigen::Vector2d lens_to_rim1_px = Eigen::Vector2d::Zero(),
                  lens_to_rim2_px = Eigen::Vector2d::Zero();
  double rim1_offset_mm = 0.0;  ///< the lens-to-rim offset as Mirror 1's lateral shift (mm)
  double rim2_offset_mm = 0.0;  ///< … as Mirror 2's lateral shift (mm)
  bool rim1_flagged = false, rim2_flagged = false;
  // Purpose 2.
  std::vector<RadialResidual> residuals;
  double residual_rms = 0.0;             ///< rad
  double once_per_turn_amplitude = 0.0;  ///< rad, of residual(θ) ≈ a + b cos θ + c sin θ
  double amplitude_sigma = 0.0;          ///< rad
  double implied_tilt_deg = 0.0;         ///< if Mirror 2's tilt alone made it
  double implied_lateral_mm = 0.0;       ///< if Mirror 2's lateral shift alone made it
  bool invariance_flagged = false;
};

/// Runs both checks: Purpose 1 on `image` (8-bit BGR of the design's size), Purpose 2 on the
/// detections that both mirrors saw. `design` gives the circles' expected places and the
/// conversions to mm and degrees. Fails on a frame of another size or when a circle or the
/// invariance fit has too few points.
Expected<AlignmentReport> CheckAlignment(const cv::Mat& image,
                                         const optics::TwoMirrorCamera& design,
                                         const std::vector<LandmarkDetection>& detections,
                                         const AlignmentCheckOptions& options = {});

}  // namespace omniguide::calib
