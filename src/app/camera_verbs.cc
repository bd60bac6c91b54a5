// `omniguide project`, `triangulate` and `coverage`: the camera model at work (Eq. 3.3, 3.12–3.16).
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

namespace {

Expected<optics::TwoMirrorCamera> LoadCamera(const std::string& path) {
  return optics::LoadCameraYaml(path);
}

}  // namespace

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

void AddProjectVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  struct Flags {
    std::string camera_path;
    std::string method = "closed-form";
  };
  auto args = std::make_shared<Flags>();
  CLI::App* cmd =
      app.add_subcommand("project",
                         "Project CCS points (stdin CSV X,Y,Z in m) to pixels through both mirrors "
                         "(stdout CSV u1,v1,u2,v2; nan where a mirror does not see the point)");
  cmd->add_option("--camera", args->camera_path, "camera.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--method", args->method, "closed-form (Eq. 3.3) or exact (ray traced)")
      ->check(CLI::IsMember({"closed-form", "exact"}))
      ->capture_default_str();

  verbs.push_back({cmd, [args, io] { return RunProject(args->camera_path, args->method, io); }});
}

void AddTriangulateVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  struct Flags {
    std::string camera_path;
    double pixel_sigma = 0.0;
  };
  auto args = std::make_shared<Flags>();
  CLI::App* cmd =
      app.add_subcommand("triangulate",
                         "Triangulate points from pixel pairs (stdin CSV u1,v1,u2,v2) to CCS "
                         "coordinates (stdout CSV X,Y,Z in m)");
  cmd->add_option("--camera", args->camera_path, "camera.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  CLI::Option* sigma =
      cmd->add_option("--pixel-sigma", args->pixel_sigma,
                      "pixel noise (px); adds a column 'sigma', the first-order RMS 3-D error (m)");

  verbs.push_back({cmd, [args, sigma, io] {
                     return RunTriangulate(args->camera_path, args->pixel_sigma, sigma->count() > 0,
                                           io);
                   }});
}

void AddCoverageVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  struct Flags {
    std::string camera_path;
    optics::CoverageOptions options;
    bool json = false;
    std::string out;
  };
  auto args = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "coverage",
      "Map the ground around the robot seen by both mirrors, one, or none, with the "
      "stereo range uncertainty, for the camera's mount");
  cmd->add_option("--camera", args->camera_path, "camera.yaml (its mount is used)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("--json", args->json, "print a JSON object");
  cmd->add_option("--out", args->out, "write the map as a PNG picture");
  cmd->add_option("--extent", args->options.half_extent, "half side of the map (m)")
      ->capture_default_str();
  cmd->add_option("--cell", args->options.cell_size, "map cell size (m)")->capture_default_str();
  cmd->add_option("--pixel-sigma", args->options.pixel_sigma, "pixel noise (px)")
      ->capture_default_str();

  verbs.push_back({cmd, [args, io] {
                     return RunCoverage(args->camera_path, args->options, args->json, args->out,
                                        io);
                   }});
}

}  // namespace omniguide::app
