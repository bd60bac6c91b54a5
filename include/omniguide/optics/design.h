// Design of the two-mirror omni-camera (thesis §3.2.2, Eq. 3.4–3.18).
//
// Inputs: the lens focal length f, the image radius r₁ at which Mirror 1's rim must appear,
// the ratio r₂/r₁ (the thesis assumes 1/2, Fig. 3.5), Mirror 2's rim radius x₂ and the
// baseline l_b = d₁ − d₂. Then, per mirror k:
//   d₂ = f x₂ / r₂                 (Eq. 3.5)       d₁ = d₂ + l_b,  x₁ = d₁ r₁ / f  (Eq. 3.4)
//   tan θ_k = x_k / d_k             (Eq. 3.9)       c_k = d_k / 2                   (Eq. 3.17)
//   b_k = c_k (1 − sin θ_k)/cos θ_k (Eq. 3.16/3.18, minus root: ERRATA 3)
//   a_k = √(c_k² − b_k²)            (Eq. 3.2)
// so each rim lies on its mirror's focal plane (x_k = a_k²/b_k, ERRATA 2).
#pragma once

#include <string>

#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::optics {

struct DesignOptions {
  double focal_length = 0.006;           ///< f (m); thesis: 6 mm
  double rim_image_radius = 0.0015916;   ///< r₁ (m on the sensor); thesis Table 3.1
  double radius_ratio = 0.5;             ///< r₂/r₁ in (0, 1); thesis: 1/2
  double mirror2_rim_radius = 0.013263;  ///< x₂ (m); thesis: tan θ₂ = 0.1326 at d₂ = 10 cm
  double baseline = 0.20;                ///< l_b = |O₁O₂| (m); thesis: 20 cm

  bool IsValid(std::string* error) const;
};

struct MirrorDesign {
  double a = 0, b = 0, c = 0;   ///< m
  double focus_distance = 0;    ///< d = 2c, focus to lens centre (m)
  double rim_radius = 0;        ///< x (m)
  double rim_image_radius = 0;  ///< on the sensor (m)
  double rim_half_angle = 0;    ///< θ with tan θ = x/d (rad), Eq. 3.9
  double elevation_min = 0;     ///< lowest elevation the mirror shows in the image (rad)
  double elevation_max = 0;     ///< highest (the rim, 0) (rad)
};

struct DesignSummary {
  DesignOptions options;
  MirrorDesign mirror1;
  MirrorDesign mirror2;
  /// Elevations (from O₁, for distant points) seen in both mirrors: [min, max] (rad).
  double stereo_elevation_min = 0;
  double stereo_elevation_max = 0;
};

Expected<DesignSummary> DesignTwoMirrorCamera(const DesignOptions& options);

/// A camera configuration for the designed mirrors on a sensor of `width`×`height` pixels of
/// `pixel_pitch` (m), principal point at the image centre, the default body and mount.
Expected<TwoMirrorCameraConfig> CameraConfigFromDesign(const DesignSummary& design,
                                                       double pixel_pitch, int width, int height);

}  // namespace omniguide::optics
