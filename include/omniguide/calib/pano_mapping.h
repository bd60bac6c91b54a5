// The thesis's pano-mapping calibration (§4.3 Purpose 3, Algorithm 4.2 as corrected by
// ERRATA 8 and 10): per mirror, an image centre, the radial map r = f_r(α) of degree 5
// (Eq. 4.11) fitted by QR on scaled abscissae, and an elevation table over image radius built
// by inverting f_r once per radius; azimuth is the image angle about the centre (rotational
// invariance). A landmark seen in both mirrors is located from its two elevations and the
// azimuth by the law of sines over the design's baseline (Eq. 3.12–3.15).
//
// The thesis takes the image centre as given (Purpose 1 puts the lens on the mirror axis).
// Here each mirror's centre is fitted with its f_r: the centre minimises the radial residuals
// r_i − f_r(α_i) together with the angular ones (image angle − landmark azimuth) × r_i, by
// Gauss–Newton over the two centre coordinates with f_r solved linearly at each step.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "omniguide/calib/landmark_rig.h"
#include "omniguide/core/expected.h"
#include "omniguide/fit/polynomial.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::calib {

struct PanoMappingOptions {
  int degree = 5;                    ///< Eq. 4.11
  double table_step_px = 0.25;       ///< radius step of the elevation table (ERRATA 10)
  bool fit_centre = true;            ///< false: the design's principal point (the thesis)
  int min_landmarks_per_mirror = 8;  ///< more than the degree + 1 coefficients + 2 centre
  /// The table reaches this share of the landmarks' elevation span beyond its ends.
  double range_margin = 0.08;
  bool IsValid(std::string* error) const;
};

/// One mirror's table.
struct MirrorPanoMapping {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< px
  fit::Polynomial f_r;                               ///< r (px) of α (rad), Eq. 4.11
  double elevation_min = 0.0, elevation_max = 0.0;   ///< rad: the fitted landmarks' range
  double radius_min = 0.0, radius_max = 0.0;         ///< px: f_r over that range
  double table_step_px = 0.25;
  std::vector<double> elevation_by_radius;  ///< α at radius_min + k·step (rad)
  int landmarks = 0;                        ///< used in the fit
  double rms_radial_px = 0.0;               ///< r_i − f_r(α_i)
  double rms_tangential_px = 0.0;           ///< r_i × (image angle − azimuth)
  double condition_number = 0.0;            ///< of the scaled design matrix

  /// α (rad) at an image radius (px) by linear interpolation in the table; nullopt outside
  /// the calibrated range.
  std::optional<double> ElevationAtRadius(double radius) const;
  /// Elevation of a pixel: ElevationAtRadius(|q − centre|).
  std::optional<double> Elevation(const Eigen::Vector2d& pixel) const;
  /// Azimuth θ = atan2(X, Y) of a pixel: its image angle about the centre.
  double Azimuth(const Eigen::Vector2d& pixel) const;
};

struct PanoMapping {
  std::array<MirrorPanoMapping, 2> mirror;  ///< [0] Mirror 1, [1] Mirror 2
  double baseline = 0.0;                    ///< m, the design's |O₁O₂|
  /// Locates a scene point (CCS, m) from its pixels in the two mirrors; nullopt outside a table
  /// or without positive disparity.
  std::optional<Eigen::Vector3d> Locate(const Eigen::Vector2d& pixel1,
                                        const Eigen::Vector2d& pixel2) const;
};

/// Builds a mirror's elevation table from its centre, f_r, elevation range and table step
/// (ERRATA 10: f_r inverted once per table radius); refused when f_r does not rise over the
/// range. FitPanoMapping calls it; so does the calibration.yaml reader.
Status BuildElevationTable(MirrorPanoMapping& mapping, const std::string& mirror_name);

/// Algorithm 4.2 on landmark detections. `design` gives the baseline, the foci the elevations
/// are measured from, and the first guess of the centre. Fails with the mirror and the count
/// when too few landmarks are seen, or when f_r is not monotonic over the landmarks' range.
Expected<PanoMapping> FitPanoMapping(const std::vector<LandmarkDetection>& detections,
                                     const optics::TwoMirrorCamera& design,
                                     const PanoMappingOptions& options = {});

/// Fig. 4.9: each pixel's elevation as red saturation (stronger red: higher elevation), per
/// mirror's table (Mirror 2 inside its rim, Mirror 1 outside), black where no table applies.
/// 8-bit BGR of the camera's image size.
cv::Mat RenderElevationImage(const PanoMapping& mapping, int width, int height);

}  // namespace omniguide::calib
