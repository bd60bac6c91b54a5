// camera.yaml: the two-mirror camera's intrinsics, mirrors and mount (DESIGN.md "Files").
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
