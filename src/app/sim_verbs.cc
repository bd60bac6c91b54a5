// `omniguide render` and `sonar`: what the simulated robot sees and hears at a pose.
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

int RunRender(const SimArgs& args, const Streams& io) {
  Expected<Pose2> pose = ParsePose(args.pose);
  if (!pose) return Fail(io, pose.error());
  // Refuse an unknown image type before spending a render on it.
  if (const auto encoding = ImageEncoding(args.out); !encoding) return Fail(io, encoding.error());
  if (!(args.time >= 0.0)) return Fail(io, Error::InvalidInput("--time must be >= 0 s"));
  sim::SimulatorOptions options;
  options.render.exposure = args.exposure;
  options.render.threads = args.threads;
  Expected<std::unique_ptr<sim::Simulator>> simulator = LoadSimulator(args, options);
  if (!simulator) return Fail(io, simulator.error());
  const cv::Mat image = (*simulator)->RenderAt(*pose, args.time, options.render);
  if (Status s = WriteImage(args.out, image); !s) return Fail(io, s.error());
  io.err << "omniguide: wrote " << args.out << " (" << image.cols << "x" << image.rows << ")\n";
  return kExitOk;
}

int RunSonar(const SimArgs& args, const Streams& io) {
  Expected<Pose2> pose = ParsePose(args.pose);
  if (!pose) return Fail(io, pose.error());
  if (!(args.time >= 0.0)) return Fail(io, Error::InvalidInput("--time must be >= 0 s"));
  Expected<std::unique_ptr<sim::Simulator>> simulator = LoadSimulator(args, {});
  if (!simulator) return Fail(io, simulator.error());
  const robot::SonarScan scan = (*simulator)->SonarAt(*pose, args.time);
  if (args.json) {
    Json ranges = Json::array(), stamps = Json::array();
    for (int i = 0; i < robot::kSonarCount; ++i) {
      ranges.push_back(scan.ranges[i] ? Json(*scan.ranges[i]) : Json(nullptr));
      stamps.push_back(scan.stamps[i]);
    }
    io.out
        << Json{{"version", 1}, {"time", args.time}, {"ranges", ranges}, {"stamps", stamps}}.dump(2)
        << "\n";
    return kExitOk;
  }
  io.out << "sonar  range (m)  fired at (s)\n";
  for (int i = 0; i < robot::kSonarCount; ++i) {
    io.out << fmt::format("{:>5}  {:>9}  {:>12.3f}\n", i,
                          scan.ranges[i] ? fmt::format("{:.3f}", *scan.ranges[i]) : "-",
                          scan.stamps[i]);
  }
  return kExitOk;
}

CLI::Option* AddSimFlags(CLI::App* verb, SimArgs& sim_args, std::uint64_t& seed_value) {
  verb->add_option("--world", sim_args.world_path,
                   "world.yaml (e.g. config/worlds/campus_loop.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  verb->add_option("--camera", sim_args.camera_path,
                   "camera.yaml (default: the shipped config/thesis_camera.yaml)")
      ->check(CLI::ExistingFile);
  verb->add_option("--pose", sim_args.pose,
                   "robot base pose in the world frame: X,Y,YAW (m, m, deg)")
      ->capture_default_str();
  verb->add_option("--time", sim_args.time, "simulated time (s): lighting, follower, hands")
      ->capture_default_str();
  return verb->add_option("--seed", seed_value, "noise seed (default: the world's)");
}

void AddRenderVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  struct Flags {
    SimArgs sim;
    std::uint64_t seed = 0;
  };
  auto args = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Render the omni-camera image the simulated robot sees at a pose (PNG)");
  CLI::Option* seed = AddSimFlags(cmd, args->sim, args->seed);
  cmd->add_option("--exposure", args->sim.exposure, "relative exposure")->capture_default_str();
  cmd->add_option("--threads", args->sim.threads, "render threads")->capture_default_str();
  cmd->add_option("--out", args->sim.out, "output image (.png or .jpg)")->required();
  verbs.push_back({cmd, [args, seed, io] {
                     if (seed->count() > 0) args->sim.seed = args->seed;
                     return RunRender(args->sim, io);
                   }});
}

void AddSonarVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  struct Flags {
    SimArgs sim;
    std::uint64_t seed = 0;
  };
  auto args = std::make_shared<Flags>();
  CLI::App* cmd =
      app.add_subcommand("sonar", "Read the simulated sonar ring (16 ranges) at a pose");
  CLI::Option* seed = AddSimFlags(cmd, args->sim, args->seed);
  cmd->add_flag("--json", args->sim.json, "print JSON: ranges (m, null = no echo), stamps (s)");
  verbs.push_back({cmd, [args, seed, io] {
                     if (seed->count() > 0) args->sim.seed = args->seed;
                     return RunSonar(args->sim, io);
                   }});
}

}  // namespace omniguide::app
