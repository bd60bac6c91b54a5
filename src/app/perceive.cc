// `omniguide perceive`: one teach-perception cycle, annotated (§5.3–5.4).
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
#include "omniguide/calib/calibration_io.h"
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
#include "omniguide/vision/obstacle_detection.h"
#include "omniguide/vision/perception.h"
#include "omniguide/vision/windows.h"

namespace omniguide::app {

using support::DefaultCameraPath;
using support::ImageEncoding;
using support::WriteImage;

namespace {

Json PointsJson(const vision::LineMeasurement& m) {
  Json points = Json::array();
  for (const vision::GuideLinePoint& p : m.points) {
    points.push_back({{"pixel1", {p.pixel1.x(), p.pixel1.y()}},
                      {"pixel2", {p.pixel2.x(), p.pixel2.y()}},
                      {"base", {p.base.x(), p.base.y(), p.base.z()}}});
  }
  return points;
}

// What the software is given: the design, or the camera a calibration file describes. An
// `as_built` block describes only the camera that takes the pictures.
Expected<optics::TwoMirrorCamera> SoftwareCamera(const optics::TwoMirrorCamera& camera,
                                                 const PerceiveArgs& args) {
  const optics::TwoMirrorCamera design = camera.Nominal();
  if (args.calibration_path.empty()) return design;
  OMNIGUIDE_ASSIGN_OR_RETURN(const calib::CameraCalibration calibration,
                             calib::LoadCalibrationYaml(args.calibration_path));
  return calib::ApplyCalibration(design, calibration, args.calibration_path);
}

Json ObstaclesJson(const vision::ObstacleDetectionResult& r) {
  Json list = Json::array();
  for (const vision::DetectedObstacle& d : r.obstacles) {
    const vision::ObstacleMeasurement& m = d.measurement;
    list.push_back({{"nearest_distance", m.nearest_distance},
                    {"nearest_distance_sigma", m.nearest_distance_sigma},
                    {"y_right", m.y_right},
                    {"y_left", m.y_left},
                    {"width", m.width()},
                    {"height", m.height},
                    {"height_is_lower_bound", d.height_open},
                    {"depth", m.depth},
                    {"flat", m.flat},
                    {"blocking", d.blocking},
                    {"scans", d.scans.size()}});
  }
  return list;
}

}  // namespace

namespace {

// The perception options the flags ask for; bad flags are refused with what is wrong.
Expected<vision::PerceptionOptions> PerceiveOptions(const SimArgs& sim_args,
                                                    const PerceiveArgs& args) {
  const bool from_world = !sim_args.world_path.empty();
  if (from_world == !args.image_path.empty()) {
    return Error::InvalidInput(
        "give either --world (a simulator frame) or --image (a frame from disk, with --camera)");
  }
  if (!args.annotate.empty()) {
    if (const auto encoding = ImageEncoding(args.annotate); !encoding) return encoding.error();
  }
  vision::PerceptionOptions options;
  if (args.method == "radial") {
    options.guide_line.method = vision::GuideLineMethod::kRadial;
  } else if (args.method == "window") {
    options.guide_line.method = vision::GuideLineMethod::kWindow;
  } else {
    return Error::InvalidInput("--method must be radial or window, got '" + args.method + "'");
  }
  const std::optional<CurbSide> side = CurbSideFromString(args.curb_side);
  if (!side) return Error::InvalidInput("--curb-side must be right or left");
  options.guide_line.curb_side = *side;
  if (!(args.gain > 0.0) || !std::isfinite(args.gain)) {
    return Error::InvalidInput("--gain must be > 0");
  }
  if (!(sim_args.exposure > 0.0) || !std::isfinite(sim_args.exposure)) {
    return Error::InvalidInput("--exposure must be > 0");
  }
  if (args.phase != "teach" && args.phase != "guide") {
    return Error::InvalidInput("--phase must be teach or guide, got '" + args.phase + "'");
  }
  if (args.sidewalk_width && !(*args.sidewalk_width >= 2.0 && *args.sidewalk_width <= 6.0)) {
    return Error::InvalidInput("--sidewalk-width must be 2-6 m");
  }
  return options;
}

// The frame to perceive and the perception calibrated for it.
struct PerceivedFrame {
  cv::Mat frame;
  std::optional<optics::TwoMirrorCamera> software_camera;
  std::optional<vision::TeachPerception> perception;
  Json source;
  double sidewalk_width = 3.0;  ///< m
  double curb_distance = 1.0;   ///< m, at the calibration frame
};

// A simulator frame: perception calibrated at the teach start (the world's start pose, time 0,
// with Alg. 5.1), then the frame rendered at --pose and --time.
Expected<PerceivedFrame> FrameFromWorld(const SimArgs& sim_args, const PerceiveArgs& args,
                                        vision::PerceptionOptions& options) {
  PerceivedFrame out;
  OMNIGUIDE_ASSIGN_OR_RETURN(const Pose2 pose, ParsePose(sim_args.pose));
  if (!(sim_args.time >= 0.0)) return Error::InvalidInput("--time must be >= 0 s");
  sim::SimulatorOptions sim_options;
  sim_options.render.threads = sim_args.threads;
  sim_options.guided_person = args.phase == "guide";
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::unique_ptr<sim::Simulator> simulator,
                             LoadSimulator(sim_args, sim_options));
  const sim::Simulator& sim = *simulator;
  const sim::World& world = sim.scene().world();
  options.guide_line.curb_side = world.curb.side;
  out.sidewalk_width = args.sidewalk_width.value_or(world.route.width);
  out.curb_distance = world.route.start_curb_distance;
  sim::RenderOptions render = sim_options.render;
  const auto grab = [&](double exposure) -> Expected<cv::Mat> {
    sim::RenderOptions r = render;
    r.exposure = exposure;
    return sim.RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, r);
  };
  OMNIGUIDE_ASSIGN_OR_RETURN(out.software_camera, SoftwareCamera(sim.camera_model(), args));
  OMNIGUIDE_ASSIGN_OR_RETURN(
      out.perception, vision::TeachPerception::Calibrate(
                          sim.RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, render), *out.software_camera,
                          world.route.start_curb_distance, options, grab));
  render.exposure = sim_args.exposure;
  render.gain = args.gain;
  out.frame = sim.RenderAt(pose, sim_args.time, render);
  out.source = {{"world", sim_args.world_path},
                {"pose", {pose.x, pose.y, RadToDeg(pose.yaw)}},
                {"time", sim_args.time}};
  return out;
}

