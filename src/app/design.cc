// `omniguide design`: mirror parameters from a lens, sensor and baseline (§3.2.2).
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

}  // namespace

namespace {

// The camera the design makes on the --image sensor (for --camera-out and --preview).
Expected<optics::TwoMirrorCameraConfig> DesignCameraConfig(const DesignArgs& args,
                                                           const optics::DesignSummary& d) {
  const Expected<cv::Size> size = ParseImageSize(args.image);
  if (!size) return size.error();
  return optics::CameraConfigFromDesign(d, args.pixel_pitch, size->width, size->height);
}

// --camera-out: the design's camera.yaml.
Status WriteDesignCamera(const DesignArgs& args, const optics::DesignSummary& d,
                         const Streams& io) {
  const auto camera_config = [&] { return DesignCameraConfig(args, d); };
  Expected<optics::TwoMirrorCameraConfig> config = camera_config();
  if (!config) return config.error();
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
  if (Status s = WriteFileAtomically(args.camera_out, optics::ToCameraYaml(*config, comment)); !s) {
    return s;
  }
  io.err << "omniguide: wrote " << args.camera_out << "\n";
  return Status::Ok();
}

// --profile: each mirror's profile (CSV, m) and a watertight STL (mm).
Status WriteDesignProfiles(const DesignArgs& args, const optics::DesignSummary& d,
                           const Streams& io) {
  if (Status st = EnsureDirectory(args.profile_dir); !st) return st;
  const optics::ProfileOptions profile;
  const std::pair<const char*, const optics::MirrorDesign*> mirrors[] = {{"mirror1", &d.mirror1},
                                                                         {"mirror2", &d.mirror2}};
  for (const auto& [name, m] : mirrors) {
    const Expected<optics::HyperbolicMirror> mirror = optics::HyperbolicMirror::Create(m->a, m->b);
    if (!mirror) return mirror.error();
    const std::string base = args.profile_dir + "/" + name;
    if (Status st =
            WriteFileAtomically(base + "_profile.csv", optics::MirrorProfileCsv(*mirror, profile));
        !st) {
      return st;
    }
    if (Status st = WriteFileAtomically(base + ".stl", optics::MirrorStl(*mirror, name, profile));
        !st) {
      return st;
    }
  }
  io.err << "omniguide: wrote mirror1/mirror2 _profile.csv (m) and .stl (mm) to "
         << args.profile_dir << "\n";
  return Status::Ok();
}

// --preview: the Fig. 3.8 set of a standard scene.
Status WriteDesignPreview(const DesignArgs& args, const optics::DesignSummary& d,
                          const Streams& io) {
  const auto camera_config = [&] { return DesignCameraConfig(args, d); };
  Expected<optics::TwoMirrorCameraConfig> config = camera_config();
  if (!config) return config.error();
  Expected<optics::TwoMirrorCamera> camera = optics::TwoMirrorCamera::Create(*config);
  if (!camera) return camera.error();
  if (Status st = EnsureDirectory(args.preview_dir); !st) return st;
  const sim::PreviewImages images = sim::RenderDesignPreview(*camera, sim::StandardPreviewWorld());
  const std::pair<const char*, const cv::Mat*> outputs[] = {{"perspective", &images.perspective},
                                                            {"mirror1", &images.mirror1},
                                                            {"mirror2", &images.mirror2},
                                                            {"composite", &images.composite}};
  for (const auto& [name, image] : outputs) {
    if (Status st = WriteImage(args.preview_dir + "/" + name + ".png", *image); !st) return st;
  }
  io.err << "omniguide: wrote perspective, mirror1, mirror2, composite .png to " << args.preview_dir
         << "\n";
  return Status::Ok();
}

void PrintDesign(const DesignArgs& args, const optics::DesignSummary& d, const Streams& io) {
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
    return;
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
}

}  // namespace

int RunDesign(const DesignArgs& args, const Streams& io) {
  Expected<optics::DesignSummary> design = optics::DesignTwoMirrorCamera(args.options);
  if (!design) return Fail(io, design.error());
  const optics::DesignSummary& d = *design;
  if (!args.camera_out.empty()) {
    if (Status s = WriteDesignCamera(args, d, io); !s) return Fail(io, s.error());
  }
  if (!args.profile_dir.empty()) {
    if (Status s = WriteDesignProfiles(args, d, io); !s) return Fail(io, s.error());
  }
  if (!args.preview_dir.empty()) {
    if (Status s = WriteDesignPreview(args, d, io); !s) return Fail(io, s.error());
  }
  PrintDesign(args, d, io);
  return kExitOk;
}

void AddDesignVerb(CLI::App& app, const Streams& io, Verbs& verbs) {
  auto args = std::make_shared<DesignArgs>();
  CLI::App* cmd = app.add_subcommand(
      "design",
      "Design the two mirrors for a lens and sensor (Eq. 3.4-3.18); defaults are the "
      "thesis inputs (Table 3.1)");
  cmd->add_option("--focal", args->options.focal_length, "lens focal length f (m)")
      ->capture_default_str();
  cmd->add_option("--rim-image-radius", args->options.rim_image_radius,
                  "image radius of Mirror 1's rim on the sensor (m)")
      ->capture_default_str();
  cmd->add_option("--radius-ratio", args->options.radius_ratio,
                  "Mirror 2 rim image radius / Mirror 1's, in (0, 1)")
      ->capture_default_str();
  cmd->add_option("--mirror2-rim", args->options.mirror2_rim_radius, "Mirror 2 rim radius x2 (m)")
      ->capture_default_str();
  cmd->add_option("--baseline", args->options.baseline, "distance O1-O2 (m)")
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print a JSON object instead of a table");
  cmd->add_option(
      "--camera-out", args->camera_out,
      "also write a camera.yaml for this design, on the sensor given by --pixel-pitch and --image");
  cmd->add_option("--preview", args->preview_dir,
                  "write the Fig. 3.8 set (perspective, mirror1, mirror2, composite PNGs) of a "
                  "standard scene to this directory");
  cmd->add_option("--profile", args->profile_dir,
                  "write each mirror's profile (CSV r,z in m) and a watertight STL (mm) here");
  cmd->add_option("--pixel-pitch", args->pixel_pitch, "sensor pixel pitch (m)")
      ->capture_default_str();
  cmd->add_option("--image", args->image, "sensor size WIDTHxHEIGHT (px)")->capture_default_str();

  verbs.push_back({cmd, [args, io] { return RunDesign(*args, io); }});
}

}  // namespace omniguide::app
