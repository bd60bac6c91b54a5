// Odometer drift model (thesis §4.2, Algorithm 4.1): the Pioneer drifts to the left on a
// straight move, by a deviation y that grows with the move distance x; Table 4.1 measured it
// three times at x = 30.5·N cm, N = 1…17, and a 2nd-degree polynomial fits it (ERRATA 7:
// y = 4.090e-5 x² + 9.589e-3 x − 0.400 in cm; the printed 0.00096 drops a zero).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "omniguide/core/expected.h"
#include "omniguide/core/pose.h"
#include "omniguide/fit/polynomial.h"

namespace omniguide::calib {

/// Deviation samples read from a CSV file, in the file's units.
struct OdometerSamples {
  std::string distance_unit;   ///< "cm", "m" or "mm"
  std::string deviation_unit;  ///< likewise
  std::vector<double> distance;
  std::vector<double> deviation;  ///< positive to the left of the commanded heading
};

/// Reads a CSV whose header names the columns and their units:
///   move_distance_cm,deviation_cm[,deviation_cm…]
/// (one row per move distance, one or more repeated measurements per row, as Table 4.1).
/// Errors name the file, line and column.
Expected<OdometerSamples> ReadOdometerCsv(const std::filesystem::path& path);
Expected<OdometerSamples> ParseOdometerCsv(std::istream& in, const std::string& source);

/// Metres per unit for "m", "cm", "mm"; 0 for anything else.
double MetresPerUnit(const std::string& unit);

struct OdometerModelOptions {
  int degree = 2;  ///< thesis: 2nd order (§4.2.2)
  bool IsValid(std::string* error) const;
};

/// The fitted model y(x) in SI units (both x and y in m).
class OdometerDriftModel {
 public:
  OdometerDriftModel() = default;
  /// `deviation_m` is y(x) with x, y in metres; `fitted_range_m` the largest fitted distance.
  OdometerDriftModel(fit::Polynomial deviation_m, double fitted_range_m);

  /// Lateral deviation to the left (m) after a straight move of `distance` (m), relative to the
  /// deviation at zero distance: the intercept a0 is a measuring offset (a vehicle that has not
  /// moved has not drifted), so DeviationAt(0) = 0.
  double DeviationAt(double distance) const;
  /// Heading change of the body (rad, positive = left) after a straight move: the growth of
  /// the path's slope, atan y'(s) − atan y'(0) (atan y'(0) is a constant crab angle).
  double HeadingDriftAt(double distance) const;
  /// Corrects one step of a straight run, `step` metres driven from `run_from` metres into it
  /// (Eq. 5.1–5.2 corrected by ERRATA 11, applied step by step as dead reckoning needs):
  /// `moved` is the estimate after the odometer's motion of the step, `heading_before` the
  /// heading the step started at. The path runs at the crab angle atan y'(0) to the body, so
  /// the vehicle is sin(atan y'(0))·step further left of heading_before, and the body turns by
  /// HeadingDriftAt(run_from + step) − HeadingDriftAt(run_from).
  Pose2 CorrectStraightStep(const Pose2& moved, double heading_before, double run_from,
                            double step) const;
  /// Whether `distance` lies beyond the fitted data (the polynomial extrapolates there).
  bool IsExtrapolating(double distance) const { return distance > fitted_range_m_; }

  const fit::Polynomial& polynomial() const { return deviation_m_; }

 private:
  fit::Polynomial deviation_m_;
  double fitted_range_m_ = 0.0;
};

struct OdometerCalibration {
  fit::PolynomialFitSummary fit;  ///< coefficients in the file's units
  OdometerSamples samples;
  OdometerDriftModel model;  ///< the same fit, in metres
};

/// Algorithm 4.1, Step 5: fits the samples (QR on scaled abscissae, ERRATA 8).
Expected<OdometerCalibration> CalibrateOdometer(const OdometerSamples& samples,
                                                const OdometerModelOptions& options);

}  // namespace omniguide::calib
