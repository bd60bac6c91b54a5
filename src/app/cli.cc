#include "omniguide/app/cli.h"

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

#include "app/demo.h"
#include "app/guide.h"
#include "app/learn.h"
#include "app/soak.h"
#include "omniguide/app/cli_hooks.h"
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

#include "app/verbs.h"

namespace omniguide::app {

namespace {
ReplayHandler& ReplayHandlerSlot() {
  static ReplayHandler handler;
  return handler;
}
}  // namespace

void SetReplayHandler(ReplayHandler handler) { ReplayHandlerSlot() = std::move(handler); }
const ReplayHandler& GetReplayHandler() { return ReplayHandlerSlot(); }

using support::DefaultCameraPath;

int RunCli(const std::vector<std::string>& args, std::istream& in, std::ostream& out,
           std::ostream& err) {
  const Streams io{in, out, err};
  CLI::App app{
      "omniguide: a robot guide dog with a two-mirror omni-camera.\n"
      "Designs and calibrates the camera; later verbs teach and repeat sidewalk routes.\n"
      "Units are SI (m, rad) unless a flag says otherwise. Exit status: 0 ok, 2 bad usage or\n"
      "input, 1 runtime failure.",
      "omniguide"};
  app.set_version_flag("--version", std::string(OMNIGUIDE_VERSION));
  app.require_subcommand(1);
  app.fallthrough(false);
  app.footer(
      "\nExamples:\n"
      "  omniguide design                                   # the thesis camera (Table 3.1)\n"
      "  omniguide coverage --camera config/thesis_camera.yaml --out coverage.png\n"
      "  echo 0,2,-0.8 | omniguide project --camera config/thesis_camera.yaml\n"
      "  omniguide calibrate-odometer --data data/thesis/odometer_table_4_1.csv\n"
      "  omniguide calibrate-camera --camera config/as_built_camera.yaml --rig ring --out "
      "cal.yaml\n"
      "  omniguide calibrate-camera --board-images f1.png,f2.png --board 9x7x0.06 --out "
      "cal.yaml\n"
      "  omniguide perceive --world config/worlds/campus_loop.yaml --pose 6,0,5 --annotate p.png\n"
      "Run 'omniguide <verb> --help' for a verb's flags.");

  Verbs verbs;
  for (const auto add :
       {AddDesignVerb, AddProjectVerb, AddTriangulateVerb, AddCalibrateOdometerVerb,
        AddCalibrateCameraVerb, AddCoverageVerb, AddRenderVerb, AddSonarVerb, AddPerceiveVerb,
        AddLearnVerb, AddReplayVerb, AddGuideVerb, AddDemoVerb}) {
    add(app, io, verbs);
  }

  // A clearer message than CLI11's for the commonest slip, a mistyped verb.
  if (args.size() > 1 && !args[1].empty() && args[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == args[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      err << "omniguide: error: unknown verb '" << args[1] << "' (expected one of: " << names
          << "; see --help)\n";
      return kExitUsage;
    }
  }

  std::vector<const char*> argv;
  for (const std::string& arg : args) argv.push_back(arg.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error, out, err);
    return code == 0 ? kExitOk : kExitUsage;
  }
  for (const Verb& verb : verbs) {
    if (verb.command->parsed()) return verb.run();
  }
  err << "omniguide: error: no verb given (see --help)\n";
  return kExitUsage;
}

void AddReplayVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  auto args = std::make_shared<ReplayRequest>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "Re-run a teach run recorded through ROS (rosbag of the node's ~inputs and the camera "
      "topic) offline: perception on the recorded frames, the same mission, the same map.json "
      "(docs/robot.md). Needs the ROS 1 adapter (built when ROS is installed)");
  cmd->add_option("--bag", args->bag, "the recorded run.bag")->required();
  cmd->add_option("--out", args->out, "map.json to write")->required();
  cmd->add_option("--figures", args->figures, "directory for map_recorded.png and map_planned.png");
  cmd->add_option("--odometer-data", args->odometer_data,
                  "odometer deviations CSV the node used (default: the shipped table)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--inputs-topic", args->inputs_topic,
                  "the node's inputs topic in the bag (default: /omniguide/inputs)");
  cmd->add_flag("--json", args->json,
                "print the summary as JSON (nodes, planned_nodes, frames_used, ...)");
  verbs.push_back(
      {cmd, [args, io] {
         if (!GetReplayHandler()) {
           return Fail(io,
                       Error::InvalidInput(
                           "replay needs the ROS 1 adapter, and this omniguide was built without "
                           "it: install ROS (scripts/install-deps.sh) and build again"));
         }
         return GetReplayHandler()(*args, io.out, io.err);
       }});
}

}  // namespace omniguide::app
