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

#include "app/cli_hooks.h"
#include "app/demo.h"
#include "app/guide.h"
#include "app/learn.h"
#include "app/soak.h"
#include "app/support.h"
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

  DesignArgs design;
  CLI::App* design_cmd = app.add_subcommand(
      "design",
      "Design the two mirrors for a lens and sensor (Eq. 3.4-3.18); defaults are the "
      "thesis inputs (Table 3.1)");
  design_cmd->add_option("--focal", design.options.focal_length, "lens focal length f (m)")
      ->capture_default_str();
  design_cmd
      ->add_option("--rim-image-radius", design.options.rim_image_radius,
                   "image radius of Mirror 1's rim on the sensor (m)")
      ->capture_default_str();
  design_cmd
      ->add_option("--radius-ratio", design.options.radius_ratio,
                   "Mirror 2 rim image radius / Mirror 1's, in (0, 1)")
      ->capture_default_str();
  design_cmd
      ->add_option("--mirror2-rim", design.options.mirror2_rim_radius, "Mirror 2 rim radius x2 (m)")
      ->capture_default_str();
  design_cmd->add_option("--baseline", design.options.baseline, "distance O1-O2 (m)")
      ->capture_default_str();
  design_cmd->add_flag("--json", design.json, "print a JSON object instead of a table");
  design_cmd->add_option(
      "--camera-out", design.camera_out,
      "also write a camera.yaml for this design, on the sensor given by --pixel-pitch and --image");
  design_cmd->add_option(
      "--preview", design.preview_dir,
      "write the Fig. 3.8 set (perspective, mirror1, mirror2, composite PNGs) of a "
      "standard scene to this directory");
  design_cmd->add_option(
      "--profile", design.profile_dir,
      "write each mirror's profile (CSV r,z in m) and a watertight STL (mm) here");
  design_cmd->add_option("--pixel-pitch", design.pixel_pitch, "sensor pixel pitch (m)")
      ->capture_default_str();
  design_cmd->add_option("--image", design.image, "sensor size WIDTHxHEIGHT (px)")
      ->capture_default_str();

  std::string camera_path;
  std::string method = "closed-form";
  CLI::App* project_cmd =
      app.add_subcommand("project",
                         "Project CCS points (stdin CSV X,Y,Z in m) to pixels through both mirrors "
                         "(stdout CSV u1,v1,u2,v2; nan where a mirror does not see the point)");
  project_cmd->add_option("--camera", camera_path, "camera.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  project_cmd->add_option("--method", method, "closed-form (Eq. 3.3) or exact (ray traced)")
      ->check(CLI::IsMember({"closed-form", "exact"}))
      ->capture_default_str();

  double pixel_sigma = 0.0;
  CLI::App* triangulate_cmd =
      app.add_subcommand("triangulate",
                         "Triangulate points from pixel pairs (stdin CSV u1,v1,u2,v2) to CCS "
                         "coordinates (stdout CSV X,Y,Z in m)");
  triangulate_cmd->add_option("--camera", camera_path, "camera.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  CLI::Option* sigma_option = triangulate_cmd->add_option(
      "--pixel-sigma", pixel_sigma,
      "pixel noise (px); adds a column 'sigma', the first-order RMS 3-D error (m)");

  std::string data_path;
  int degree = 2;
  bool json = false;
  CLI::App* odometer_cmd =
      app.add_subcommand("calibrate-odometer",
                         "Fit the odometer drift model (Algorithm 4.1) to a CSV with header "
                         "move_distance_<unit>,deviation_<unit>[,...]");
  odometer_cmd
      ->add_option("--data", data_path,
                   "CSV of measured deviations, e.g. "
                   "data/thesis/odometer_table_4_1.csv")
      ->required()
      ->check(CLI::ExistingFile);
  odometer_cmd->add_option("--degree", degree, "polynomial degree")->capture_default_str();
  odometer_cmd->add_flag("--json", json, "print a JSON object");

  CalibrateCameraArgs calibrate;
  CLI::App* calibrate_cmd = app.add_subcommand(
      "calibrate-camera",
      "Calibrate the two-mirror camera from landmarks (the thesis's pano-mapping, Alg. 4.2, or "
      "the physical two-mirror model: lens + each mirror's pose, Ceres) or from checkerboard "
      "frames (the model, with each board's pose); with no flags, the shipped camera from the "
      "simulated Table 4.4 rig with 0.5 px landmark noise");
  calibrate_cmd
      ->add_option("--camera", calibrate.camera_path,
                   "camera.yaml of the camera that takes the pictures; an as_built block is the "
                   "simulated truth, the calibration starts from the design (default: shipped)")
      ->check(CLI::ExistingFile);
  calibrate_cmd->add_option("--method", calibrate.method, "model or pano-mapping")
      ->capture_default_str();
  calibrate_cmd
      ->add_option("--rig", calibrate.rig,
                   "what to calibrate from, simulated: table44 (the thesis landmark grid, "
                   "ERRATA 9, one side of the camera), ring (landmarks all round it, for an "
                   "as-built camera) or checkerboard (--board-frames rendered frames of four "
                   "boards each, corners found per mirror, board poses fitted; --method model)")
      ->capture_default_str();
  calibrate_cmd->add_option("--holdout", calibrate.holdout,
                            "simulated landmarks to evaluate on, imaged afresh: table44 "
                            "(default), ring or none");
  calibrate_cmd
      ->add_option("--detections", calibrate.detections_path,
                   "landmark detections from disk instead of the simulated rig: CSV "
                   "x_m,y_m,z_m,u1_px,v1_px,u2_px,v2_px (CCS; nan,nan where a mirror does "
                   "not see it)")
      ->check(CLI::ExistingFile);
  calibrate_cmd->add_flag("--detect", calibrate.detect,
                          "render the rig (magenta markers, the camera on a stand) and find the "
                          "markers in the frame, instead of projecting the landmarks with --noise");
  calibrate_cmd
      ->add_option("--rig-image", calibrate.rig_image_path,
                   "find the --rig's markers in this frame of it (PNG/JPEG) instead")
      ->check(CLI::ExistingFile);
  calibrate_cmd
      ->add_option("--board-images", calibrate.board_images,
                   "calibrate from these frames of a checkerboard (PNG/JPEG, comma-separated or "
                   "repeated) instead of a simulated session; the board is --board")
      ->delimiter(',')
      ->check(CLI::ExistingFile);
  calibrate_cmd
      ->add_option("--board", calibrate.board,
                   "the checkerboard: squares across x down x side in m (not square)")
      ->capture_default_str();
  calibrate_cmd
      ->add_option("--board-frames", calibrate.board_frames,
                   "simulated checkerboard frames (--rig checkerboard), four boards each")
      ->capture_default_str();
  calibrate_cmd
      ->add_option("--noise", calibrate.noise_px, "simulated landmark noise (px, per axis)")
      ->capture_default_str();
  calibrate_cmd->add_option("--seed", calibrate.seed, "noise seed")->capture_default_str();
  calibrate_cmd
      ->add_option("--trials", calibrate.trials,
                   "fresh detections of the held-out landmarks averaged in the 3-D errors")
      ->capture_default_str();
  calibrate_cmd->add_option("--out", calibrate.out,
                            "write calibration.yaml (for perceive/learn/guide --calibration)");
  calibrate_cmd->add_option("--report", calibrate.report,
                            "directory for landmarks.csv (Table 4.4/4.5 style), residuals.png, "
                            "elevation.png (Fig. 4.9 style) and f_r.png");
  calibrate_cmd->add_flag("--json", calibrate.json,
                          "print JSON: method, points_used, rms_reprojection_px, "
                          "mean_3d_error_m, max_3d_error_m, noise_floor, parameters …");

  optics::CoverageOptions coverage;
  std::string coverage_out;
  CLI::App* coverage_cmd = app.add_subcommand(
      "coverage",
      "Map the ground around the robot seen by both mirrors, one, or none, with the "
      "stereo range uncertainty, for the camera's mount");
  coverage_cmd->add_option("--camera", camera_path, "camera.yaml (its mount is used)")
      ->required()
      ->check(CLI::ExistingFile);
  coverage_cmd->add_flag("--json", json, "print a JSON object");
  coverage_cmd->add_option("--out", coverage_out, "write the map as a PNG picture");
  coverage_cmd->add_option("--extent", coverage.half_extent, "half side of the map (m)")
      ->capture_default_str();
  coverage_cmd->add_option("--cell", coverage.cell_size, "map cell size (m)")
      ->capture_default_str();
  coverage_cmd->add_option("--pixel-sigma", coverage.pixel_sigma, "pixel noise (px)")
      ->capture_default_str();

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

  SimArgs sim_args;
  std::uint64_t seed_value = 0;
  const auto add_sim_flags = [&](CLI::App* verb) {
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
  };
  CLI::App* render_cmd = app.add_subcommand(
      "render", "Render the omni-camera image the simulated robot sees at a pose (PNG)");
  CLI::Option* render_seed = add_sim_flags(render_cmd);
  render_cmd->add_option("--exposure", sim_args.exposure, "relative exposure")
      ->capture_default_str();
  render_cmd->add_option("--threads", sim_args.threads, "render threads")->capture_default_str();
  render_cmd->add_option("--out", sim_args.out, "output image (.png or .jpg)")->required();
  CLI::App* sonar_cmd =
      app.add_subcommand("sonar", "Read the simulated sonar ring (16 ranges) at a pose");
  CLI::Option* sonar_seed = add_sim_flags(sonar_cmd);
  sonar_cmd->add_flag("--json", sim_args.json,
                      "print JSON: ranges (m, null = no echo), stamps (s)");

  PerceiveArgs perceive_args;
  CLI::App* perceive_cmd = app.add_subcommand(
      "perceive",
      "One teach-perception cycle (exposure, hand on the enclosure, curb guide line) on a "
      "simulator frame (--world) or a frame from disk (--image --camera)");
  CLI::Option* perceive_world =
      perceive_cmd
          ->add_option("--world", sim_args.world_path,
                       "world.yaml: calibrate at its start pose, then render --pose")
          ->check(CLI::ExistingFile);
  perceive_cmd
      ->add_option("--camera", sim_args.camera_path,
                   "camera.yaml (default with --world: the shipped camera)")
      ->check(CLI::ExistingFile);
  perceive_cmd->add_option("--pose", sim_args.pose, "robot pose X,Y,YAW (m, m, deg), --world")
      ->capture_default_str();
  perceive_cmd->add_option("--time", sim_args.time, "simulated time (s): light, hands")
      ->capture_default_str();
  CLI::Option* perceive_seed =
      perceive_cmd->add_option("--seed", seed_value, "noise seed (default: the world's)");
  perceive_cmd->add_option("--gain", perceive_args.gain, "global light multiplier (--world)")
      ->capture_default_str();
  perceive_cmd->add_option("--exposure", sim_args.exposure, "exposure of the frame")
      ->capture_default_str();
  perceive_cmd->add_option("--threads", sim_args.threads, "render threads")->capture_default_str();
  perceive_cmd
      ->add_option("--calibration", perceive_args.calibration_path,
                   "calibration.yaml from `omniguide calibrate-camera --method model`: the "
                   "software uses the calibrated camera instead of the design")
      ->check(CLI::ExistingFile);
  perceive_cmd->add_option("--image", perceive_args.image_path, "frame from disk (PNG/JPEG)")
      ->check(CLI::ExistingFile)
      ->excludes(perceive_world);
  perceive_cmd
      ->add_option("--calibration-image", perceive_args.calibration_image_path,
                   "frame taken at the teach start (default: --image itself)")
      ->check(CLI::ExistingFile);
  perceive_cmd
      ->add_option("--curb-distance", perceive_args.curb_distance,
                   "m from the robot to the curb in the calibration frame (--image)")
      ->capture_default_str();
  perceive_cmd->add_option("--curb-side", perceive_args.curb_side, "right or left (--image)")
      ->capture_default_str();
  perceive_cmd->add_option("--method", perceive_args.method, "guide line: radial or window")
      ->capture_default_str();
  perceive_cmd->add_option("--annotate", perceive_args.annotate,
                           "write the annotated frame (.png or .jpg)");
  perceive_cmd
      ->add_option("--thesis-windows", perceive_args.thesis_windows,
                   "draw the thesis's pixel rectangles too (config/thesis_windows.yaml)")
      ->check(CLI::ExistingFile);
  perceive_cmd
      ->add_option("--phase", perceive_args.phase,
                   "teach or guide: guide adds the world's guide-time obstacles and "
                   "pedestrians (phase: guide) and the guided person (--world)")
      ->capture_default_str();
  perceive_cmd->add_option("--sidewalk-width", perceive_args.sidewalk_width,
                           "m, for the obstacle search's far edge (default: the world's, or 3.0 "
                           "with --image)");
  perceive_cmd->add_flag("--json", sim_args.json,
                         "print JSON: guide_line.{found,gamma,distance,ahead,reason}, "
                         "hand.command, exposure, obstacles[] (D0, extent, height, blocking)");

  LearnArgs learn_args;
  CLI::App* learn_cmd = app.add_subcommand(
      "learn",
      "Teach a route on the simulator: follow the curb, obey hand poses on the enclosure, "
      "record and plan the path, write map.json (thesis Ch. 5)");
  learn_cmd->add_option("--world", learn_args.world_path, "world.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  learn_cmd->add_option("--camera", learn_args.camera_path, "camera.yaml (default: shipped)")
      ->check(CLI::ExistingFile);
  learn_cmd
      ->add_option("--odometer-data", learn_args.odometer_data,
                   "odometer deviations CSV (default: data/thesis/odometer_table_4_1.csv)")
      ->check(CLI::ExistingFile);
  CLI::Option* learn_seed =
      learn_cmd->add_option("--seed", seed_value, "noise seed (default: the world's)");
  learn_cmd
      ->add_option("--calibration", learn_args.calibration_path,
                   "calibration.yaml from `omniguide calibrate-camera --method model`: the "
                   "software uses the calibrated camera instead of the design")
      ->check(CLI::ExistingFile);
  learn_cmd->add_option("--out", learn_args.out, "map.json to write")->required();
  learn_cmd->add_option("--figures", learn_args.figures,
                        "directory for map_recorded.png, map_model_only.png, "
                        "map_uncorrected.png, map_planned.png, map_errors.png");
  learn_cmd->add_option("--trace", learn_args.trace,
                        "CSV of every cycle: mode, odometry, model-only and corrected poses, "
                        "ground truth, guide line, the hand seen");
  bool no_curb_anchor = false;
  learn_cmd->add_flag("--no-curb-anchor", no_curb_anchor,
                      "record the nodes from the odometer model alone (no guide-line anchoring)");
  learn_cmd->add_option("--max-time", learn_args.max_time, "give up after this many s simulated")
      ->capture_default_str();
  learn_cmd->add_option("--threads", learn_args.threads, "render threads")->capture_default_str();
  learn_cmd->add_flag("--json", learn_args.json,
                      "print the summary as JSON (completed, distance_m, nodes_before_planning, "
                      "nodes_after_planning, left_sidewalk, curb_contacts, hand_retries (the "
                      "teacher touched again: the end of the lesson went unread), "
                      "lateral_offset_p95_m, node_error_max_m, node_error_max_model_only_m, "
                      "node_error_max_uncorrected_m, wall_s, sim_s)");

  ReplayRequest replay_args;
  CLI::App* replay_cmd = app.add_subcommand(
      "replay",
      "Re-run a teach run recorded through ROS (rosbag of the node's ~inputs and the camera "
      "topic) offline: perception on the recorded frames, the same mission, the same map.json "
      "(docs/robot.md). Needs the ROS 1 adapter (built when ROS is installed)");
  replay_cmd->add_option("--bag", replay_args.bag, "the recorded run.bag")->required();
  replay_cmd->add_option("--out", replay_args.out, "map.json to write")->required();
  replay_cmd->add_option("--figures", replay_args.figures,
                         "directory for map_recorded.png and map_planned.png");
  replay_cmd
      ->add_option("--odometer-data", replay_args.odometer_data,
                   "odometer deviations CSV the node used (default: the shipped table)")
      ->check(CLI::ExistingFile);
  replay_cmd->add_option("--inputs-topic", replay_args.inputs_topic,
                         "the node's inputs topic in the bag (default: /omniguide/inputs)");
  replay_cmd->add_flag("--json", replay_args.json,
                       "print the summary as JSON (nodes, planned_nodes, frames_used, ...)");

  GuideArgs guide_args;
  CLI::App* guide_cmd = app.add_subcommand(
      "guide",
      "Guide a person along a taught route on the simulator: speed sync from the rear sonars "
      "(Alg. 6.1), route following on map.json (Alg. 6.2) with the curb as lateral reference "
      "(thesis Ch. 6)");
  guide_cmd->add_option("--world", guide_args.world_path, "world.yaml (its guided_person)")
      ->required()
      ->check(CLI::ExistingFile);
  guide_cmd->add_option("--map", guide_args.map_path, "map.json written by `omniguide learn`")
      ->required();
  guide_cmd->add_option("--camera", guide_args.camera_path, "camera.yaml (default: shipped)")
      ->check(CLI::ExistingFile);
  guide_cmd
      ->add_option("--odometer-data", guide_args.odometer_data,
                   "odometer deviations CSV (default: data/thesis/odometer_table_4_1.csv)")
      ->check(CLI::ExistingFile);
  CLI::Option* guide_seed = guide_cmd->add_option(
      "--seed", seed_value, "noise seed (default: the map's teach seed + 100, a different run)");
  guide_cmd
      ->add_option("--calibration", guide_args.calibration_path,
                   "calibration.yaml from `omniguide calibrate-camera --method model`: the "
                   "software uses the calibrated camera instead of the design")
      ->check(CLI::ExistingFile);
  guide_cmd->add_option("--figures", guide_args.figures,
                        "directory for guide_path.png, guide_gap.png, guide_speed.png");
  guide_cmd->add_option("--trace", guide_args.trace,
                        "CSV of every cycle: estimate, truth, lateral error, gap, region, "
                        "command, speeds, the person");
  std::string start_offset;
  guide_cmd->add_option("--start-offset", start_offset,
                        "DX,DY,YAW_DEG: start this far off the taught start (m, m, degrees in "
                        "the start's frame; within 0.2 m and 5 deg is what a user manages)");
  guide_cmd->add_option("--max-time", guide_args.max_time, "give up after this many s simulated")
      ->capture_default_str();
  guide_cmd->add_option("--threads", guide_args.threads, "render threads")->capture_default_str();
  int guide_laps = 1;
  guide_cmd
      ->add_option("--laps", guide_laps,
                   "soak: guide this many laps back to back in one process (a fresh simulator "
                   "and the next seed each) and report resident memory and time per cycle per "
                   "lap; figures, trace and summary are the last lap's")
      ->capture_default_str();
  guide_cmd->add_flag("--json", guide_args.json,
                      "print the summary as JSON (completed, reason, distance_m, "
                      "arrival_error_m, lateral_error_rms_m, lateral_error_p95_m, "
                      "blind_lateral_error_max_m, left_sidewalk, curb_contacts, "
                      "min_curb_clearance_m, gap_middle_fraction, gap_max_m, "
                      "stop_reaction_max_s, person_lost_events, wall_s, sim_s, ...)");

  DemoArgs demo_args;
  CLI::App* demo_cmd = app.add_subcommand(
      "demo",
      "Teach a route, plan it, then guide a person along it (another noise seed); the map, "
      "both summaries and all figures go into --out");
  demo_cmd->add_option("--world", demo_args.world_path, "world.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  demo_cmd->add_option("--out", demo_args.out, "directory to write into")->required();
  CLI::Option* demo_seed =
      demo_cmd->add_option("--seed", seed_value, "the teach run's noise seed (guide: +100)");
  demo_cmd->add_option("--threads", demo_args.threads, "render threads")->capture_default_str();
  demo_cmd->add_flag("--json", demo_args.json, "print both summaries as JSON");

  // A clearer message than CLI11's for the commonest slip, a mistyped verb.
  if (args.size() > 1 && !args[1].empty() && args[1][0] != '-') {
    bool known = false;
    std::string verbs;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == args[1];
      verbs += (verbs.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      err << "omniguide: error: unknown verb '" << args[1] << "' (expected one of: " << verbs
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

  if (design_cmd->parsed()) return RunDesign(design, io);
  if (project_cmd->parsed()) return RunProject(camera_path, method, io);
  if (triangulate_cmd->parsed()) {
    return RunTriangulate(camera_path, pixel_sigma, sigma_option->count() > 0, io);
  }
  if (odometer_cmd->parsed()) return RunCalibrateOdometer(data_path, degree, json, io);
  if (calibrate_cmd->parsed()) return RunCalibrateCamera(calibrate, io);
  if (coverage_cmd->parsed()) return RunCoverage(camera_path, coverage, json, coverage_out, io);
  if (render_cmd->parsed() || sonar_cmd->parsed()) {
    if (render_seed->count() > 0 || sonar_seed->count() > 0) sim_args.seed = seed_value;
    return render_cmd->parsed() ? RunRender(sim_args, io) : RunSonar(sim_args, io);
  }
  if (learn_cmd->parsed()) {
    if (learn_seed->count() > 0) learn_args.seed = seed_value;
    learn_args.curb_anchor = !no_curb_anchor;
    if (!(learn_args.max_time > 0.0)) {
      return Fail(io, Error::InvalidInput("--max-time must be > 0 s"));
    }
    return RunLearn(learn_args, out, err);
  }
  if (guide_cmd->parsed()) {
    if (guide_seed->count() > 0) guide_args.seed = seed_value;
    if (!(guide_args.max_time > 0.0)) {
      return Fail(io, Error::InvalidInput("--max-time must be > 0 s"));
    }
    if (!start_offset.empty()) {
      Expected<Pose2> offset = ParsePose(start_offset, "--start-offset");
      if (!offset) return Fail(io, offset.error());
      guide_args.start_offset = *offset;
    }
    if (guide_laps < 1 || guide_laps > 1000) {
      return Fail(io, Error::InvalidInput("--laps must be 1-1000"));
    }
    if (guide_laps > 1) return RunGuideLaps(guide_args, guide_laps, out, err);
    return RunGuide(guide_args, out, err);
  }
  if (replay_cmd->parsed()) {
    if (!GetReplayHandler()) {
      return Fail(io, Error::InvalidInput(
                          "replay needs the ROS 1 adapter, and this omniguide was built without "
                          "it: install ROS (scripts/install-deps.sh) and build again"));
    }
    return GetReplayHandler()(replay_args, out, err);
  }
  if (demo_cmd->parsed()) {
    if (demo_seed->count() > 0) demo_args.seed = seed_value;
    return RunDemo(demo_args, out, err);
  }
  if (perceive_cmd->parsed()) {
    if (perceive_seed->count() > 0) sim_args.seed = seed_value;
    return RunPerceive(sim_args, perceive_args, io);
  }
  err << "omniguide: error: no verb given (see --help)\n";
  return kExitUsage;
}

}  // namespace omniguide::app
