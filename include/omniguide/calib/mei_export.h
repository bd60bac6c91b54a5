// Each mirror's view of a (fitted) two-mirror camera as an OpenCV omnidir (Mei) camera
//: what users of cv::omnidir, Kalibr or OCamCalib can load.
//
// A mirror image is mirror-reversed, so the Mei frame is a reflection of the CCS, not a
// rotation: object points go in as D·p (D = diag(1, 1, −1)), then a rigid pose (rvec, tvec)
// and the unified model with distortion. On the design camera this is exact with no distortion
// (TwoMirrorCamera::Unified); on an as-built camera the view is slightly non-central and the
// Mei model an approximation, fitted by Levenberg–Marquardt to the exact model's pixels of a
// dense set of scene points (every 10° of azimuth, 12 elevations across the mirror's view, at
// 1 m and 4 m) and scored against cv::omnidir::projectPoints on those points.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "omniguide/calib/mei_camera.h"
#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::calib {

struct MeiExport {
  MeiIntrinsics intrinsics;
  /// The rigid pose applied to the reflected CCS point D·p (angle-axis rvec, tvec in m), as
  /// cv::omnidir::projectPoints takes it.
  Eigen::Vector3d rvec = Eigen::Vector3d::Zero(), tvec = Eigen::Vector3d::Zero();
  int points = 0;
  double rms_px = 0.0, max_px = 0.0;  ///< Mei fit against the exact model
  /// cv::omnidir::projectPoints with these parameters against the exact model (px).
  double opencv_rms_px = 0.0, opencv_max_px = 0.0;
};

Expected<MeiExport> ExportMei(const optics::TwoMirrorCamera& camera, optics::MirrorId id);

}  // namespace omniguide::calib
