// `omniguide calibrate-camera`: the two-mirror camera calibrated from landmarks:
// the thesis's pano-mapping (Alg. 4.2) or the physical two-mirror model, from a simulated rig
// or from landmark detections on disk; the calibration file, a report and the figures.
#include <fmt/format.h>

#include <unistd.h>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <optional>

#include <opencv2/imgcodecs.hpp>
#include "app/verbs.h"
#include "omniguide/app/support.h"
#include "omniguide/calib/alignment_check.h"
#include "omniguide/calib/board_detection.h"
#include "omniguide/calib/calibration_io.h"
#include "omniguide/calib/landmark_detection.h"
#include "omniguide/calib/landmark_rig.h"
#include "omniguide/calib/mei_export.h"
#include "omniguide/calib/pano_mapping.h"
#include "omniguide/calib/two_mirror_fit.h"
#include "omniguide/core/text_io.h"
#include "omniguide/core/units.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/report/error_figure.h"
#include "omniguide/sim/calibration_scene.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/sim/world.h"

namespace omniguide::app {
namespace {

using optics::MirrorId;
constexpr MirrorId kMirrors[] = {MirrorId::kMirror1, MirrorId::kMirror2};
using calib::kMirrorKeys;
constexpr double kArrowGain = 20.0;  // residual arrows drawn 20× their length
// The simulated checkerboard session: four boards a frame, 1.4 m out and 30 % nearer and
// farther in turn, at −21° ± 3.4° from O₁: whole in Mirror 1's band (from −36°); Mirror 2 (up
// to ≈ −7° at 1.4 m) sees the farther ones whole. One range left the design camera's fit at
// 1.26× the noise floor on Table 4.4 (docs/calibration.md).
constexpr int kBoardsPerFrame = 4;
constexpr double kBoardRange = 1.4, kBoardElevation = -0.37, kBoardSpread = 0.06,
                 kBoardRangeShare = 0.3;

Expected<std::vector<Eigen::Vector3d>> RigLandmarks(const std::string& name,
                                                    const std::string& flag) {
  if (name == "table44") return calib::ThesisTable44Landmarks();
  if (name == "ring") return calib::RingRigLandmarks();
  return Error::InvalidInput(flag + " must be table44 or ring, got '" + name + "'");
}

// Landmark detections from a CSV: x_m,y_m,z_m,u1_px,v1_px,u2_px,v2_px (nan: not seen there).
Expected<std::vector<calib::LandmarkDetection>> ReadDetections(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error::Io("cannot read '" + path + "'");
  CsvReadOptions options;
  options.columns = 7;
  options.allow_non_finite = true;
  OMNIGUIDE_ASSIGN_OR_RETURN(const CsvTable table, ReadNumericCsv(in, path, options));
  std::vector<calib::LandmarkDetection> detections;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const std::vector<double>& row = table.rows[i];
    const std::string where = path + " line " + std::to_string(table.line_numbers[i]);
    calib::LandmarkDetection d;
    d.position = {row[0], row[1], row[2]};
    if (!d.position.allFinite())
      return Error::InvalidInput(where + ": the landmark's x, y, z must be finite");
    for (int m = 0; m < 2; ++m) {
      const double u = row[3 + 2 * m], v = row[4 + 2 * m];
      if (std::isnan(u) && std::isnan(v)) continue;
      if (!std::isfinite(u) || !std::isfinite(v)) {
        return Error::InvalidInput(where + ": " + kMirrorKeys[m] +
                                   " pixel must be two finite numbers or nan,nan (not seen)");
      }
      d.pixel[m] = Eigen::Vector2d(u, v);
    }
    detections.push_back(d);
  }
  if (detections.empty()) return Error::InvalidInput(path + ": no landmark detections");
  return detections;
}

cv::Point ToPoint(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

// Per-landmark residual arrows (detection → where the calibration puts the landmark).
cv::Mat ResidualFigure(
    const optics::TwoMirrorCamera& design, const std::vector<calib::LandmarkDetection>& detections,
    const std::function<std::optional<Eigen::Vector2d>(const Eigen::Vector3d&, int)>& predict,
    const std::string& title) {
  cv::Mat image(design.config().height, design.config().width, CV_8UC3, cv::Scalar(30, 30, 30));
  for (const MirrorId id : kMirrors) {
    cv::circle(image, ToPoint(design.principal_point()),
               static_cast<int>(std::lround(design.rim_image_radius_px(id))),
               cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
  }
  const cv::Scalar colours[] = {cv::Scalar(80, 200, 255), cv::Scalar(255, 200, 80)};
  for (const calib::LandmarkDetection& d : detections) {
    for (int m = 0; m < 2; ++m) {
      if (!d.pixel[m]) continue;
      const std::optional<Eigen::Vector2d> q = predict(d.position, m);
      cv::circle(image, ToPoint(*d.pixel[m]), 2, colours[m], cv::FILLED, cv::LINE_AA);
      if (!q) continue;
      cv::arrowedLine(image, ToPoint(*d.pixel[m]),
                      ToPoint(*d.pixel[m] + kArrowGain * (*q - *d.pixel[m])), colours[m], 1,
                      cv::LINE_AA, 0, 0.2);
    }
  }
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(image, title, {20, 36}, font, 0.8, cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  cv::putText(image,
              fmt::format("arrows: detection -> calibrated reprojection, x{:g}; orange "
                          "mirror 1, blue mirror 2",
                          kArrowGain),
              {20, 66}, font, 0.55, cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
  return image;
}

// Each pixel's elevation (rad) from the model: BackProject through the mirror at the pixel.
cv::Mat ModelElevationFigure(const optics::TwoMirrorCamera& camera, double low, double high) {
  cv::Mat image(camera.config().height, camera.config().width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const std::optional<MirrorId> id = camera.MirrorAtPixel({u, v});
      if (!id) continue;
      const std::optional<optics::MirrorRay> ray = camera.BackProject({u, v}, *id);
      if (!ray) continue;
      const double s = std::clamp((ray->elevation - low) / (high - low), 0.0, 1.0);
      const auto level = static_cast<unsigned char>(std::lround(235.0 * (1.0 - s)));
      image.at<cv::Vec3b>(v, u) = cv::Vec3b(level, level, 235);
    }
  }
  return image;
}

Json ErrorsJson(const calib::LocationErrors& e) {
  return {{"mean_3d_error_m", e.mean},
          {"median_3d_error_m", e.median},
          {"max_3d_error_m", e.max},
          {"located", e.located},
          {"landmarks", e.landmarks}};
}

}  // namespace

namespace {

// The calibration, cut along its stages: input (the landmarks or checkerboard sightings, the
// frame they came from, the held-out landmarks) → fit (the model or the pano-mapping tables)
// → held-out errors → alignment checks → the report. Each stage reads what the ones before it
// left here.
struct CalibrationRun {
  CalibrationRun(const CalibrateCameraArgs& a, const Streams& s, std::string path,
                 const optics::TwoMirrorCamera& camera)
      : args(a), io(s), camera_path(std::move(path)), truth(camera), design(camera.Nominal()) {}

  const CalibrateCameraArgs& args;
  const Streams& io;
  // Input.
  std::string camera_path;
  optics::TwoMirrorCamera truth;   ///< the camera that takes the pictures (as built)
  optics::TwoMirrorCamera design;  ///< what the calibration starts from
  bool model_method = false, boards_mode = false, simulated = false;
  std::vector<calib::LandmarkDetection> detections;
  std::vector<Eigen::Vector3d> holdout;
  std::string holdout_rig;
  Json detection_json;
  cv::Mat rig_frame;  ///< the frame the landmarks or boards came from (empty: none)
  calib::BoardLayout board_layout;
  std::vector<calib::BoardSighting> sightings;
  // Fit.
  calib::CameraCalibration calibration;
  std::optional<optics::TwoMirrorCamera> fitted_camera;
  std::optional<calib::TwoMirrorFit> fit;
  std::optional<calib::PanoMapping> pano;
  std::array<int, 2> points{};
  std::array<double, 2> rms{};
  std::array<std::optional<calib::MeiExport>, 2> mei_exports;
  // Held-out errors: Table 4.4/4.5 style rows, one trial.
  std::vector<std::vector<std::string>> table_rows;

  /// How the calibration predicts a landmark's pixel in mirror m.
  std::optional<Eigen::Vector2d> Predict(const Eigen::Vector3d& p, int m) const {
    if (fitted_camera) return fitted_camera->ProjectExact(p, kMirrors[m]);
    // Pano-mapping: the landmark's elevation mapped by f_r along its azimuth about the centre.
    const calib::MirrorPanoMapping& table = pano->mirror[m];
    const Eigen::Vector3d q = p - design.focus(kMirrors[m]);
    const double alpha = std::atan2(q.z(), q.head<2>().norm()), theta = std::atan2(q.x(), q.y());
    return table.centre + table.f_r(alpha) * Eigen::Vector2d(std::sin(theta), std::cos(theta));
  }
  /// How it locates a landmark from its two pixels.
  calib::LandmarkLocator Locator() const {
    if (fitted_camera) return calib::TriangulationLocator(*fitted_camera);
    return calib::LandmarkLocator([this](const Eigen::Vector2d& q1, const Eigen::Vector2d& q2) {
      return pano->Locate(q1, q2);
    });
  }
};

Status CheckCalibrateArgs(const CalibrateCameraArgs& args) {
  if (args.method != "model" && args.method != "pano-mapping") {
    return Error::InvalidInput("--method must be model or pano-mapping, got '" + args.method + "'");
  }
  if (!(args.noise_px >= 0.0) || args.noise_px > 20.0) {
    return Error::InvalidInput("--noise must be in [0, 20] px");
  }
  if (args.trials < 1 || args.trials > 1000) {
    return Error::InvalidInput("--trials must be in [1, 1000]");
  }
  // Simulated: the truth (the camera file's as_built block) is known and held-out landmarks can
  // be imaged afresh. From disk (detections or a frame of the rig) only the landmarks' own
  // positions are.
  if (!args.detections_path.empty() && (args.detect || !args.rig_image_path.empty())) {
    return Error::InvalidInput("--detections replaces the rig: drop --detect and --rig-image");
  }
  if (args.rig == "checkerboard" || !args.board_images.empty()) {
    if (args.method != "model") {
      return Error::InvalidInput(
          "--method pano-mapping needs landmarks at known positions; checkerboards calibrate "
          "--method model (the boards' poses are fitted with the camera)");
    }
    if (!args.detections_path.empty() || args.detect || !args.rig_image_path.empty()) {
      return Error::InvalidInput(
          "checkerboards replace the landmark rig: drop --detections, --detect and --rig-image");
    }
    if (args.board_frames < 1 || args.board_frames > 100) {
      return Error::InvalidInput("--board-frames must be in [1, 100]");
    }
  }
  return Status::Ok();
}

// The checkerboard frames (from disk, or the simulated session rendered through the camera as
// built) and the boards found in them.
Status ReadBoards(CalibrationRun& run) {
  const CalibrateCameraArgs& args = run.args;
  OMNIGUIDE_ASSIGN_OR_RETURN(run.board_layout, calib::ParseBoardLayout(args.board, "--board"));
  std::vector<cv::Mat> frames;
  for (const std::string& path : args.board_images) {
    frames.push_back(cv::imread(path, cv::IMREAD_COLOR));
    if (frames.back().empty()) return Error::InvalidInput("cannot read image '" + path + "'");
  }
  if (frames.empty()) {
    OMNIGUIDE_ASSIGN_OR_RETURN(
        const std::string scenery,
        support::ShippedFile("config/worlds/straight_short.yaml", "--rig checkerboard"));
    OMNIGUIDE_ASSIGN_OR_RETURN(const sim::World world, sim::LoadWorldYaml(scenery));
    const bool show_progress = isatty(STDERR_FILENO) != 0;
    const calib::BoardLayout& b = run.board_layout;
    const std::vector<std::vector<sim::Checkerboard>> session = sim::CheckerboardSession(
        args.board_frames, kBoardsPerFrame, b.squares_x, b.squares_y, b.square, kBoardRange,
        kBoardElevation, kBoardSpread, kBoardRangeShare);
    for (std::size_t f = 0; f < session.size(); ++f) {
      sim::CalibrationSceneOptions scene;
      scene.noise_key = args.seed + f;
      if (show_progress) {
        run.io.err << fmt::format("  rendering checkerboard frame {} of {}\r", f + 1,
                                  session.size())
                   << std::flush;
      }
      OMNIGUIDE_ASSIGN_OR_RETURN(
          cv::Mat frame, sim::RenderCalibrationScene(run.truth, world, {}, scene, session[f]));
      frames.push_back(std::move(frame));
    }
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(const calib::BoardDetector detector,
                             calib::BoardDetector::Create(run.design, run.board_layout));
  Json per_frame = Json::array();
  std::array<int, 2> corners{};
  for (std::size_t f = 0; f < frames.size(); ++f) {
    OMNIGUIDE_ASSIGN_OR_RETURN(std::vector<calib::BoardSighting> found,
                               detector.Detect(frames[f], static_cast<int>(f)));
    per_frame.push_back(found.size());
    for (calib::BoardSighting& s : found) {
      for (int m = 0; m < 2; ++m) corners[m] += s.corners_seen(m);
      run.sightings.push_back(std::move(s));
    }
  }
  if (run.sightings.empty()) {
    return Error::InvalidInput(fmt::format(
        "no {}x{}-square checkerboard found in any of the {} frames (is --board right? a "
        "board must be whole in a mirror's view)",
        run.board_layout.squares_x, run.board_layout.squares_y, frames.size()));
  }
  run.detection_json = {
      {"source", args.board_images.empty() ? Json("rendered") : Json(args.board_images)},
      {"board", args.board},
      {"frames", frames.size()},
      {"boards_per_frame", per_frame},
      {"corners", {{"mirror1", corners[0]}, {"mirror2", corners[1]}}}};
  run.rig_frame = frames.front();  // the alignment checks' frame
  return Status::Ok();
}

// The landmarks: projected with noise (simulated), found in a frame of the rig (rendered or
// --rig-image), or read from --detections.
Status ReadLandmarks(CalibrationRun& run) {
  const CalibrateCameraArgs& args = run.args;
  if (!args.detections_path.empty()) {
    OMNIGUIDE_ASSIGN_OR_RETURN(run.detections, ReadDetections(args.detections_path));
    return Status::Ok();
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::vector<Eigen::Vector3d> rig,
                             RigLandmarks(args.rig, "--rig"));
  if (!args.detect && args.rig_image_path.empty()) {
    run.detections = calib::DetectLandmarksExactly(run.truth, rig, args.noise_px, args.seed);
    return Status::Ok();
  }
  // The rig's markers found in a frame: the simulator's (the camera on a stand in the shipped
  // straight_short scenery) or --rig-image.
  if (!args.rig_image_path.empty()) {
    run.rig_frame = cv::imread(args.rig_image_path, cv::IMREAD_COLOR);
    if (run.rig_frame.empty()) {
      return Error::InvalidInput("cannot read image '" + args.rig_image_path + "'");
    }
  } else {
    OMNIGUIDE_ASSIGN_OR_RETURN(
        const std::string scenery,
        support::ShippedFile("config/worlds/straight_short.yaml", "--detect"));
    OMNIGUIDE_ASSIGN_OR_RETURN(const sim::World world, sim::LoadWorldYaml(scenery));
    sim::CalibrationSceneOptions scene;
    scene.noise_key = args.seed;
    OMNIGUIDE_ASSIGN_OR_RETURN(run.rig_frame,
                               sim::RenderCalibrationScene(run.truth, world, rig, scene));
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(const calib::LandmarkImageResult found,
                             calib::DetectLandmarksInImage(run.rig_frame, run.design, rig));
  run.detections = found.detections;
  run.detection_json = {{"source", args.rig_image_path.empty() ? "rendered" : args.rig_image_path},
                        {"blobs", found.blobs},
                        {"matched", {{"mirror1", found.matched[0]}, {"mirror2", found.matched[1]}}},
                        {"image_shift_px",
                         {{"mirror1", {found.shift_px[0].x(), found.shift_px[0].y()}},
                          {"mirror2", {found.shift_px[1].x(), found.shift_px[1].y()}}}}};
  return Status::Ok();
}

// Stage 1: what the calibration is made from.
Status ReadInput(CalibrationRun& run) {
  const CalibrateCameraArgs& args = run.args;
  if (Status s = CheckCalibrateArgs(args); !s) return s;
  run.model_method = args.method == "model";
  run.boards_mode = args.rig == "checkerboard" || !args.board_images.empty();
  run.simulated =
      args.detections_path.empty() && args.rig_image_path.empty() && args.board_images.empty();
  if (Status s = run.boards_mode ? ReadBoards(run) : ReadLandmarks(run); !s) return s;
  // The frame the calibration came from, in the report: the checkerboards' first, or the rig's.
  if (!args.report.empty() && !run.rig_frame.empty()) {
    if (Status st = EnsureDirectory(args.report); !st) return st;
    if (Status st = support::WriteImage(
            args.report + (run.boards_mode ? "/boards.png" : "/rig.png"), run.rig_frame);
        !st) {
      return st;
    }
  }
  run.holdout_rig = args.holdout.empty() ? "table44" : args.holdout;
  if (run.simulated && run.holdout_rig != "none") {
    OMNIGUIDE_ASSIGN_OR_RETURN(run.holdout, RigLandmarks(run.holdout_rig, "--holdout"));
  }
  return Status::Ok();
}

// Stage 2: the calibration (the physical model by Ceres, or Alg. 4.2's tables).
Status FitCalibration(CalibrationRun& run) {
  calib::CameraCalibration& calibration = run.calibration;
  calibration.width = run.design.config().width;
  calibration.height = run.design.config().height;
  calibration.mirror1 = run.design.config().mirror1;
  calibration.mirror2 = run.design.config().mirror2;
  if (!run.model_method) {
    OMNIGUIDE_ASSIGN_OR_RETURN(run.pano, calib::FitPanoMapping(run.detections, run.design));
    calibration.method = calib::CalibrationMethod::kPanoMapping;
    calibration.pano_mapping = run.pano;
    for (int m = 0; m < 2; ++m) {
      run.points[m] = run.pano->mirror[m].landmarks;
      run.rms[m] =
          std::hypot(run.pano->mirror[m].rms_radial_px, run.pano->mirror[m].rms_tangential_px);
    }
    return Status::Ok();
  }
  if (run.boards_mode) {
    OMNIGUIDE_ASSIGN_OR_RETURN(
        run.fit, calib::FitTwoMirrorModelToBoards(run.sightings, run.board_layout, run.design));
    // The corners as landmarks where the fit put their boards: what the figures and the
    // alignment check's invariance test take.
    const std::vector<Eigen::Vector3d> corners = run.board_layout.InnerCorners();
    for (std::size_t k = 0; k < run.fit->board_indices.size(); ++k) {
      const calib::BoardSighting& s = run.sightings[run.fit->board_indices[k]];
      for (int i = 0; i < run.board_layout.corner_count(); ++i) {
        calib::LandmarkDetection d;
        d.position = run.fit->T_cam_board[k] * corners[i];
        d.pixel = {s.pixel[0][i], s.pixel[1][i]};
        if (d.pixel[0] || d.pixel[1]) run.detections.push_back(d);
      }
    }
  } else {
    OMNIGUIDE_ASSIGN_OR_RETURN(run.fit, calib::FitTwoMirrorModel(run.detections, run.design));
  }
  calibration.method = calib::CalibrationMethod::kModel;
  calibration.model = run.fit->config;
  calibration.model_sigma = run.fit->sigma;
  OMNIGUIDE_ASSIGN_OR_RETURN(run.fitted_camera, optics::TwoMirrorCamera::Create(run.fit->config));
  run.points = run.fit->points;
  run.rms = run.fit->rms_px;
  return Status::Ok();
}

Json SourceJson(const CalibrationRun& run) {
  const CalibrateCameraArgs& args = run.args;
  if (run.boards_mode) {
    return run.simulated ? Json{{"rig", "checkerboard"},
                                {"board", args.board},
                                {"frames", args.board_frames},
                                {"seed", args.seed}}
                         : Json{{"board_images", args.board_images}, {"board", args.board}};
  }
  return run.simulated ? Json{{"rig", args.rig}, {"noise_px", args.noise_px}, {"seed", args.seed}}
                       : Json{{"detections", args.detections_path}};
}

// The fitted model's parameters (against the truth when simulated), each mirror as an OpenCV
// omnidir (Mei) camera, and the solver's figures.
Status ModelJson(CalibrationRun& run, Json& result) {
  const calib::TwoMirrorFit& fit = *run.fit;
  const Eigen::Matrix<double, calib::kTwoMirrorParameterCount, 1> truth_vector =
      calib::ToParameterVector(run.truth.config());
  Json parameters = Json::array();
  int within = 0;
  for (int k = 0; k < calib::kTwoMirrorParameterCount; ++k) {
    Json entry{{"name", calib::TwoMirrorParameters()[k].name},
               {"unit", calib::TwoMirrorParameters()[k].unit},
               {"value", fit.parameters(k)},
               {"sigma", fit.sigma(k)}};
    if (run.simulated) {
      const bool ok = std::abs(fit.parameters(k) - truth_vector(k)) <= 2.0 * fit.sigma(k);
      within += ok;
      entry["truth"] = truth_vector(k);
      entry["within_2_sigma"] = ok;
    }
    parameters.push_back(entry);
  }
  result["parameters"] = parameters;
  if (run.simulated) {
    result["parameters_within_2_sigma"] = within;
    // All 13 together: (p − truth)ᵀ Σ⁻¹ (p − truth), χ² with 13 degrees of freedom when the
    // covariance is right (95 %: 22.4, 99 %: 27.7). One parameter in twenty beyond 2σ is what
    // a right covariance gives.
    const Eigen::Matrix<double, calib::kTwoMirrorParameterCount, 1> e =
        fit.parameters - truth_vector;
    result["chi2_to_truth"] = e.dot(fit.covariance.ldlt().solve(e));
  }
  // How far OpenCV's projection with each mirror's Mei camera is from the fitted model.
  Json mei = Json::object();
  for (int m = 0; m < 2; ++m) {
    OMNIGUIDE_ASSIGN_OR_RETURN(const calib::MeiExport e,
                               calib::ExportMei(*run.fitted_camera, kMirrors[m]));
    const calib::MeiIntrinsics& c = e.intrinsics;
    mei[kMirrorKeys[m]] = {{"xi", c.xi},
                           {"fx", c.fx},
                           {"fy", c.fy},
                           {"skew", c.skew},
                           {"cx", c.cx},
                           {"cy", c.cy},
                           {"k1", c.k1},
                           {"k2", c.k2},
                           {"p1", c.p1},
                           {"p2", c.p2},
                           {"rvec", {e.rvec.x(), e.rvec.y(), e.rvec.z()}},
                           {"tvec", {e.tvec.x(), e.tvec.y(), e.tvec.z()}},
                           {"opencv_vs_model_rms_px", e.opencv_rms_px},
                           {"opencv_vs_model_max_px", e.opencv_max_px},
                           {"points", e.points}};
    run.mei_exports[m] = e;
  }
  result["mei_export"] = mei;
  result["solver"] = {{"iterations", fit.iterations},
                      {"converged", fit.converged},
                      {"seconds", fit.seconds},
                      {"scope", calib::FitScopeName(fit.scope)},
                      {"chi2", fit.chi2}};
  return Status::Ok();
}

Json PanoJson(const calib::PanoMapping& pano) {
  Json mirrors = Json::object();
  for (int m = 0; m < 2; ++m) {
    const calib::MirrorPanoMapping& t = pano.mirror[m];
    mirrors[kMirrorKeys[m]] = {
        {"centre", {t.centre.x(), t.centre.y()}},
        {"f_r", t.f_r.coefficients},
        {"elevation_range_deg", {RadToDeg(t.elevation_min), RadToDeg(t.elevation_max)}},
        {"rms_radial_px", t.rms_radial_px},
        {"rms_tangential_px", t.rms_tangential_px}};
  }
  return mirrors;
}

// One row of the landmark table per detection: truth, estimate, error per axis (%), 3-D error.
void AppendTableRows(CalibrationRun& run, const calib::LandmarkLocator& locate,
                     const std::vector<calib::LandmarkDetection>& seen) {
  for (const calib::LandmarkDetection& d : seen) {
    std::optional<Eigen::Vector3d> e;
    if (d.pixel[0] && d.pixel[1]) e = locate(*d.pixel[0], *d.pixel[1]);
    std::vector<std::string> row;
    for (int k = 0; k < 3; ++k) row.push_back(fmt::format("{:.4f}", d.position(k)));
    for (int k = 0; k < 3; ++k) row.push_back(e ? fmt::format("{:.4f}", (*e)(k)) : "nan");
    for (int k = 0; k < 3; ++k) {
      const double truth_k = d.position(k);
      row.push_back(e && std::abs(truth_k) > 1e-9
                        ? fmt::format("{:.1f}", 100.0 * ((*e)(k)-truth_k) / std::abs(truth_k))
                        : "nan");
    }
    row.push_back(e ? fmt::format("{:.4f}", (*e - d.position).norm()) : "nan");
    run.table_rows.push_back(row);
  }
}

// Stage 3: 3-D errors where the truth is known: held-out landmarks imaged afresh (simulated),
// or the detections' own known positions (from disk).
void HeldOutErrors(CalibrationRun& run, Json& result) {
  const CalibrateCameraArgs& args = run.args;
  const calib::LandmarkLocator locate = run.Locator();
  if (run.simulated && !run.holdout.empty()) {
    const std::uint64_t eval_seed = args.seed + 1000003;
    const calib::LocationErrors floor =
        calib::EvaluateLocator(run.truth, run.holdout, calib::TriangulationLocator(run.truth),
                               args.noise_px, args.trials, eval_seed);
    const calib::LocationErrors calibrated = calib::EvaluateLocator(
        run.truth, run.holdout, locate, args.noise_px, args.trials, eval_seed);
    const calib::LocationErrors uncalibrated =
        calib::EvaluateLocator(run.truth, run.holdout, calib::TriangulationLocator(run.design),
                               args.noise_px, args.trials, eval_seed);
    result["holdout"] = {
        {"rig", run.holdout_rig}, {"landmarks", run.holdout.size()}, {"trials", args.trials}};
    result.update(ErrorsJson(calibrated));
    result["noise_floor"] = ErrorsJson(floor);
    result["uncalibrated"] = ErrorsJson(uncalibrated);
    result["ratio_to_noise_floor"] = floor.mean > 0.0 ? calibrated.mean / floor.mean : 0.0;
    AppendTableRows(
        run, locate,
        calib::DetectLandmarksExactly(run.truth, run.holdout, args.noise_px, eval_seed));
  } else if (!run.simulated && !run.boards_mode) {  // boards from disk: no truth for them
    std::vector<Eigen::Vector3d> truth_points;
    std::vector<std::optional<Eigen::Vector3d>> estimates;
    for (const calib::LandmarkDetection& d : run.detections) {
      truth_points.push_back(d.position);
      estimates.push_back(d.pixel[0] && d.pixel[1] ? locate(*d.pixel[0], *d.pixel[1])
                                                   : std::nullopt);
    }
    result.update(ErrorsJson(calib::SummariseLocationErrors(truth_points, estimates)));
    AppendTableRows(run, locate, run.detections);
  }
}

// Stage 4: the alignment checks (§4.3 Purposes 1-2) on one frame: the simulator's (the camera
// at the start of the shipped straight_short world), the rig's, or --image.
Status CheckAlignmentOfFrame(const CalibrationRun& run, Json& result) {
  const CalibrateCameraArgs& args = run.args;
  cv::Mat frame;
  if (!args.image_path.empty()) {
    frame = cv::imread(args.image_path, cv::IMREAD_COLOR);
    if (frame.empty()) return Error::InvalidInput("cannot read image '" + args.image_path + "'");
  } else if (!args.rig_image_path.empty() || !args.board_images.empty()) {
    frame = run.rig_frame;  // the rig's frame shows the rims and the lens's reflection too
  } else if (run.simulated) {
    OMNIGUIDE_ASSIGN_OR_RETURN(
        const std::string world_path,
        support::ShippedFile("config/worlds/straight_short.yaml", "--image"));
    OMNIGUIDE_ASSIGN_OR_RETURN(sim::World world, sim::LoadWorldYaml(world_path));
    world.follower.enabled = false;
    OMNIGUIDE_ASSIGN_OR_RETURN(const std::unique_ptr<sim::Simulator> simulator,
                               sim::Simulator::Create(world, run.truth));
    frame = simulator->RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, sim::RenderOptions{});
  }
  if (frame.empty()) return Status::Ok();
  OMNIGUIDE_ASSIGN_OR_RETURN(const calib::AlignmentReport a,
                             calib::CheckAlignment(frame, run.design, run.detections));
  const auto circle = [](const calib::ImageCircle& c) {
    return Json{{"centre_px", {c.centre.x(), c.centre.y()}},
                {"radius_px", c.radius},
                {"centre_sigma_px", c.centre_sigma_px},
                {"points", c.points}};
  };
  result["alignment"] = {{"rim1", circle(a.rim1)},
                         {"rim2", circle(a.rim2)},
                         {"lens", circle(a.lens)},
                         {"lens_to_rim1_px", a.lens_to_rim1_px.norm()},
                         {"lens_to_rim1_mm", a.rim1_offset_mm},
                         {"lens_to_rim1_flagged", a.rim1_flagged},
                         {"lens_to_rim2_px", a.lens_to_rim2_px.norm()},
                         {"lens_to_rim2_flagged", a.rim2_flagged},
                         {"invariance_amplitude_mrad", 1e3 * a.once_per_turn_amplitude},
                         {"invariance_amplitude_sigma_mrad", 1e3 * a.amplitude_sigma},
                         {"invariance_flagged", a.invariance_flagged},
                         {"implied_mirror2_tilt_deg", a.implied_tilt_deg},
                         {"implied_mirror2_lateral_mm", a.implied_lateral_mm}};
  if (args.report.empty()) return Status::Ok();
  std::string csv = "azimuth_deg,residual_mrad\n";
  for (const calib::RadialResidual& r : a.residuals) {
    csv += fmt::format("{:.3f},{:.4f}\n", RadToDeg(r.azimuth), 1e3 * r.residual);
  }
  if (Status st = EnsureDirectory(args.report); !st) return st;
  return WriteFileAtomically(args.report + "/invariance.csv", csv);
}

// Each mirror as cv::omnidir's FileStorage YAML, as its tutorial writes its results.
std::string OmnidirYaml(int m, const calib::MeiExport& e) {
  const calib::MeiIntrinsics& c = e.intrinsics;
  return fmt::format(
      "%YAML:1.0\n---\n# {} of the fitted two-mirror camera as cv::omnidir sees it.\n"
      "# Object points go in reflected, (X, Y, -Z) in the camera frame, with rvec/tvec below.\n"
      "# cv::omnidir::projectPoints with these is {:.4f} px RMS, {:.4f} px at worst from the\n"
      "# fitted model on {} points.\n"
      "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
      "   data: [ {:.12g}, {:.12g}, {:.12g}, 0., {:.12g}, {:.12g}, 0., 0., 1. ]\n"
      "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n"
      "   data: [ {:.12g}, {:.12g}, {:.12g}, {:.12g} ]\n"
      "xi: {:.12g}\n"
      "rvec: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ {:.12g}, {:.12g}, "
      "{:.12g} ]\n"
      "tvec: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ {:.12g}, {:.12g}, "
      "{:.12g} ]\n",
      kMirrorKeys[m], e.opencv_rms_px, e.opencv_max_px, e.points, c.fx, c.skew, c.cx, c.fy, c.cy,
      c.k1, c.k2, c.p1, c.p2, c.xi, e.rvec.x(), e.rvec.y(), e.rvec.z(), e.tvec.x(), e.tvec.y(),
      e.tvec.z());
}

// f_r: the landmarks' (depression, radius) per mirror with the calibrated curve.
cv::Mat RadiusFigure(const CalibrationRun& run) {
  std::vector<report::ErrorSeries> series;
  const cv::Scalar colours[] = {cv::Scalar(0, 120, 230), cv::Scalar(200, 120, 0)};
  const std::optional<calib::PanoMapping>& pano = run.pano;
  for (int m = 0; m < 2; ++m) {
    report::ErrorSeries samples{
        std::string(kMirrorKeys[m]) + " landmarks", colours[m], {}, {}, true};
    report::ErrorSeries curve{
        std::string(kMirrorKeys[m]) + (pano ? " f_r" : " model"), colours[m], {}, {}, false};
    const Eigen::Vector2d centre =
        pano ? pano->mirror[m].centre : run.fitted_camera->principal_point();
    double lowest = 0.0, highest = -kPi / 2.0;
    for (const calib::LandmarkDetection& d : run.detections) {
      if (!d.pixel[m]) continue;
      const Eigen::Vector3d q = d.position - run.design.focus(kMirrors[m]);
      const double alpha = std::atan2(q.z(), q.head<2>().norm());
      lowest = std::min(lowest, alpha);
      highest = std::max(highest, alpha);
      samples.x.push_back(-RadToDeg(alpha));
      samples.y.push_back((*d.pixel[m] - centre).norm());
    }
    for (int k = 0; k <= 100; ++k) {
      const double alpha = lowest + (highest - lowest) * k / 100.0;
      double radius = std::nan("");
      if (pano) {
        radius = pano->mirror[m].f_r(alpha);
      } else {  // the model's image radius at azimuth 0 and 2 m, for comparison
        const Eigen::Vector3d p = run.design.focus(kMirrors[m]) +
                                  2.0 * Eigen::Vector3d(0.0, std::cos(alpha), std::sin(alpha));
        if (const auto q = run.fitted_camera->ProjectExact(p, kMirrors[m])) {
          radius = (*q - centre).norm();
        }
      }
      curve.x.push_back(-RadToDeg(alpha));
      curve.y.push_back(radius);
    }
    series.push_back(samples);
    series.push_back(curve);
  }
  report::ErrorFigureOptions chart;
  chart.title =
      pano ? "f_r (Eq. 4.11) per mirror with the landmarks" : "image radius against elevation";
  chart.x_label = "depression below the mirror's focal plane, -alpha (deg)";
  chart.y_label = "image radius (px)";
  return report::RenderErrorFigure(series, chart);
}

// Stage 5: calibration.yaml and the report (landmarks.csv, the omnidir files, residuals.png,
// elevation.png, f_r.png).
Status WriteOutputs(const CalibrationRun& run, Json& result) {
  const CalibrateCameraArgs& args = run.args;
  if (!args.out.empty()) {
    const std::string comment =
        run.boards_mode
            ? fmt::format(
                  "omniguide calibrate-camera --method model ({} checkerboard sightings, "
                  "{} corners; camera {})",
                  run.sightings.size(), run.detections.size(), run.camera_path)
            : fmt::format("omniguide calibrate-camera --method {} ({} landmarks; camera {})",
                          args.method, run.detections.size(), run.camera_path);
    if (Status s = calib::SaveCalibrationYaml(args.out, run.calibration, comment); !s) return s;
    result["out"] = args.out;
  }
  if (args.report.empty()) return Status::Ok();
  if (Status s = EnsureDirectory(args.report); !s) return s;
  const std::string dir = args.report + "/";
  std::string csv = "x_m,y_m,z_m,est_x_m,est_y_m,est_z_m,err_x_pct,err_y_pct,err_z_pct,err_3d_m\n";
  for (const std::vector<std::string>& row : run.table_rows) {
    for (std::size_t k = 0; k < row.size(); ++k) csv += (k ? "," : "") + row[k];
    csv += "\n";
  }
  if (Status s = WriteFileAtomically(dir + "landmarks.csv", csv); !s) return s;
  for (int m = 0; m < 2; ++m) {
    if (!run.mei_exports[m]) continue;
    if (Status s = WriteFileAtomically(dir + "omnidir_" + kMirrorKeys[m] + ".yml",
                                       OmnidirYaml(m, *run.mei_exports[m]));
        !s) {
      return s;
    }
  }
  const auto predict = [&](const Eigen::Vector3d& p, int m) { return run.Predict(p, m); };
  if (Status s = support::WriteImage(dir + "residuals.png",
                                     ResidualFigure(run.design, run.detections, predict,
                                                    "calibrate-camera --method " + args.method));
      !s) {
    return s;
  }
  const double low = RadToDeg(-kPi / 2.0), high = 5.0;
  const cv::Mat elevation =
      run.pano ? calib::RenderElevationImage(*run.pano, run.design.config().width,
                                             run.design.config().height)
               : ModelElevationFigure(*run.fitted_camera, DegToRad(low), DegToRad(high));
  if (Status s = support::WriteImage(dir + "elevation.png", elevation); !s) return s;
  if (Status s = support::WriteImage(dir + "f_r.png", RadiusFigure(run)); !s) return s;
  result["report"] = args.report;
  return Status::Ok();
}

// The calibration run; the verb prints what it returns or its error.
Expected<Json> Calibrate(const CalibrateCameraArgs& args, const Streams& io) {
  const auto start = std::chrono::steady_clock::now();
  // The camera that takes the pictures: its as_built block, if any, is the simulated truth;
  // the calibration starts from its design and never sees the as_built block.
  std::string camera_path = args.camera_path;
  if (camera_path.empty()) {
    OMNIGUIDE_ASSIGN_OR_RETURN(camera_path, support::DefaultCameraPath());
  }
  OMNIGUIDE_ASSIGN_OR_RETURN(const optics::TwoMirrorCamera truth,
                             optics::LoadCameraYaml(camera_path));
  CalibrationRun run(args, io, camera_path, truth);
  if (Status s = ReadInput(run); !s) return s.error();
  if (Status s = FitCalibration(run); !s) return s.error();
  Json result{{"version", 1},
              {"method", args.method},
              {"camera", run.camera_path},
              {"source", SourceJson(run)},
              {"points_used", {{"mirror1", run.points[0]}, {"mirror2", run.points[1]}}},
              {"points_rejected",
               {{"mirror1", run.fit ? run.fit->rejected[0] : 0},
                {"mirror2", run.fit ? run.fit->rejected[1] : 0}}},
              {"rms_reprojection_px", {{"mirror1", run.rms[0]}, {"mirror2", run.rms[1]}}}};
  if (!run.detection_json.is_null()) result["detection"] = run.detection_json;
  if (run.boards_mode) {
    result["boards"] = {{"sightings", run.sightings.size()},
                        {"fitted", run.fit->board_indices.size()}};
  }
  if (run.fit) {
    if (Status s = ModelJson(run, result); !s) return s.error();
  }
  if (run.pano) result["pano_mapping"] = PanoJson(*run.pano);
  HeldOutErrors(run, result);
  if (Status s = CheckAlignmentOfFrame(run, result); !s) return s.error();
  if (Status s = WriteOutputs(run, result); !s) return s.error();
  result["seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace

int RunCalibrateCamera(const CalibrateCameraArgs& args, const Streams& io) {
  Expected<Json> result = Calibrate(args, io);
  if (!result) return Fail(io, result.error());
  const Json& r = *result;
  if (args.json) {
    io.out << r.dump(2) << "\n";
    return kExitOk;
  }
  io.out << fmt::format("Camera calibration, method {} ({})\n", args.method,
                        r["camera"].get<std::string>());
  if (r.contains("boards")) {
    io.out << fmt::format(
        "  checkerboards: {} sightings in {} frames, {} fitted with their poses\n",
        r["boards"]["sightings"].get<int>(), r["detection"]["frames"].get<int>(),
        r["boards"]["fitted"].get<int>());
  }
  io.out << fmt::format(
      "  {} used: mirror1 {}, mirror2 {}; RMS reprojection {:.3f} / {:.3f} px\n",
      r.contains("boards") ? "corners" : "landmarks", r["points_used"]["mirror1"].get<int>(),
      r["points_used"]["mirror2"].get<int>(), r["rms_reprojection_px"]["mirror1"].get<double>(),
      r["rms_reprojection_px"]["mirror2"].get<double>());
  if (r.contains("solver") && r["solver"]["scope"] != "full") {
    io.out << fmt::format(
        "  fitted: {} (the BIC prefers it: these landmarks do not support all 13); the others "
        "stay at the design, their sigma what the landmarks and the priors leave\n",
        r["solver"]["scope"].get<std::string>());
  }
  if (r.contains("parameters")) {
    io.out << "  parameter              value          sigma"
           << (r.contains("parameters_within_2_sigma") ? "          truth" : "") << "\n";
    for (const Json& p : r["parameters"]) {
      io.out << fmt::format("  {:<20} {:>12.6g} {:>12.3g}", p["name"].get<std::string>(),
                            p["value"].get<double>(), p["sigma"].get<double>());
      if (p.contains("truth")) {
        io.out << fmt::format(" {:>12.6g}{}", p["truth"].get<double>(),
                              p["within_2_sigma"].get<bool>() ? "" : "  (beyond 2 sigma)");
      }
      io.out << " " << p["unit"].get<std::string>() << "\n";
    }
  }
  if (r.contains("pano_mapping")) {
    for (const char* m : kMirrorKeys) {
      const Json& t = r["pano_mapping"][m];
      io.out << fmt::format("  {} centre ({:.2f}, {:.2f}) px; f_r coefficients (Table 4.3):", m,
                            t["centre"][0].get<double>(), t["centre"][1].get<double>());
      for (const Json& a : t["f_r"]) io.out << fmt::format(" {:.6g}", a.get<double>());
      io.out << "\n";
    }
  }
  if (r.contains("mean_3d_error_m")) {
    io.out << fmt::format(
        "  3-D error: mean {:.2f} cm, median {:.2f} cm, max {:.2f} cm ({} of {} located)",
        100.0 * r["mean_3d_error_m"].get<double>(), 100.0 * r["median_3d_error_m"].get<double>(),
        100.0 * r["max_3d_error_m"].get<double>(), r["located"].get<int>(),
        r["landmarks"].get<int>());
    if (r.contains("holdout")) {
      io.out << fmt::format(" on held-out {} landmarks over {} trials\n",
                            r["holdout"]["rig"].get<std::string>(),
                            r["holdout"]["trials"].get<int>());
      io.out << fmt::format(
          "  noise floor {:.2f} cm (the true camera on the same detections); "
          "uncalibrated (the design) {:.2f} cm\n",
          100.0 * r["noise_floor"]["mean_3d_error_m"].get<double>(),
          100.0 * r["uncalibrated"]["mean_3d_error_m"].get<double>());
    } else {
      io.out << " on the detections' own positions\n";
    }
  }
  if (r.contains("mei_export")) {
    for (const char* m : kMirrorKeys) {
      const Json& e = r["mei_export"][m];
      io.out << fmt::format(
          "  {} as an OpenCV omnidir camera: xi {:.4f}, f {:.1f} / {:.1f} px; "
          "cv::omnidir::projectPoints is {:.4f} px RMS ({:.4f} max) from the model\n",
          m, e["xi"].get<double>(), e["fx"].get<double>(), e["fy"].get<double>(),
          e["opencv_vs_model_rms_px"].get<double>(), e["opencv_vs_model_max_px"].get<double>());
    }
  }
  if (r.contains("alignment")) {
    const Json& a = r["alignment"];
    io.out << fmt::format(
        "  alignment (Purpose 1): lens reflection to Mirror 1's rim {:.2f} px "
        "({:.2f} mm as a Mirror 1 shift){}; to Mirror 2's rim {:.2f} px{}\n",
        a["lens_to_rim1_px"].get<double>(), a["lens_to_rim1_mm"].get<double>(),
        a["lens_to_rim1_flagged"].get<bool>() ? ", MISALIGNED" : "",
        a["lens_to_rim2_px"].get<double>(),
        a["lens_to_rim2_flagged"].get<bool>() ? ", MISALIGNED" : "");
    io.out << fmt::format(
        "  alignment (Purpose 2): rotational invariance off by {:.2f} ± {:.2f} "
        "mrad once per turn{}: a Mirror 2 tilt of {:.2f} deg or shift of {:.2f} mm\n",
        a["invariance_amplitude_mrad"].get<double>(),
        a["invariance_amplitude_sigma_mrad"].get<double>(),
        a["invariance_flagged"].get<bool>() ? ", MISALIGNED" : "",
        a["implied_mirror2_tilt_deg"].get<double>(), a["implied_mirror2_lateral_mm"].get<double>());
  }
  if (r.contains("out")) io.out << "  wrote " << r["out"].get<std::string>() << "\n";
  if (r.contains("report")) {
    io.out << "  report in " << r["report"].get<std::string>() << ": "
           << (r.contains("boards") ? "boards.png, " : "")
           << "landmarks.csv, residuals.png, elevation.png, f_r.png, invariance.csv"
           << (r.contains("mei_export") ? ", omnidir_mirror1.yml, omnidir_mirror2.yml" : "")
           << "\n";
  }
  return kExitOk;
}

void AddCalibrateCameraVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  auto args = std::make_shared<CalibrateCameraArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate-camera",
      "Calibrate the two-mirror camera from landmarks (the thesis's pano-mapping, Alg. 4.2, or "
      "the physical two-mirror model: lens + each mirror's pose, Ceres) or from checkerboard "
      "frames (the model, with each board's pose); with no flags, the shipped camera from the "
      "simulated Table 4.4 rig with 0.5 px landmark noise");
  cmd->add_option("--camera", args->camera_path,
                  "camera.yaml of the camera that takes the pictures; an as_built block is the "
                  "simulated truth, the calibration starts from the design (default: shipped)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--method", args->method, "model or pano-mapping")->capture_default_str();
  cmd->add_option("--rig", args->rig,
                  "what to calibrate from, simulated: table44 (the thesis landmark grid, "
                  "ERRATA 9, one side of the camera), ring (landmarks all round it, for an "
                  "as-built camera) or checkerboard (--board-frames rendered frames of four "
                  "boards each, corners found per mirror, board poses fitted; --method model)")
      ->capture_default_str();
  cmd->add_option("--holdout", args->holdout,
                  "simulated landmarks to evaluate on, imaged afresh: table44 "
                  "(default), ring or none");
  cmd->add_option("--detections", args->detections_path,
                  "landmark detections from disk instead of the simulated rig: CSV "
                  "x_m,y_m,z_m,u1_px,v1_px,u2_px,v2_px (CCS; nan,nan where a mirror does "
                  "not see it)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--detect", args->detect,
                "render the rig (magenta markers, the camera on a stand) and find the "
                "markers in the frame, instead of projecting the landmarks with --noise");
  cmd->add_option("--rig-image", args->rig_image_path,
                  "find the --rig's markers in this frame of it (PNG/JPEG) instead")
      ->check(CLI::ExistingFile);
  cmd->add_option("--board-images", args->board_images,
                  "calibrate from these frames of a checkerboard (PNG/JPEG, comma-separated or "
                  "repeated) instead of a simulated session; the board is --board")
      ->delimiter(',')
      ->check(CLI::ExistingFile);
  cmd->add_option("--board", args->board,
                  "the checkerboard: squares across x down x side in m (not square)")
      ->capture_default_str();
  cmd->add_option("--board-frames", args->board_frames,
                  "simulated checkerboard frames (--rig checkerboard), four boards each")
      ->capture_default_str();
  cmd->add_option("--noise", args->noise_px, "simulated landmark noise (px, per axis)")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "noise seed")->capture_default_str();
  cmd->add_option("--trials", args->trials,
                  "fresh detections of the held-out landmarks averaged in the 3-D errors")
      ->capture_default_str();
  cmd->add_option("--out", args->out,
                  "write calibration.yaml (for perceive/learn/guide --calibration)");
  cmd->add_option("--report", args->report,
                  "directory for landmarks.csv (Table 4.4/4.5 style), residuals.png, "
                  "elevation.png (Fig. 4.9 style) and f_r.png");
  cmd->add_flag("--json", args->json,
                "print JSON: method, points_used, rms_reprojection_px, "
                "mean_3d_error_m, max_3d_error_m, noise_floor, parameters …");

  verbs.push_back({cmd, [args, io] { return RunCalibrateCamera(*args, io); }});
}

}  // namespace omniguide::app