// A frame from disk, perception calibrated on it or on --calibration-image.
Expected<PerceivedFrame> FrameFromDisk(const SimArgs& sim_args, const PerceiveArgs& args,
                                       const vision::PerceptionOptions& options) {
  PerceivedFrame out;
  out.sidewalk_width = args.sidewalk_width.value_or(3.0);
  out.curb_distance = args.curb_distance;
  if (sim_args.camera_path.empty()) {
    return Error::InvalidInput("--image needs --camera FILE (the camera that took it)");
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(const optics::TwoMirrorCamera camera,
                             optics::LoadCameraYaml(sim_args.camera_path));
  OMNIGUIDE_ASSIGN_OR_RETURN(out.software_camera, SoftwareCamera(camera, args));
  out.frame = cv::imread(args.image_path, cv::IMREAD_COLOR);
  if (out.frame.empty()) return Error::InvalidInput("cannot read image '" + args.image_path + "'");
  cv::Mat calibration_frame = out.frame;
  if (!args.calibration_image_path.empty()) {
    calibration_frame = cv::imread(args.calibration_image_path, cv::IMREAD_COLOR);
    if (calibration_frame.empty()) {
      return Error::InvalidInput("cannot read image '" + args.calibration_image_path + "'");
    }
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(
      out.perception, vision::TeachPerception::Calibrate(calibration_frame, *out.software_camera,
                                                         args.curb_distance, options));
  out.source = {{"image", args.image_path}};
  return out;
}

Json PerceiveJson(const PerceivedFrame& in, const PerceiveArgs& args, double exposure,
                  const vision::PerceptionResult& result, const vision::SidewalkStrip& strip,
                  const vision::ObstacleDetectionResult& obstacles) {
  const vision::GuideLineResult& g = result.guide_line;
  Json guide = {{"found", g.found},
                {"method", args.method},
                {"gamma", g.found ? Json(g.gamma) : Json(nullptr)},
                {"distance", g.found ? Json(g.distance) : Json(nullptr)},
                {"ahead", g.ahead},
                {"ahead_distance", g.ahead ? Json(g.ahead_distance) : Json(nullptr)},
                {"points", PointsJson(g)},
                {"kept", g.kept.size()}};
  if (!g.found) guide["reason"] = g.reason;
  Json regions = Json::object();
  for (const vision::RegionDetection& r : result.hand.regions) {
    regions[vision::ToString(r.region)] = {
        {"hand", r.hand}, {"skin_samples", r.skin}, {"blob_samples", r.blob}, {"reason", r.reason}};
  }
  Json hand = {{"command", vision::ToString(result.hand.sighting)},
               {"regions", regions},
               {"luminance", result.hand.luminance},
               {"luminance_threshold", result.hand.luminance_threshold}};
  if (!result.hand.note.empty()) hand["note"] = result.hand.note;
  const Json exposure_json = {{"intensity", result.intensity},
                              {"base_intensity", in.perception->base_intensity()},
                              {"exposure", exposure},
                              {"next_exposure", result.next_exposure}};
  return Json{
      {"version", 1},
      {"source", in.source},
      {"guide_line", guide},
      {"hand", hand},
      {"exposure", exposure_json},
      {"sidewalk_strip", {{"right", strip.right}, {"left", strip.left}, {"slope", strip.slope}}},
      {"obstacles", ObstaclesJson(obstacles)}};
}

std::string PerceiveText(const PerceivedFrame& in, const vision::PerceptionResult& result,
                         const vision::ObstacleDetectionResult& obstacles) {
  const vision::GuideLineResult& g = result.guide_line;
  std::string text =
      g.found
          ? fmt::format("guide line: gamma {:+.2f} deg, distance {:.3f} m ({} of {} points kept)\n",
                        RadToDeg(g.gamma), g.distance, g.kept.size(), g.points.size())
          : "guide line: not found (" + g.reason + ")\n";
  text += "curb ahead: " +
          (g.ahead ? fmt::format("yes, {:.2f} m (a corner)", g.ahead_distance) : "no") + "\n";
  text += "hand: " + std::string(vision::ToString(result.hand.sighting)) +
          (result.hand.note.empty() ? "" : " (" + result.hand.note + ")") + "\n";
  text += fmt::format("exposure: window intensity {:.1f} (base {:.1f}), next exposure {:.3f}\n",
                      result.intensity, in.perception->base_intensity(), result.next_exposure);
  if (obstacles.obstacles.empty()) text += "obstacles: none on the sidewalk ahead\n";
  for (const vision::DetectedObstacle& d : obstacles.obstacles) {
    const vision::ObstacleMeasurement& m = d.measurement;
    text += fmt::format(
        "obstacle: {:.2f} m ahead, y {:+.2f} to {:+.2f} m ({:.2f} m wide), {} {:.2f} m tall{}\n",
        m.nearest_distance, m.y_right, m.y_left, m.width(), d.height_open ? "at least" : "",
        m.height,
        m.flat       ? ", flat: driven over"
        : d.blocking ? ", blocking"
                     : ", beside the path");
  }
  return text;
}

}  // namespace

int RunPerceive(const SimArgs& sim_args, const PerceiveArgs& args, const Streams& io) {
  Expected<vision::PerceptionOptions> checked = PerceiveOptions(sim_args, args);
  if (!checked) return Fail(io, checked.error());
  vision::PerceptionOptions options = *checked;
  std::vector<vision::ThesisWindow> thesis_windows;
  if (!args.thesis_windows.empty()) {
    Expected<std::vector<vision::ThesisWindow>> loaded =
        vision::LoadThesisWindows(args.thesis_windows);
    if (!loaded) return Fail(io, loaded.error());
    thesis_windows = std::move(*loaded);
  }
  Expected<PerceivedFrame> in = !sim_args.world_path.empty()
                                    ? FrameFromWorld(sim_args, args, options)
                                    : FrameFromDisk(sim_args, args, options);
  if (!in) return Fail(io, in.error());
  // A frame of another size is no crash: every part reports why it found nothing.
  const vision::PerceptionResult result = in->perception->Perceive(in->frame, sim_args.exposure);
  const vision::GuideLineResult& g = result.guide_line;
  // Obstacles ahead (§6.2.2) on the sidewalk strip the guide line places.
  Expected<vision::ObstacleDetector> detector =
      vision::ObstacleDetector::Create(*in->software_camera);
  if (!detector) return Fail(io, detector.error());
  const vision::PavingColours paving =
      vision::PavingColours::Build(in->perception->colours().sidewalk);
  const vision::SidewalkStrip strip =
      vision::StripFromGuideLine(g.found, g.gamma, g.distance, options.guide_line.curb_side,
                                 in->curb_distance, in->sidewalk_width);
  Expected<vision::ObstacleDetectionResult> obstacles = detector->Detect(in->frame, paving, strip);
  if (!obstacles) return Fail(io, obstacles.error());
  if (!args.annotate.empty()) {
    cv::Mat figure =
        report::RenderPerceptionFigure(in->frame, *in->perception, result, thesis_windows);
    report::DrawObstacles(figure, *obstacles);
    if (Status s = WriteImage(args.annotate, figure); !s) return Fail(io, s.error());
    io.err << "omniguide: wrote " << args.annotate << "\n";
  }
  if (sim_args.json) {
    io.out << PerceiveJson(*in, args, sim_args.exposure, result, strip, *obstacles).dump(2) << "\n";
  } else {
    io.out << PerceiveText(*in, result, *obstacles);
  }
  return kExitOk;
}

void AddPerceiveVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  struct Flags {
    SimArgs sim;
    PerceiveArgs perceive;
    std::uint64_t seed = 0;
  };
  auto args = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "perceive",
      "One teach-perception cycle (exposure, hand on the enclosure, curb guide line) on a "
      "simulator frame (--world) or a frame from disk (--image --camera)");
  CLI::Option* world =
      cmd->add_option("--world", args->sim.world_path,
                      "world.yaml: calibrate at its start pose, then render --pose")
          ->check(CLI::ExistingFile);
  cmd->add_option("--camera", args->sim.camera_path,
                  "camera.yaml (default with --world: the shipped camera)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--pose", args->sim.pose, "robot pose X,Y,YAW (m, m, deg), --world")
      ->capture_default_str();
  cmd->add_option("--time", args->sim.time, "simulated time (s): light, hands")
      ->capture_default_str();
  CLI::Option* seed = cmd->add_option("--seed", args->seed, "noise seed (default: the world's)");
  cmd->add_option("--gain", args->perceive.gain, "global light multiplier (--world)")
      ->capture_default_str();
  cmd->add_option("--exposure", args->sim.exposure, "exposure of the frame")->capture_default_str();
  cmd->add_option("--threads", args->sim.threads, "render threads")->capture_default_str();
  cmd->add_option("--calibration", args->perceive.calibration_path,
                  "calibration.yaml from `omniguide calibrate-camera --method model`: the "
                  "software uses the calibrated camera instead of the design")
      ->check(CLI::ExistingFile);
  cmd->add_option("--image", args->perceive.image_path, "frame from disk (PNG/JPEG)")
      ->check(CLI::ExistingFile)
      ->excludes(world);
  cmd->add_option("--calibration-image", args->perceive.calibration_image_path,
                  "frame taken at the teach start (default: --image itself)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--curb-distance", args->perceive.curb_distance,
                  "m from the robot to the curb in the calibration frame (--image)")
      ->capture_default_str();
  cmd->add_option("--curb-side", args->perceive.curb_side, "right or left (--image)")
      ->capture_default_str();
  cmd->add_option("--method", args->perceive.method, "guide line: radial or window")
      ->capture_default_str();
  cmd->add_option("--annotate", args->perceive.annotate,
                  "write the annotated frame (.png or .jpg)");
  cmd->add_option("--thesis-windows", args->perceive.thesis_windows,
                  "draw the thesis's pixel rectangles too (config/thesis_windows.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--phase", args->perceive.phase,
                  "teach or guide: guide adds the world's guide-time obstacles and "
                  "pedestrians (phase: guide) and the guided person (--world)")
      ->capture_default_str();
  cmd->add_option("--sidewalk-width", args->perceive.sidewalk_width,
                  "m, for the obstacle search's far edge (default: the world's, or 3.0 "
                  "with --image)");
  cmd->add_flag("--json", args->sim.json,
                "print JSON: guide_line.{found,gamma,distance,ahead,reason}, "
                "hand.command, exposure, obstacles[] (D0, extent, height, blocking)");
  verbs.push_back({cmd, [args, seed, io] {
                     if (seed->count() > 0) args->sim.seed = args->seed;
                     return RunPerceive(args->sim, args->perceive, io);
                   }});
}

}  // namespace omniguide::app
