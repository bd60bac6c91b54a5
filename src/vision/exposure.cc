#include "omniguide/vision/exposure.h"

#include <algorithm>
#include <cmath>

#include "omniguide/fit/polynomial.h"

namespace omniguide::vision {

bool ExposureOptions::IsValid(std::string* error) const {
  if (!(exposure_min > 0.0 && exposure_max > exposure_min && std::isfinite(exposure_max))) {
    if (error) *error = "exposure range must satisfy 0 < min < max";
    return false;
  }
  if (!(bisection_tolerance > 0.0 && bisection_tolerance < 1.0) || max_bisection_steps < 2) {
    if (error) *error = "bisection tolerance must be in (0, 1) and steps >= 2";
    return false;
  }
  return true;
}

Expected<double> MeanIntensity(const cv::Mat& bgr, const cv::Mat& mask) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    return Error::InvalidInput("expected an 8-bit BGR image");
  if (!mask.empty() && (mask.size() != bgr.size() || mask.type() != CV_8UC1)) {
    return Error::InvalidInput("intensity mask must be 8-bit and the image's size");
  }
  if (!mask.empty() && cv::countNonZero(mask) == 0)
    return Error::InvalidInput("intensity mask is empty");
  const cv::Scalar mean = cv::mean(bgr, mask);
  return (mean[0] + mean[1] + mean[2]) / 3.0;
}

Expected<ExposureController> ExposureController::Calibrate(
    const std::function<Expected<double>(double)>& measure, double base_intensity,
    const ExposureOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  if (!(base_intensity > 0.0 && base_intensity < 255.0)) {
    return Error::InvalidInput("base intensity must be in (0, 255)");
  }
  ExposureController controller;
  controller.options_ = options;
  ExposureCalibration& c = controller.calibration_;
  c.base_intensity = base_intensity;
  double lo = options.exposure_min, hi = options.exposure_max;
  const double tolerance = options.bisection_tolerance * (hi - lo);
  for (int step = 0; step < options.max_bisection_steps; ++step) {
    const double exposure = 0.5 * (lo + hi);  // Step 2
    Expected<double> intensity = measure(exposure);
    if (!intensity) return intensity.error();
    c.samples.emplace_back(*intensity, exposure);  // Step 4
    c.exposure = exposure;
    if (*intensity < base_intensity) {  // Step 3
      lo = exposure;
    } else {
      hi = exposure;
    }
    if (hi - lo < tolerance) break;  // Step 1
  }
  // Step 6: f_exp(I) = a I + b, fitted where it is used: over the samples within ±50 % of
  // the base intensity. The early bisection steps sit at the range's extremes, where many
  // pixels clip and the mean intensity is no longer linear in the exposure.
  std::vector<double> x, y;
  for (const auto& [intensity, exposure] : c.samples) {
    if (intensity > 0.5 * base_intensity && intensity < std::min(254.0, 1.5 * base_intensity)) {
      x.push_back(intensity);
      y.push_back(exposure);
    }
  }
  fit::PolynomialFitOptions line;
  line.degree = 1;
  Expected<fit::PolynomialFitSummary> fitted = fit::FitPolynomial(x, y, line);
  if (!fitted) {
    return Error::Runtime("exposure calibration: too few unclipped samples to fit f_exp (" +
                          fitted.error().message + ")");
  }
  c.intercept = fitted->polynomial.coefficients[0];
  c.slope = fitted->polynomial.coefficients[1];
  if (!(c.slope > 0.0))
    return Error::Runtime("exposure calibration: intensity does not grow with exposure");
  return controller;
}

double ExposureController::Update(double exposure_now, double intensity_now) const {
  const ExposureCalibration& c = calibration_;
  const double above_dark = intensity_now - c.dark_intensity();
  // Slope of the sensor line through the current point (see the header); the calibration
  // slope when the current point is degenerate (at or below the dark level).
  const double slope = above_dark > 1.0 ? exposure_now / above_dark : c.slope;
  const double next = exposure_now + (c.base_intensity - intensity_now) * slope;  // Eq. 5.7
  return std::clamp(next, options_.exposure_min, options_.exposure_max);
}

}  // namespace omniguide::vision
