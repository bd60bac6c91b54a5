// Helpers the verbs share (verbs.h).
#include "app/verbs.h"

#include "omniguide/app/mission_setup.h"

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

int Fail(const Streams& io, const Error& error) { return FailMission(io.err, error); }

/// Full precision for numbers that travel through pipes (project | triangulate round trips).
std::string Exact(double value) {
  if (std::isnan(value)) return "nan";
  return fmt::format("{:.17g}", value);
}

/// "WIDTHxHEIGHT" in pixels, both positive.
Expected<cv::Size> ParseImageSize(const std::string& text) {
  int width = 0, height = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &width, &height, &tail) != 2 || width <= 0 ||
      height <= 0) {
    return Error::InvalidInput("--image must be WIDTHxHEIGHT in pixels, got '" + text + "'");
  }
  return cv::Size(width, height);
}

Status EnsureDirectory(const std::string& directory) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) return Error::Io(directory + ": cannot create directory: " + error.message());
  return Status::Ok();
}

Expected<Pose2> ParsePose(const std::string& text, const std::string& flag) {
  const std::vector<std::string> fields = SplitCsvLine(text);
  std::optional<double> values[3];
  if (fields.size() == 3) {
    for (int i = 0; i < 3; ++i) values[i] = ParseFiniteDouble(fields[i]);
  }
  if (fields.size() != 3 || !values[0] || !values[1] || !values[2]) {
    return Error::InvalidInput(flag + " must be X,Y,YAW (m, m, degrees), got '" + text + "'");
  }
  return Pose2{*values[0], *values[1], DegToRad(*values[2])};
}

Expected<std::unique_ptr<sim::Simulator>> LoadSimulator(const SimArgs& args,
                                                        const sim::SimulatorOptions& options) {
  Expected<sim::World> world = sim::LoadWorldYaml(args.world_path);
  if (!world) return world.error();
  std::string camera_path = args.camera_path;
  if (camera_path.empty()) {
    OMNIGUIDE_ASSIGN_OR_RETURN(camera_path, DefaultCameraPath());
  }
  Expected<optics::TwoMirrorCamera> camera = optics::LoadCameraYaml(camera_path);
  if (!camera) return camera.error();
  return sim::Simulator::Create(*world, *camera, options, args.seed);
}

}  // namespace omniguide::app
