#include "omniguide/optics/design.h"

#include <cmath>

#include "omniguide/core/units.h"

namespace omniguide::optics {
namespace {

bool PositiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

// Eq. 3.9, 3.16–3.18 for one mirror of rim radius x at focus distance d.
MirrorDesign DesignMirror(double rim_radius, double focus_distance, double focal_length) {
  MirrorDesign mirror;
  mirror.focus_distance = focus_distance;
  mirror.rim_radius = rim_radius;
  mirror.rim_half_angle = std::atan2(rim_radius, focus_distance);  // Eq. 3.9
  mirror.c = 0.5 * focus_distance;                                 // Eq. 3.17
  const double s = std::sin(mirror.rim_half_angle), co = std::cos(mirror.rim_half_angle);
  mirror.b = mirror.c * (1.0 - s) / co;  // Eq. 3.16, minus root (ERRATA 3)
  mirror.a = std::sqrt(mirror.c * mirror.c - mirror.b * mirror.b);       // Eq. 3.2
  mirror.rim_image_radius = focal_length * rim_radius / focus_distance;  // Eq. 3.4/3.5
  mirror.elevation_min = -kPi / 2.0;
  mirror.elevation_max = 0.0;
  return mirror;
}

}  // namespace

bool DesignOptions::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& reason) {
    if (error) *error = reason;
    return false;
  };
  if (!PositiveFinite(focal_length)) return fail("--focal must be a positive length (m)");
  if (!PositiveFinite(rim_image_radius)) {
    return fail("--rim-image-radius must be a positive length on the sensor (m)");
  }
  if (!std::isfinite(radius_ratio) || radius_ratio <= 0.0 || radius_ratio >= 1.0) {
    return fail("--radius-ratio must be in (0, 1): Mirror 2 images inside Mirror 1");
  }
  if (!PositiveFinite(mirror2_rim_radius))
    return fail("--mirror2-rim must be a positive length (m)");
  if (!PositiveFinite(baseline)) return fail("--baseline must be a positive length (m)");
  return true;
}

Expected<DesignSummary> DesignTwoMirrorCamera(const DesignOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  DesignSummary summary;
  summary.options = options;
  const double f = options.focal_length;
  const double r1 = options.rim_image_radius;
  const double r2 = options.radius_ratio * r1;
  const double d2 = f * options.mirror2_rim_radius / r2;  // Eq. 3.5
  const double d1 = d2 + options.baseline;
  const double x1 = d1 * r1 / f;  // Eq. 3.4
  summary.mirror2 = DesignMirror(options.mirror2_rim_radius, d2, f);
  summary.mirror1 = DesignMirror(x1, d1, f);

  // The designed mirrors must form a valid camera; it also gives Mirror 1's hidden part.
  TwoMirrorCameraConfig config;
  config.focal_length_px = 1.0;  // any unit works for angles
  config.width = config.height = 100000;
  config.principal_point = {0.0, 0.0};
  config.mirror1 = {summary.mirror1.a, summary.mirror1.b, std::nullopt};
  config.mirror2 = {summary.mirror2.a, summary.mirror2.b, std::nullopt};
  Expected<TwoMirrorCamera> camera = TwoMirrorCamera::Create(config);
  if (!camera) {
    return Error::InvalidInput("the design does not give a usable camera: " +
                               camera.error().message);
  }
  const auto [mirror1_min, mirror1_max] = camera->visible_elevation_range(MirrorId::kMirror1);
  summary.mirror1.elevation_min = mirror1_min;
  summary.mirror1.elevation_max = mirror1_max;
  summary.stereo_elevation_min = std::max(mirror1_min, summary.mirror2.elevation_min);
  summary.stereo_elevation_max = std::min(mirror1_max, summary.mirror2.elevation_max);
  return summary;
}

Expected<TwoMirrorCameraConfig> CameraConfigFromDesign(const DesignSummary& design,
                                                       double pixel_pitch, int width, int height) {
  if (!PositiveFinite(pixel_pitch)) {
    return Error::InvalidInput("--pixel-pitch must be a positive length (m)");
  }
  TwoMirrorCameraConfig config;
  config.width = width;
  config.height = height;
  config.focal_length_px = design.options.focal_length / pixel_pitch;
  config.principal_point = {0.5 * (width - 1), 0.5 * (height - 1)};
  config.mirror1 = {design.mirror1.a, design.mirror1.b, std::nullopt};
  config.mirror2 = {design.mirror2.a, design.mirror2.b, std::nullopt};
  Expected<TwoMirrorCamera> camera = TwoMirrorCamera::Create(config);
  if (!camera) return camera.error();
  return config;
}

}  // namespace omniguide::optics
