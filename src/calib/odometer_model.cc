#include "omniguide/calib/odometer_model.h"

#include <cmath>
#include <fstream>

#include "omniguide/core/text_io.h"

namespace omniguide::calib {
namespace {

// "move_distance_cm" → "cm" when the prefix matches; "" otherwise.
std::string UnitAfter(const std::string& column, const std::string& prefix) {
  if (column.rfind(prefix, 0) != 0) return "";
  return column.substr(prefix.size());
}

}  // namespace

double MetresPerUnit(const std::string& unit) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 0.01;
  if (unit == "mm") return 0.001;
  return 0.0;
}

Expected<OdometerSamples> ParseOdometerCsv(std::istream& in, const std::string& source) {
  CsvReadOptions csv_options;
  csv_options.allow_header = true;
  Expected<CsvTable> table = ReadNumericCsv(in, source, csv_options);
  if (!table) return table.error();
  const auto fail = [&](const std::string& reason) {
    return Error::InvalidInput(source + ": " + reason);
  };
  if (table->header.size() < 2) {
    return fail(
        "line 1: expected a header 'move_distance_<unit>,deviation_<unit>[,...]' "
        "with unit cm, m or mm");
  }
  OdometerSamples samples;
  samples.distance_unit = UnitAfter(table->header[0], "move_distance_");
  if (MetresPerUnit(samples.distance_unit) == 0.0) {
    return fail("header column 1 '" + table->header[0] +
                "': expected move_distance_cm, move_distance_m or move_distance_mm");
  }
  for (std::size_t column = 1; column < table->header.size(); ++column) {
    const std::string unit = UnitAfter(table->header[column], "deviation_");
    if (MetresPerUnit(unit) == 0.0) {
      return fail("header column " + std::to_string(column + 1) + " '" + table->header[column] +
                  "': expected deviation_cm, deviation_m or deviation_mm");
    }
    if (column > 1 && unit != samples.deviation_unit) {
      return fail("header column " + std::to_string(column + 1) +
                  ": all deviation columns must use the same unit");
    }
    samples.deviation_unit = unit;
  }
  for (std::size_t i = 0; i < table->rows.size(); ++i) {
    const std::vector<double>& row = table->rows[i];
    if (row[0] < 0.0) {
      return fail("line " + std::to_string(table->line_numbers[i]) +
                  ": move distance must be >= 0, got " + std::to_string(row[0]));
    }
    for (std::size_t column = 1; column < row.size(); ++column) {
      samples.distance.push_back(row[0]);
      samples.deviation.push_back(row[column]);
    }
  }
  if (samples.distance.empty()) return fail("no data rows");
  return samples;
}

Expected<OdometerSamples> ReadOdometerCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return Error::Io(path.string() + ": cannot open for reading");
  return ParseOdometerCsv(in, path.string());
}

bool OdometerModelOptions::IsValid(std::string* error) const {
  if (degree < 1 || degree > 6) {
    if (error)
      *error = "--degree must be in [1, 6] for an odometer model, got " + std::to_string(degree);
    return false;
  }
  return true;
}

OdometerDriftModel::OdometerDriftModel(fit::Polynomial deviation_m, double fitted_range_m)
    : deviation_m_(std::move(deviation_m)), fitted_range_m_(fitted_range_m) {}

double OdometerDriftModel::DeviationAt(double distance) const {
  return deviation_m_(distance) - deviation_m_(0.0);
}

double OdometerDriftModel::HeadingDriftAt(double distance) const {
  // The body's turn: the slope's growth. Its initial part atan y'(0) is a crab angle of the
  // path, which DeviationAt already carries.
  return std::atan(deviation_m_.Derivative(distance)) - std::atan(deviation_m_.Derivative(0.0));
}

Pose2 OdometerDriftModel::CorrectStraightStep(const Pose2& moved, double heading_before,
                                              double run_from, double step) const {
  step = std::max(0.0, step);
  const double sideways = std::sin(std::atan(deviation_m_.Derivative(0.0))) * step;
  const Eigen::Vector2d left(-std::sin(heading_before), std::cos(heading_before));
  const Eigen::Vector2d corrected = moved.translation() + sideways * left;
  return {corrected.x(), corrected.y(),
          WrapAngle(moved.yaw + HeadingDriftAt(run_from + step) - HeadingDriftAt(run_from))};
}

Expected<OdometerCalibration> CalibrateOdometer(const OdometerSamples& samples,
                                                const OdometerModelOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  fit::PolynomialFitOptions fit_options;
  fit_options.degree = options.degree;
  Expected<fit::PolynomialFitSummary> fitted =
      fit::FitPolynomial(samples.distance, samples.deviation, fit_options);
  if (!fitted) return fitted.error();
  // The same polynomial in metres: y_m = s_y Σ a_i (x_m / s_x)^i.
  const double sx = MetresPerUnit(samples.distance_unit),
               sy = MetresPerUnit(samples.deviation_unit);
  fit::Polynomial in_metres = fitted->polynomial;
  for (int i = 0; i <= in_metres.degree(); ++i) in_metres.coefficients[i] *= sy / std::pow(sx, i);
  double range = 0.0;
  for (double x : samples.distance) range = std::max(range, x * sx);
  OdometerCalibration calibration{std::move(*fitted), samples,
                                  OdometerDriftModel(std::move(in_metres), range)};
  return calibration;
}

}  // namespace omniguide::calib
