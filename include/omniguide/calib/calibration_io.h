// calibration.yaml: what `omniguide calibrate-camera` found, for `perceive`, `learn` and
// `guide --calibration`. Versioned, read strictly (unknown keys, missing
// keys, NaN and out-of-range values are refused with the file, the key and the reason),
// written atomically.
//
//   version: 1
//   method: model                     # or pano-mapping
//   image: {width: 1600, height: 1200}
//   design: {mirror1: {a: 0.0958, b: 0.1154}, mirror2: {a: 0.0241, b: 0.0438}}
//   model:                            # method model: the camera as built
//     focal_length_px: 2209.4
//     principal_point: [804.5, 599.5]
//     mirror1: {lateral_offset: [0, 0], axial_offset: 0.002, tilt_deg: 0, tilt_azimuth_deg: 0}
//     mirror2: {...}
//     sigma: {focal_length_px: 1.3, principal_point: [0.45, 0.45], ...}   # 1-σ, informative
//   pano_mapping:                     # method pano-mapping: Table 4.3-style, per mirror
//     baseline: 0.2
//     mirror1: {centre: [u, v], f_r: [a0, …, a5], elevation_range_deg: [lo, hi]}
//     mirror2: {...}
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "omniguide/calib/pano_mapping.h"
#include "omniguide/calib/two_mirror_fit.h"
#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::calib {

enum class CalibrationMethod { kModel, kPanoMapping };
const char* ToString(CalibrationMethod method);

struct CameraCalibration {
  CalibrationMethod method = CalibrationMethod::kModel;
  int width = 0, height = 0;             ///< px: the images it was made from
  optics::MirrorShape mirror1, mirror2;  ///< the design it was made for
  /// Method model: the fitted camera (design shapes, fitted as_built) and the 1-σ of the 13
  /// parameters (TwoMirrorParameters order).
  std::optional<optics::TwoMirrorCameraConfig> model;
  std::optional<Eigen::Matrix<double, kTwoMirrorParameterCount, 1>> model_sigma;
  /// Method pano-mapping: the per-mirror tables' inputs (the tables are rebuilt on reading).
  std::optional<PanoMapping> pano_mapping;
};

std::string ToCalibrationYaml(const CameraCalibration& calibration,
                              const std::string& comment = "");
Expected<CameraCalibration> ParseCalibrationYaml(const std::string& text,
                                                 const std::string& source);
Expected<CameraCalibration> LoadCalibrationYaml(const std::filesystem::path& path);
Status SaveCalibrationYaml(const std::filesystem::path& path, const CameraCalibration& calibration,
                           const std::string& comment = "");

/// The camera the software should use: `design` as the calibration found it. Refused when the
/// calibration is for another image size or other mirrors, or is a pano-mapping one (it
/// locates landmarks; the perception needs the model).
Expected<optics::TwoMirrorCamera> ApplyCalibration(const optics::TwoMirrorCamera& design,
                                                   const CameraCalibration& calibration,
                                                   const std::string& source);

}  // namespace omniguide::calib
