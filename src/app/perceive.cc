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

#include "app/support.h"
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

int RunPerceive(const SimArgs& sim_args, const PerceiveArgs& args, const Streams& io) {
  const bool from_world = !sim_args.world_path.empty();
  if (from_world == !args.image_path.empty()) {
    return Fail(io, Error::InvalidInput("give either --world (a simulator frame) or --image "
                                        "(a frame from disk, with --camera)"));
  }
  if (!args.annotate.empty()) {
    if (const auto encoding = ImageEncoding(args.annotate); !encoding) {
      return Fail(io, encoding.error());
    }
  }
  vision::PerceptionOptions options;
  if (args.method == "radial") {
    options.guide_line.method = vision::GuideLineMethod::kRadial;
  } else if (args.method == "window") {
    options.guide_line.method = vision::GuideLineMethod::kWindow;
  } else {
    return Fail(
        io, Error::InvalidInput("--method must be radial or window, got '" + args.method + "'"));
  }
  if (args.curb_side != "right" && args.curb_side != "left") {
    return Fail(io, Error::InvalidInput("--curb-side must be right or left"));
  }
  options.guide_line.curb_on_right = args.curb_side == "right";
  if (!(args.gain > 0.0) || !std::isfinite(args.gain)) {
    return Fail(io, Error::InvalidInput("--gain must be > 0"));
  }
  if (!(sim_args.exposure > 0.0) || !std::isfinite(sim_args.exposure)) {
    return Fail(io, Error::InvalidInput("--exposure must be > 0"));
  }
  if (args.phase != "teach" && args.phase != "guide") {
    return Fail(io,
                Error::InvalidInput("--phase must be teach or guide, got '" + args.phase + "'"));
  }
  if (args.sidewalk_width && !(*args.sidewalk_width >= 2.0 && *args.sidewalk_width <= 6.0)) {
    return Fail(io, Error::InvalidInput("--sidewalk-width must be 2-6 m"));
  }
  double sidewalk_width = args.sidewalk_width.value_or(3.0);
  double curb_distance = args.curb_distance;
  std::vector<vision::ThesisWindow> thesis_windows;
  if (!args.thesis_windows.empty()) {
    Expected<std::vector<vision::ThesisWindow>> loaded =
        vision::LoadThesisWindows(args.thesis_windows);
    if (!loaded) return Fail(io, loaded.error());
    thesis_windows = std::move(*loaded);
  }

  cv::Mat frame;
  std::optional<optics::TwoMirrorCamera> software_camera;
  std::optional<vision::TeachPerception> perception;
  Json source;
  if (from_world) {
    Expected<Pose2> pose = ParsePose(sim_args.pose);
    if (!pose) return Fail(io, pose.error());
    if (!(sim_args.time >= 0.0)) return Fail(io, Error::InvalidInput("--time must be >= 0 s"));
    sim::SimulatorOptions sim_options;
    sim_options.render.threads = sim_args.threads;
    sim_options.guided_person = args.phase == "guide";
    Expected<std::unique_ptr<sim::Simulator>> simulator = LoadSimulator(sim_args, sim_options);
    if (!simulator) return Fail(io, simulator.error());
    const sim::Simulator& sim = **simulator;
    options.guide_line.curb_on_right = sim.scene().world().curb.side == sim::CurbSide::kRight;
    if (!args.sidewalk_width) sidewalk_width = sim.scene().world().route.width;
    curb_distance = sim.scene().world().route.start_curb_distance;
    // Calibration at the teach start (the world's start pose, time 0), with Alg. 5.1.
    sim::RenderOptions render = sim_options.render;
    const auto grab = [&](double exposure) -> Expected<cv::Mat> {
      sim::RenderOptions r = render;
      r.exposure = exposure;
      return sim.RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, r);
    };
    Expected<optics::TwoMirrorCamera> software = SoftwareCamera(sim.camera_model(), args);
    if (!software) return Fail(io, software.error());
    software_camera = std::move(*software);
    Expected<vision::TeachPerception> calibrated = vision::TeachPerception::Calibrate(
        sim.RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, render), *software_camera,
        sim.scene().world().route.start_curb_distance, options, grab);
    if (!calibrated) return Fail(io, calibrated.error());
    perception = std::move(*calibrated);
    render.exposure = sim_args.exposure;
    render.gain = args.gain;
    frame = sim.RenderAt(*pose, sim_args.time, render);
    source = {{"world", sim_args.world_path},
              {"pose", {pose->x, pose->y, RadToDeg(pose->yaw)}},
              {"time", sim_args.time}};
  } else {
    if (sim_args.camera_path.empty()) {
      return Fail(io, Error::InvalidInput("--image needs --camera FILE (the camera that took it)"));
    }
    Expected<optics::TwoMirrorCamera> camera = optics::LoadCameraYaml(sim_args.camera_path);
    if (!camera) return Fail(io, camera.error());
    Expected<optics::TwoMirrorCamera> software = SoftwareCamera(*camera, args);
    if (!software) return Fail(io, software.error());
    software_camera = std::move(*software);
    frame = cv::imread(args.image_path, cv::IMREAD_COLOR);
    if (frame.empty()) {
      return Fail(io, Error::InvalidInput("cannot read image '" + args.image_path + "'"));
    }
    cv::Mat calibration_frame = frame;
    if (!args.calibration_image_path.empty()) {
      calibration_frame = cv::imread(args.calibration_image_path, cv::IMREAD_COLOR);
      if (calibration_frame.empty()) {
        return Fail(io,
                    Error::InvalidInput("cannot read image '" + args.calibration_image_path + "'"));
      }
    }
    Expected<vision::TeachPerception> calibrated = vision::TeachPerception::Calibrate(
        calibration_frame, *software_camera, args.curb_distance, options);
    if (!calibrated) return Fail(io, calibrated.error());
    perception = std::move(*calibrated);
    source = {{"image", args.image_path}};
  }

  // A frame of another size is no crash: every part reports why it found nothing.
  const vision::PerceptionResult result = perception->Perceive(frame, sim_args.exposure);
  const vision::GuideLineResult& g = result.guide_line;
  // Obstacles ahead (§6.2.2) on the sidewalk strip the guide line places.
  Expected<vision::ObstacleDetector> detector = vision::ObstacleDetector::Create(*software_camera);
  if (!detector) return Fail(io, detector.error());
  const vision::PavingColours paving = vision::PavingColours::Build(perception->colours().sidewalk);
  const vision::SidewalkStrip strip =
      vision::StripFromGuideLine(g.found, g.gamma, g.distance, options.guide_line.curb_on_right,
                                 curb_distance, sidewalk_width);
  Expected<vision::ObstacleDetectionResult> obstacles = detector->Detect(frame, paving, strip);
  if (!obstacles) return Fail(io, obstacles.error());
  if (!args.annotate.empty()) {
    cv::Mat figure = report::RenderPerceptionFigure(frame, *perception, result, thesis_windows);
    report::DrawObstacles(figure, *obstacles);
    if (Status s = WriteImage(args.annotate, figure); !s) return Fail(io, s.error());
    io.err << "omniguide: wrote " << args.annotate << "\n";
  }
  if (sim_args.json) {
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
      regions[vision::ToString(r.region)] = {{"hand", r.hand},
                                             {"skin_samples", r.skin},
                                             {"blob_samples", r.blob},
                                             {"reason", r.reason}};
    }
    Json hand = {{"command", vision::ToString(result.hand.sighting)},
                 {"regions", regions},
                 {"luminance", result.hand.luminance},
                 {"luminance_threshold", result.hand.luminance_threshold}};
    if (!result.hand.note.empty()) hand["note"] = result.hand.note;
    const Json exposure = {{"intensity", result.intensity},
                           {"base_intensity", perception->base_intensity()},
                           {"exposure", sim_args.exposure},
                           {"next_exposure", result.next_exposure}};
    io.out << Json{{"version", 1},
                   {"source", source},
                   {"guide_line", guide},
                   {"hand", hand},
                   {"exposure", exposure},
                   {"sidewalk_strip",
                    {{"right", strip.right}, {"left", strip.left}, {"slope", strip.slope}}},
                   {"obstacles", ObstaclesJson(*obstacles)}}
                  .dump(2)
           << "\n";
    return kExitOk;
  }
  if (g.found) {
    io.out << fmt::format(
        "guide line: gamma {:+.2f} deg, distance {:.3f} m ({} of {} points kept)\n",
        RadToDeg(g.gamma), g.distance, g.kept.size(), g.points.size());
  } else {
    io.out << "guide line: not found (" << g.reason << ")\n";
  }
  io.out << "curb ahead: "
         << (g.ahead ? fmt::format("yes, {:.2f} m (a corner)", g.ahead_distance) : "no") << "\n";
  io.out << "hand: " << vision::ToString(result.hand.sighting)
         << (result.hand.note.empty() ? "" : " (" + result.hand.note + ")") << "\n";
  io.out << fmt::format("exposure: window intensity {:.1f} (base {:.1f}), next exposure {:.3f}\n",
                        result.intensity, perception->base_intensity(), result.next_exposure);
  if (obstacles->obstacles.empty()) io.out << "obstacles: none on the sidewalk ahead\n";
  for (const vision::DetectedObstacle& d : obstacles->obstacles) {
    const vision::ObstacleMeasurement& m = d.measurement;
    io.out << fmt::format(
        "obstacle: {:.2f} m ahead, y {:+.2f} to {:+.2f} m ({:.2f} m wide), {} {:.2f} m tall{}\n",
        m.nearest_distance, m.y_right, m.y_left, m.width(), d.height_open ? "at least" : "",
        m.height,
        m.flat       ? ", flat: driven over"
        : d.blocking ? ", blocking"
                     : ", beside the path");
  }
  return kExitOk;
}

}  // namespace omniguide::app
