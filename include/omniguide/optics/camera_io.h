// camera.yaml: the two-mirror camera's intrinsics, mirrors and mount (docs/design.md "Files").
//
//   version: 1
//   image: {width: 1600, height: 1200}          # px
//   focal_length_px: 2187.5                      # px
//   principal_point: [799.5, 599.5]              # px, origin at the top-left pixel's centre
//   mirror1: {a: 0.0958, b: 0.1154}              # m; optional rim_radius (m), default a²/b
//   mirror2: {a: 0.0241, b: 0.0438}
//   camera_body: {radius: 0.025, length: 0.10}   # optional (m)
//   mount:                                       # optional; see camera_mount.h
//     position: [0.08, 0.0, 0.55]                # O₁ in the base frame (m)
//     tilt_deg: 78                               # optical axis above horizontal
//     yaw_deg: 0                                 # optional
//     roll_deg: 0                                # optional
//   name: "free text"                            # optional
//   as_built:                                    # optional: the built camera
//     principal_point_offset_px: [5, 0]          # px, added to principal_point
//     focal_length_error: 0.01                   # relative: focal_length_px × (1 + this)
//     mirror1: {axial_offset: 0.002}             # m along +Z (toward the mirrors)
//     mirror2: {lateral_offset: [0, 0.001], tilt_deg: 0.5, tilt_azimuth_deg: 60}
//   Each mirror is tipped about its own focus (tilt_deg ≤ 5, toward tilt_azimuth_deg, the CCS
//   azimuth atan2(X, Y)), then shifted (lateral_offset: CCS x, y in m; axial_offset in m).
//   Missing keys are zero. The simulator renders the camera as built; the software under test
//   is given the design (TwoMirrorCamera::Nominal) unless it is given a calibration.
#pragma once

#include <filesystem>
#include <string>

#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::optics {

/// Parses camera.yaml text. Unknown keys, missing keys, non-numbers, NaN and out-of-range
/// values are refused with `source`, the key path, the line and the reason.
Expected<TwoMirrorCamera> ParseCameraYaml(const std::string& text, const std::string& source);
/// Reads and parses a camera.yaml file.
Expected<TwoMirrorCamera> LoadCameraYaml(const std::filesystem::path& path);
/// Serialises a configuration (round-trips through ParseCameraYaml).
std::string ToCameraYaml(const TwoMirrorCameraConfig& config, const std::string& comment = "");

}  // namespace omniguide::optics
