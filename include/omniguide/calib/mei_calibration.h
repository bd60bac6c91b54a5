// A generic single-view omnidirectional camera calibrator: the unified Mei
// model (mei_camera.h) fitted to checkerboard corners by nonlinear least squares (Ceres,
// Levenberg–Marquardt), the peer of `cv::omnidir::calibrate` with flags 0 (all ten intrinsics
// free). Each view gets a first pose from its corners' rays under a guessed camera
// (board_pose.h); the guess is the parabolic, undistorted camera (ξ = 1) centred on the image
// whose generalised focal length, searched on a log grid, reprojects the views best. Then
// intrinsics and every pose are refined together on the pixel reprojection error.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "omniguide/calib/checkerboard_views.h"
#include "omniguide/calib/mei_camera.h"
#include "omniguide/core/expected.h"

namespace omniguide::calib {

struct MeiCalibrationOptions {
  /// The focal-length search for the first guess: `focal_candidates` values spaced evenly in
  /// log between these fractions of the image width (fisheye and catadioptric cameras of
  /// 180–360° fields put f between ≈ w/8 and w).
  double focal_min_fraction = 0.1, focal_max_fraction = 1.0;
  int focal_candidates = 40;
  /// A view whose first pose reprojects worse than this (px, RMS) is left out, as
  /// `cv::omnidir::calibrate` leaves out views it cannot initialise.
  double max_initial_rms_px = 20.0;
  /// Levenberg–Marquardt: iterations, and the relative cost change that ends it.
  int max_iterations = 200;
  double function_tolerance = 1e-12;
  bool IsValid(std::string* error) const;
};

struct MeiCalibrationSummary {
  MeiIntrinsics intrinsics;
  /// 1-σ of each intrinsic (MeiParameter order) from the solver's covariance, scaled by the
  /// residuals' own variance.
  std::array<double, kMeiParameterCount> sigma{};
  std::vector<int> used_views;                    ///< indices into the input views
  std::vector<Eigen::Isometry3d> T_camera_board;  ///< per used view
  double rms_px = 0.0;                            ///< reprojection RMS over the used corners
  double initial_rms_px = 0.0;                    ///< the first guess's, same corners
  int iterations = 0;
  bool converged = false;
  double seconds = 0.0;  ///< wall time of the whole calibration
};

/// Errors (kInvalidInput) for options that do not validate, fewer than 3 views, or fewer than
/// 3 views that could be given a first pose (degenerate or hopeless views).
Expected<MeiCalibrationSummary> CalibrateMei(const CheckerboardViews& views,
                                             const MeiCalibrationOptions& options = {});

/// Two cameras that see the same boards (a stereo pair, or the two mirrors of one camera
/// exported as two Mei views), the peer of `cv::omnidir::stereoCalibrate` with flags 0.
struct MeiStereoCalibrationSummary {
  MeiIntrinsics camera1, camera2;
  Eigen::Isometry3d T_camera2_camera1 = Eigen::Isometry3d::Identity();
  std::vector<int> used_views;                     ///< seen and placed by both cameras
  std::vector<Eigen::Isometry3d> T_camera1_board;  ///< per used view
  double rms_px = 0.0;                             ///< over both cameras' corners of the used views
  double rms1_px = 0.0, rms2_px = 0.0;             ///< each camera's share
  int iterations = 0;
  bool converged = false;
  double seconds = 0.0;
};

/// Each camera is first calibrated alone (CalibrateMei), the relative pose is the mean of the
/// views both placed, then everything is refined together on both cameras' pixels. Errors as
/// CalibrateMei's, and fewer than 3 views both cameras could place.
Expected<MeiStereoCalibrationSummary> CalibrateMeiStereo(const StereoCheckerboardViews& views,
                                                         const MeiCalibrationOptions& options = {});

}  // namespace omniguide::calib
