// Exposure control (thesis §5.3.2): Algorithm 5.1 finds the exposure that gives the base
// image's intensity by bisection over [E_min, E_max], recording (intensity, exposure) pairs;
// the line f_exp(I) = a·I + b is fitted to them (Eq. 5.3–5.5); each cycle then moves the
// exposure toward the base intensity (Eq. 5.6–5.7).
//
// Deviation from the printed per-cycle update (reason in the issue note): Eq. 5.7 with the
// calibration slope m = a converges as (1 − g)ⁿ after the light changes by a factor g (21 %
// off after 3 cycles at g = 0.4). A sensor's intensity is proportional to exposure above its
// dark level, so we take the slope of the line through the current (I_now, E_now) and f_exp's
// dark-level intercept I₀ = −b/a: m = E_now / (I_now − I₀). With m = a (no light change) this
// is Eq. 5.7 exactly; after a change it reaches the base in one cycle unless clipped.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::vision {

struct ExposureOptions {
  double exposure_min = 0.05;  ///< the camera's range (relative exposure)
  double exposure_max = 8.0;
  /// Alg. 5.1 Step 1 stops when the bracket is this fraction of the range (the thesis's
  /// "< 1" of its camera's exposure units).
  double bisection_tolerance = 1.0 / 1024.0;
  int max_bisection_steps = 40;
  bool IsValid(std::string* error) const;
};

/// Mean intensity (I = (R + G + B)/3 in [0, 255]) of the pixels under `mask` (all if empty).
/// Fails on an empty image or an empty mask.
Expected<double> MeanIntensity(const cv::Mat& bgr, const cv::Mat& mask = cv::Mat());

struct ExposureCalibration {
  double base_intensity = 0.0;                     ///< I_base (0–255)
  double exposure = 1.0;                           ///< E_exp found by Alg. 5.1
  std::vector<std::pair<double, double>> samples;  ///< recorded (I, E), Step 4
  double slope = 0.0;                              ///< a of f_exp (exposure per level)
  double intercept = 0.0;                          ///< b of f_exp
  double dark_intensity() const { return slope != 0.0 ? -intercept / slope : 0.0; }
};

class ExposureController {
 public:
  /// `measure(E)` sets exposure E, takes a frame and returns its intensity where perception
  /// looks. Runs Alg. 5.1 toward `base_intensity`.
  static Expected<ExposureController> Calibrate(
      const std::function<Expected<double>(double)>& measure, double base_intensity,
      const ExposureOptions& options);

  /// One cycle (Eq. 5.7 with the slope above): the next exposure, clamped to the range.
  double Update(double exposure_now, double intensity_now) const;

  const ExposureCalibration& calibration() const { return calibration_; }

 private:
  ExposureCalibration calibration_;
  ExposureOptions options_;
};

}  // namespace omniguide::vision
