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

namespace omniguide::app {
namespace {

using support::DefaultCameraPath;
using support::ImageEncoding;
using support::WriteImage;

using Json = nlohmann::ordered_json;

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;

struct Streams {
  std::istream& in;
  std::ostream& out;
  std::ostream& err;
};

int Fail(const Streams& io, const Error& error) {
  io.err << "omniguide: error: " << error.message << "\n";
  return error.code == ErrorCode::kInvalidInput ? kExitUsage : kExitRuntime;
}

/// Full precision for numbers that travel through pipes (project | triangulate round trips).
std::string Exact(double value) {
  if (std::isnan(value)) return "nan";
  return fmt::format("{:.17g}", value);
}

Json FiniteOrNull(double value) { return std::isfinite(value) ? Json(value) : Json(nullptr); }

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

// ---- design -----------------------------------------------------------------------------

struct DesignArgs {
  optics::DesignOptions options;
  bool json = false;
  std::string camera_out;
  std::string preview_dir;
  std::string profile_dir;
  double pixel_pitch = 4.0e-6;
  std::string image = "1600x1200";
};

Json MirrorJson(const optics::MirrorDesign& m) {
  return Json{{"a", m.a},
              {"b", m.b},
              {"c", m.c},
              {"focus_distance", m.focus_distance},
              {"rim_radius", m.rim_radius},
              {"rim_image_radius", m.rim_image_radius},
              {"rim_tan_theta", std::tan(m.rim_half_angle)},
              {"elevation_min_deg", RadToDeg(m.elevation_min)},
              {"elevation_max_deg", RadToDeg(m.elevation_max)}};
}

int RunDesign(const DesignArgs& args, const Streams& io) {
  Expected<optics::DesignSummary> design = optics::DesignTwoMirrorCamera(args.options);
  if (!design) return Fail(io, design.error());
  const optics::DesignSummary& d = *design;

  // The camera the design makes on the --image sensor (for --camera-out and --preview).
  const auto camera_config = [&]() -> Expected<optics::TwoMirrorCameraConfig> {
    const Expected<cv::Size> size = ParseImageSize(args.image);
    if (!size) return size.error();
    return optics::CameraConfigFromDesign(d, args.pixel_pitch, size->width, size->height);
  };
  if (!args.camera_out.empty()) {
    Expected<optics::TwoMirrorCameraConfig> config = camera_config();
    if (!config) return Fail(io, config.error());
    const int width = config->width, height = config->height;
    const double rim_px = d.mirror1.rim_image_radius / args.pixel_pitch;
    if (rim_px > 0.5 * std::min(width, height)) {
      io.err << fmt::format(
          "omniguide: warning: Mirror 1's rim images at {:.0f} px, beyond the "
          "{}x{} image's half-height: the image will crop it\n",
          rim_px, width, height);
    }
    const std::string comment = fmt::format(
        "Written by: omniguide design --focal {} --rim-image-radius {} --radius-ratio {} "
        "--mirror2-rim {} --baseline {} --pixel-pitch {} --image {}\n"
        "The mount is the default one (see docs/camera.md); edit it for your robot.",
        args.options.focal_length, args.options.rim_image_radius, args.options.radius_ratio,
        args.options.mirror2_rim_radius, args.options.baseline, args.pixel_pitch, args.image);
    if (Status s = WriteFileAtomically(args.camera_out, optics::ToCameraYaml(*config, comment));
        !s) {
      return Fail(io, s.error());
    }
    io.err << "omniguide: wrote " << args.camera_out << "\n";
  }

  if (!args.profile_dir.empty()) {
    if (Status st = EnsureDirectory(args.profile_dir); !st) return Fail(io, st.error());
    const optics::ProfileOptions profile;
    const std::pair<const char*, const optics::MirrorDesign*> mirrors[] = {{"mirror1", &d.mirror1},
                                                                           {"mirror2", &d.mirror2}};
    for (const auto& [name, m] : mirrors) {
      const Expected<optics::HyperbolicMirror> mirror =
          optics::HyperbolicMirror::Create(m->a, m->b);
      if (!mirror) return Fail(io, mirror.error());
      const std::string base = args.profile_dir + "/" + name;
      if (Status st = WriteFileAtomically(base + "_profile.csv",
                                          optics::MirrorProfileCsv(*mirror, profile));
          !st) {
        return Fail(io, st.error());
      }
      if (Status st = WriteFileAtomically(base + ".stl", optics::MirrorStl(*mirror, name, profile));
          !st) {
        return Fail(io, st.error());
      }
    }
    io.err << "omniguide: wrote mirror1/mirror2 _profile.csv (m) and .stl (mm) to "
           << args.profile_dir << "\n";
  }
  if (!args.preview_dir.empty()) {
    Expected<optics::TwoMirrorCameraConfig> config = camera_config();
    if (!config) return Fail(io, config.error());
    Expected<optics::TwoMirrorCamera> camera = optics::TwoMirrorCamera::Create(*config);
    if (!camera) return Fail(io, camera.error());
    if (Status st = EnsureDirectory(args.preview_dir); !st) return Fail(io, st.error());
    const sim::PreviewImages images =
        sim::RenderDesignPreview(*camera, sim::StandardPreviewWorld());
    const std::pair<const char*, const cv::Mat*> outputs[] = {{"perspective", &images.perspective},
                                                              {"mirror1", &images.mirror1},
                                                              {"mirror2", &images.mirror2},
                                                              {"composite", &images.composite}};
    for (const auto& [name, image] : outputs) {
      if (Status st = WriteImage(args.preview_dir + "/" + name + ".png", *image); !st)
        return Fail(io, st.error());
    }
    io.err << "omniguide: wrote perspective, mirror1, mirror2, composite .png to "
           << args.preview_dir << "\n";
  }

  if (args.json) {
    Json json{{"version", 1},
              {"units", "m"},
              {"inputs",
               {{"focal_length", d.options.focal_length},
                {"rim_image_radius", d.options.rim_image_radius},
                {"radius_ratio", d.options.radius_ratio},
                {"mirror2_rim_radius", d.options.mirror2_rim_radius},
                {"baseline", d.options.baseline}}},
              {"mirror1", MirrorJson(d.mirror1)},
              {"mirror2", MirrorJson(d.mirror2)},
              {"stereo_elevation_min_deg", RadToDeg(d.stereo_elevation_min)},
              {"stereo_elevation_max_deg", RadToDeg(d.stereo_elevation_max)}};
    io.out << json.dump(2) << "\n";
    return kExitOk;
  }
  const auto row = [&](const char* label, double m1, double m2, const char* format) {
    io.out << fmt::format("  {:<26}", label) << fmt::format(fmt::runtime(format), m1)
           << fmt::format(fmt::runtime(format), m2) << "\n";
  };
  io.out << "Two-mirror omni-camera design (thesis 3.2.2, Eq. 3.4-3.18)\n";
  io.out << fmt::format(
      "  inputs: f = {:.3f} mm, r1 = {:.4f} mm, r2/r1 = {:.3f}, x2 = {:.3f} mm, "
      "baseline = {:.1f} mm\n\n",
      d.options.focal_length * 1e3, d.options.rim_image_radius * 1e3, d.options.radius_ratio,
      d.options.mirror2_rim_radius * 1e3, d.options.baseline * 1e3);
  io.out << fmt::format("  {:<26}{:>12}{:>12}\n", "", "Mirror 1", "Mirror 2");
  row("a (cm)", d.mirror1.a * 100, d.mirror2.a * 100, "{:>12.3f}");
  row("b (cm)", d.mirror1.b * 100, d.mirror2.b * 100, "{:>12.3f}");
  row("c (cm)", d.mirror1.c * 100, d.mirror2.c * 100, "{:>12.3f}");
  row("focus distance d (cm)", d.mirror1.focus_distance * 100, d.mirror2.focus_distance * 100,
      "{:>12.3f}");
  row("rim radius x (cm)", d.mirror1.rim_radius * 100, d.mirror2.rim_radius * 100, "{:>12.3f}");
  row("rim image radius (mm)", d.mirror1.rim_image_radius * 1e3, d.mirror2.rim_image_radius * 1e3,
      "{:>12.4f}");
  row("tan(theta) = x/d", std::tan(d.mirror1.rim_half_angle), std::tan(d.mirror2.rim_half_angle),
      "{:>12.4f}");
  row("lowest elevation (deg)", RadToDeg(d.mirror1.elevation_min),
      RadToDeg(d.mirror2.elevation_min), "{:>12.1f}");
  row("highest elevation (deg)", RadToDeg(d.mirror1.elevation_max),
      RadToDeg(d.mirror2.elevation_max), "{:>12.1f}");
  io.out << fmt::format(
      "\n  seen by both mirrors: elevations {:.1f} to {:.1f} deg "
      "(Mirror 1's centre is hidden behind Mirror 2)\n",
      RadToDeg(d.stereo_elevation_min), RadToDeg(d.stereo_elevation_max));
  io.out << "  note: thesis Table 3.1 prints Mirror 1 as a = 11.46, b = 9.68 cm: a and b are\n"
            "        transposed there (ERRATA 4; see docs/camera.md).\n";
  return kExitOk;
}

// ---- project / triangulate --------------------------------------------------------------

Expected<optics::TwoMirrorCamera> LoadCamera(const std::string& path) {
  return optics::LoadCameraYaml(path);
}

int RunProject(const std::string& camera_path, const std::string& method_name, const Streams& io) {
  Expected<optics::TwoMirrorCamera> camera = LoadCamera(camera_path);
  if (!camera) return Fail(io, camera.error());
  const optics::ProjectionMethod method = method_name == "exact"
                                              ? optics::ProjectionMethod::kExactReflection
                                              : optics::ProjectionMethod::kClosedForm;
  CsvReadOptions csv;
  csv.columns = 3;
  Expected<CsvTable> table = ReadNumericCsv(io.in, "stdin", csv);
  if (!table) return Fail(io, table.error());
  io.out << "u1,v1,u2,v2\n";
  std::size_t unseen[2] = {0, 0};
  for (const std::vector<double>& row : table->rows) {
    const Eigen::Vector3d p(row[0], row[1], row[2]);
    std::string line;
    for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
      const std::optional<Eigen::Vector2d> pixel = camera->Project(p, id, method);
      if (!pixel) ++unseen[id == optics::MirrorId::kMirror1 ? 0 : 1];
      line += (line.empty() ? "" : ",") +
              (pixel ? Exact(pixel->x()) + "," + Exact(pixel->y()) : std::string("nan,nan"));
    }
    io.out << line << "\n";
  }
  if (unseen[0] + unseen[1] > 0) {
    io.err << fmt::format(
        "omniguide: {} of {} points not seen by Mirror 1, {} not by Mirror 2 "
        "(written as nan)\n",
        unseen[0], table->rows.size(), unseen[1]);
  }
  return kExitOk;
}

int RunTriangulate(const std::string& camera_path, double pixel_sigma, bool sigma_given,
                   const Streams& io) {
  Expected<optics::TwoMirrorCamera> camera = LoadCamera(camera_path);
  if (!camera) return Fail(io, camera.error());
  if (sigma_given && !(pixel_sigma > 0.0 && std::isfinite(pixel_sigma))) {
    return Fail(io, Error::InvalidInput("--pixel-sigma must be a positive number of pixels"));
  }
  CsvReadOptions csv;
  csv.columns = 4;
  Expected<CsvTable> table = ReadNumericCsv(io.in, "stdin", csv);
  if (!table) return Fail(io, table.error());
  io.out << (sigma_given ? "X,Y,Z,sigma\n" : "X,Y,Z\n");
  std::size_t failed = 0;
  for (const std::vector<double>& row : table->rows) {
    const std::optional<optics::StereoPoint> stereo =
        camera->Triangulate({row[0], row[1]}, {row[2], row[3]}, sigma_given ? pixel_sigma : 0.0);
    if (!stereo) {
      ++failed;
      io.out << (sigma_given ? "nan,nan,nan,nan\n" : "nan,nan,nan\n");
      continue;
    }
    io.out << Exact(stereo->point.x()) << "," << Exact(stereo->point.y()) << ","
           << Exact(stereo->point.z());
    if (sigma_given) io.out << "," << Exact(stereo->sigma);
    io.out << "\n";
  }
  if (failed > 0) {
    io.err << fmt::format(
        "omniguide: {} of {} pixel pairs did not triangulate (a pixel outside "
        "its mirror or no positive disparity; written as nan)\n",
        failed, table->rows.size());
  }
  return kExitOk;
}

// ---- calibrate-odometer -----------------------------------------------------------------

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

// ---- coverage ---------------------------------------------------------------------------

int RunCoverage(const std::string& camera_path, const optics::CoverageOptions& options, bool json,
                const std::string& out_path, const Streams& io) {
  Expected<optics::TwoMirrorCamera> camera = LoadCamera(camera_path);
  if (!camera) return Fail(io, camera.error());
  Expected<optics::CoverageMap> map = optics::ComputeGroundCoverage(*camera, options);
  if (!map) return Fail(io, map.error());
  if (!out_path.empty()) {
    const cv::Mat figure = report::RenderCoverageFigure(*map, options.body);
    if (Status s = WriteImage(out_path, figure); !s) return Fail(io, s.error());
    io.err << "omniguide: wrote " << out_path << "\n";
  }
  const auto probe = [](const optics::StereoProbe& p) {
    return Json{{"from_m", p.found ? Json(p.from) : Json(nullptr)},
                {"to_m", p.found ? Json(p.to) : Json(nullptr)}};
  };
  if (json) {
    Json out{{"version", 1},
             {"camera", camera_path},
             {"stereo_from_side_m", FiniteOrNull(map->stereo_from_side_m)},
             {"stereo_from_ahead_m", FiniteOrNull(map->stereo_from_ahead_m)},
             {"probes",
              {{"ahead", probe(map->ahead)},
               {"left", probe(map->left)},
               {"right", probe(map->right)},
               {"behind", probe(map->behind)}}},
             {"lens_height_m", map->lens_height_m},
             {"o1_height_m", map->o1_height_m},
             {"lens_clearance_m", map->lens_clearance_m},
             {"both_area_m2", map->both_area_m2},
             {"median_range_sigma_m", map->median_range_sigma_m},
             {"pixel_sigma_px", options.pixel_sigma},
             {"map_half_extent_m", options.half_extent},
             {"cell_size_m", options.cell_size}};
    io.out << out.dump(2) << "\n";
    return kExitOk;
  }
  const auto metres = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.2f} m", v) : std::string("none");
  };
  io.out << "Ground coverage of " << camera_path << " (distances from the axle centre)\n";
  io.out << "  stereo from ahead:  " << metres(map->stereo_from_ahead_m) << "\n";
  io.out << "  stereo from side:   " << metres(map->stereo_from_side_m) << " (left "
         << metres(map->left.found ? map->left.from : INFINITY) << ", right "
         << metres(map->right.found ? map->right.from : INFINITY) << ")\n";
  io.out << "  stereo from behind: " << metres(map->behind.found ? map->behind.from : INFINITY)
         << "\n";
  io.out << fmt::format(
      "  lens height {:.3f} m ({:+.3f} m above the top plate), O1 height {:.3f} m\n",
      map->lens_height_m, map->lens_clearance_m, map->o1_height_m);
  io.out << fmt::format(
      "  stereo ground area {:.1f} m^2 in the {:.0f} x {:.0f} m map, median range "
      "sigma {:.3f} m at {:.2g} px\n",
      map->both_area_m2, 2 * options.half_extent, 2 * options.half_extent,
      map->median_range_sigma_m, options.pixel_sigma);
  return kExitOk;
}

