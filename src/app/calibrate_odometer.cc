// `omniguide calibrate-odometer`: the odometer drift polynomial (§4.2, Alg. 4.1).
#include "app/verbs.h"

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <istream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <ostream>
#include <sstream>

#include "omniguide/app/support.h"
#include "omniguide/calib/odometer_model.h"
#include "omniguide/core/text_io.h"
#include "omniguide/core/units.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/optics/coverage.h"
#include "omniguide/optics/design.h"
#include "omniguide/optics/profile.h"
#include "omniguide/report/coverage_figure.h"
#include "omniguide/report/perception_figure.h"
#include "omniguide/sim/preview.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/sim/world.h"
#include "omniguide/vision/perception.h"
#include "omniguide/vision/windows.h"

namespace omniguide::app {

using support::DefaultCameraPath;
using support::ImageEncoding;
using support::WriteImage;

int RunCalibrateOdometer(const std::string& data_path, int degree, bool json, const Streams& io) {
  Expected<calib::OdometerSamples> samples = calib::ReadOdometerCsv(data_path);
  if (!samples) return Fail(io, samples.error());
  calib::OdometerModelOptions options;
  options.degree = degree;
  Expected<calib::OdometerCalibration> calibration = calib::CalibrateOdometer(*samples, options);
  if (!calibration) return Fail(io, calibration.error());
  const fit::PolynomialFitSummary& fitted = calibration->fit;
  if (json) {
    Json out{{"version", 1},
             {"degree", degree},
             {"distance_unit", samples->distance_unit},
             {"deviation_unit", samples->deviation_unit},
             {"coefficients", fitted.polynomial.coefficients},
             {"rms_residual", fitted.rms_residual},
             {"max_abs_residual", fitted.max_abs_residual},
             {"samples", samples->distance.size()},
             {"scaled_condition_number", fitted.condition_number}};
    io.out << out.dump(2) << "\n";
    return kExitOk;
  }
  io.out << fmt::format("Odometer drift model (Algorithm 4.1), {} samples from {}\n",
                        samples->distance.size(), data_path);
  io.out << fmt::format("  deviation [{}] = ", samples->deviation_unit);
  for (int i = fitted.polynomial.degree(); i >= 0; --i) {
    const double c = fitted.polynomial.coefficients[i];
    io.out << fmt::format("{}{:.4g}",
                          i == fitted.polynomial.degree() ? "" : (c < 0 ? " - " : " + "),
                          i == fitted.polynomial.degree() ? c : std::abs(c));
    if (i > 0) io.out << " x" << (i > 1 ? "^" + std::to_string(i) : "");
  }
  io.out << fmt::format("   (x = move distance [{}])\n", samples->distance_unit);
  io.out << fmt::format("  RMS residual {:.3f} {}, max |residual| {:.3f} {}\n", fitted.rms_residual,
                        samples->deviation_unit, fitted.max_abs_residual, samples->deviation_unit);
  return kExitOk;
}

void AddCalibrateOdometerVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  struct Flags {
    std::string data_path;
    int degree = 2;
    bool json = false;
  };
  auto args = std::make_shared<Flags>();
  CLI::App* cmd =
      app.add_subcommand("calibrate-odometer",
                         "Fit the odometer drift model (Algorithm 4.1) to a CSV with header "
                         "move_distance_<unit>,deviation_<unit>[,...]");
  cmd->add_option("--data", args->data_path,
                  "CSV of measured deviations, e.g. "
                  "data/thesis/odometer_table_4_1.csv")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--degree", args->degree, "polynomial degree")->capture_default_str();
  cmd->add_flag("--json", args->json, "print a JSON object");

  verbs.push_back({cmd, [args, io] {
                     return RunCalibrateOdometer(args->data_path, args->degree, args->json, io);
                   }});
}

}  // namespace omniguide::app
