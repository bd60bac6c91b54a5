// The CLI's verbs (internal to the app), one file each beside this header, and the helpers
// they share: streams, exit codes, errors, number formatting, flag parsing.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <istream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "app/summary.h"
#include "omniguide/core/expected.h"
#include "omniguide/core/pose.h"
#include "omniguide/optics/coverage.h"
#include "omniguide/optics/design.h"
#include "omniguide/sim/simulator.h"

namespace omniguide::app {

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;

/// --whole-frames (learn, guide, demo): what it does and why one would.
constexpr const char* kWholeFramesHelp =
    "render whole camera frames instead of only the pixels perception reads (several times "
    "slower; the run is the same)";

struct Streams {
  std::istream& in;
  std::ostream& out;
  std::ostream& err;
};

/// Prints the error; exit 2 for bad input, 1 otherwise.
int Fail(const Streams& io, const Error& error);
/// Full precision for numbers that travel through pipes (project | triangulate round trips).
std::string Exact(double value);
/// "WIDTHxHEIGHT" in pixels, both positive.
Expected<cv::Size> ParseImageSize(const std::string& text);
Status EnsureDirectory(const std::string& directory);
/// "X,Y,YAW" (m, m, degrees) as a pose; errors name `flag`.
Expected<Pose2> ParsePose(const std::string& text, const std::string& flag = "--pose");

/// One verb of the CLI: its subcommand, with its flags, and what runs it once it is parsed.
struct Verb {
  CLI::App* command = nullptr;
  std::function<int()> run;
};
using Verbs = std::vector<Verb>;

// Each verb registers its subcommand and flags beside its code (RunCli adds them in the order
// --help lists them).
void AddDesignVerb(CLI::App& app, const Streams& io, Verbs& verbs);       // design.cc
void AddProjectVerb(CLI::App& app, const Streams& io, Verbs& verbs);      // camera_verbs.cc
void AddTriangulateVerb(CLI::App& app, const Streams& io, Verbs& verbs);  // camera_verbs.cc
void AddCalibrateOdometerVerb(CLI::App& app, const Streams& io, Verbs& verbs);
void AddCalibrateCameraVerb(CLI::App& app, const Streams& io, Verbs& verbs);
void AddCoverageVerb(CLI::App& app, const Streams& io, Verbs& verbs);  // camera_verbs.cc
void AddRenderVerb(CLI::App& app, const Streams& io, Verbs& verbs);    // sim_verbs.cc
void AddSonarVerb(CLI::App& app, const Streams& io, Verbs& verbs);     // sim_verbs.cc
void AddPerceiveVerb(CLI::App& app, const Streams& io, Verbs& verbs);  // perceive.cc
void AddLearnVerb(CLI::App& app, const Streams& io, Verbs& verbs);     // learn.cc
void AddReplayVerb(CLI::App& app, const Streams& io, Verbs& verbs);    // cli.cc
void AddGuideVerb(CLI::App& app, const Streams& io, Verbs& verbs);     // guide.cc
void AddDemoVerb(CLI::App& app, const Streams& io, Verbs& verbs);      // demo.cc

// design.cc
struct DesignArgs {
  optics::DesignOptions options;
  bool json = false;
  std::string camera_out;
  std::string preview_dir;
  std::string profile_dir;
  double pixel_pitch = 4.0e-6;
  std::string image = "1600x1200";
};
int RunDesign(const DesignArgs& args, const Streams& io);

// camera_verbs.cc: project, triangulate, coverage
int RunProject(const std::string& camera_path, const std::string& method_name, const Streams& io);
int RunTriangulate(const std::string& camera_path, double pixel_sigma, bool sigma_given,
                   const Streams& io);
int RunCoverage(const std::string& camera_path, const optics::CoverageOptions& options, bool json,
                const std::string& out_path, const Streams& io);

// calibrate_camera.cc
struct CalibrateCameraArgs {
  std::string camera_path;  ///< the camera that takes the pictures (empty: the shipped one)
  std::string method = "model";
  std::string rig = "table44";
  std::string holdout;  ///< simulated: landmarks to evaluate on (empty: table44; "none")
  std::string detections_path;
  std::string image_path;      ///< a frame for the alignment checks (simulated: rendered)
  bool detect = false;         ///< find the rig's markers in a rendered frame instead of projecting
  std::string rig_image_path;  ///< … or in this frame of the rig
  std::vector<std::string> board_images;  ///< checkerboard frames from disk
  std::string board = "9x7x0.06";         ///< squares across x down x side (m)
  int board_frames = 4;                   ///< simulated checkerboard frames (--rig checkerboard)
  double noise_px = 0.5;
  std::uint64_t seed = 1;
  int trials = 20;
  std::string out;
  std::string report;
  bool json = false;
};
int RunCalibrateCamera(const CalibrateCameraArgs& args, const Streams& io);

// calibrate_odometer.cc
int RunCalibrateOdometer(const std::string& data_path, int degree, bool json, const Streams& io);

// sim_verbs.cc: render, sonar (and the simulator they load)
struct SimArgs {
  std::string world_path;
  std::string camera_path;  // empty: the shipped camera (see DefaultCameraPath)
  std::string pose = "0,0,0";
  double time = 0.0;
  double exposure = 1.0;
  std::optional<std::uint64_t> seed;
  int threads = 2;
  std::string out;
  bool json = false;
};
Expected<std::unique_ptr<sim::Simulator>> LoadSimulator(const SimArgs& args,
                                                        const sim::SimulatorOptions& options);
int RunRender(const SimArgs& args, const Streams& io);
int RunSonar(const SimArgs& args, const Streams& io);
/// The flags render, sonar and perceive share (--world, --camera, --pose, --time); returns the
/// --seed option, read into `seed_value`.
CLI::Option* AddSimFlags(CLI::App* verb, SimArgs& sim_args, std::uint64_t& seed_value);

// perceive.cc
struct PerceiveArgs {
  std::string image_path;              // --image mode
  std::string calibration_image_path;  // default: the image itself
  std::string calibration_path;        // calibration.yaml for the software (empty: the design)
  double curb_distance = 1.0;          // m at the calibration frame (--image mode)
  std::string method = "radial";
  std::string curb_side = "right";
  double gain = 1.0;  // global light multiplier (simulator)
  std::string annotate;
  std::string thesis_windows;
  std::string phase = "teach";           // teach or guide: which world things are there
  std::optional<double> sidewalk_width;  // m; default the world's (--world) or 3.0
};
int RunPerceive(const SimArgs& sim_args, const PerceiveArgs& args, const Streams& io);

}  // namespace omniguide::app