// ---- render / sonar ---------------------------------------------------------------------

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

Expected<Pose2> ParsePose(const std::string& text, const std::string& flag = "--pose") {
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

// ---- perceive -----------------------------------------------------------------------------

struct PerceiveArgs {
  std::string image_path;              // --image mode
  std::string calibration_image_path;  // default: the image itself
  double curb_distance = 1.0;          // m at the calibration frame (--image mode)
  std::string method = "radial";
  std::string curb_side = "right";
  double gain = 1.0;  // global light multiplier (simulator)
  std::string annotate;
  std::string thesis_windows;
};

Json PointsJson(const vision::LineMeasurement& m) {
  Json points = Json::array();
  for (const vision::GuideLinePoint& p : m.points) {
    points.push_back({{"pixel1", {p.pixel1.x(), p.pixel1.y()}},
                      {"pixel2", {p.pixel2.x(), p.pixel2.y()}},
                      {"base", {p.base.x(), p.base.y(), p.base.z()}}});
  }
  return points;
}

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
  std::vector<vision::ThesisWindow> thesis_windows;
  if (!args.thesis_windows.empty()) {
    Expected<std::vector<vision::ThesisWindow>> loaded =
        vision::LoadThesisWindows(args.thesis_windows);
    if (!loaded) return Fail(io, loaded.error());
    thesis_windows = std::move(*loaded);
  }

  cv::Mat frame;
  std::optional<vision::TeachPerception> perception;
  Json source;
  if (from_world) {
    Expected<Pose2> pose = ParsePose(sim_args.pose);
    if (!pose) return Fail(io, pose.error());
    if (!(sim_args.time >= 0.0)) return Fail(io, Error::InvalidInput("--time must be >= 0 s"));
    sim::SimulatorOptions sim_options;
    sim_options.render.threads = sim_args.threads;
    Expected<std::unique_ptr<sim::Simulator>> simulator = LoadSimulator(sim_args, sim_options);
    if (!simulator) return Fail(io, simulator.error());
    const sim::Simulator& sim = **simulator;
    options.guide_line.curb_on_right = sim.scene().world().curb.side == sim::CurbSide::kRight;
    // Calibration at the teach start (the world's start pose, time 0), with Alg. 5.1.
    sim::RenderOptions render = sim_options.render;
    const auto grab = [&](double exposure) -> Expected<cv::Mat> {
      sim::RenderOptions r = render;
      r.exposure = exposure;
      return sim.RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, r);
    };
    Expected<vision::TeachPerception> calibrated = vision::TeachPerception::Calibrate(
        sim.RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, render), sim.camera_model(),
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
    Expected<vision::TeachPerception> calibrated =
        vision::TeachPerception::Calibrate(calibration_frame, *camera, args.curb_distance, options);
    if (!calibrated) return Fail(io, calibrated.error());
    perception = std::move(*calibrated);
    source = {{"image", args.image_path}};
  }

  // A frame of another size is no crash: every part reports why it found nothing.
  const vision::PerceptionResult result = perception->Perceive(frame, sim_args.exposure);
  const vision::GuideLineResult& g = result.guide_line;
  if (!args.annotate.empty()) {
    const cv::Mat figure =
        report::RenderPerceptionFigure(frame, *perception, result, thesis_windows);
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
                   {"exposure", exposure}}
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

}  // namespace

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
  perceive_cmd->add_flag("--json", sim_args.json,
                         "print JSON: guide_line.{found,gamma,distance,ahead,reason}, "
                         "hand.command, exposure");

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
  learn_cmd->add_option("--out", learn_args.out, "map.json to write")->required();
  learn_cmd->add_option("--figures", learn_args.figures,
                        "directory for map_recorded.png, map_model_only.png, "
                        "map_uncorrected.png, map_planned.png, map_errors.png");
  learn_cmd->add_option("--trace", learn_args.trace,
                        "CSV of every cycle: mode, odometry, model-only and corrected poses, "
                        "ground truth, guide line");
  bool no_curb_anchor = false;
  learn_cmd->add_flag("--no-curb-anchor", no_curb_anchor,
                      "record the nodes from the odometer model alone (no guide-line anchoring)");
  learn_cmd->add_option("--max-time", learn_args.max_time, "give up after this many s simulated")
      ->capture_default_str();
  learn_cmd->add_option("--threads", learn_args.threads, "render threads")->capture_default_str();
  learn_cmd->add_flag("--json", learn_args.json,
                      "print the summary as JSON (completed, distance_m, nodes_before_planning, "
                      "nodes_after_planning, left_sidewalk, curb_contacts, lateral_offset_p95_m, "
                      "node_error_max_m, node_error_max_model_only_m, "
                      "node_error_max_uncorrected_m, wall_s, sim_s)");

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
    return RunGuide(guide_args, out, err);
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
