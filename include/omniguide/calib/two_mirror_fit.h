// The physical two-mirror model fitted by nonlinear least squares.
//
// Parameters (13): the lens's focal length and principal point (px), and for each mirror the
// pose of its focus frame relative to the lens — lateral offset (x, y) and axial offset (m),
// tilt as a rotation vector (x, y) (rad) — the `as_built` block of camera.yaml. The mirrors'
// shapes (a, b) are the design's. Residuals: the exact reprojection (TwoMirrorCamera's
// Fermat ray trace) of each landmark in each mirror that sees it, minus its detection (px).
// Solved with Ceres (Levenberg–Marquardt, central-difference Jacobians: the projection is an
// iteration, not a formula); the covariance is the solver's (JᵀJ)⁻¹ scaled by the residuals'
// variance, so a parameter's σ is what the detections' noise leaves undetermined.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "omniguide/calib/board_detection.h"
#include "omniguide/calib/landmark_rig.h"
#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::calib {

constexpr int kTwoMirrorParameterCount = 13;

/// The 13 parameters in their solver order, with units for reports.
struct TwoMirrorParameterInfo {
  const char* name;
  const char* unit;
};
const std::array<TwoMirrorParameterInfo, kTwoMirrorParameterCount>& TwoMirrorParameters();

/// The parameter vector of a camera (its as-built values), and the camera of a vector.
Eigen::Matrix<double, kTwoMirrorParameterCount, 1> ToParameterVector(
    const optics::TwoMirrorCameraConfig& config);
optics::TwoMirrorCameraConfig FromParameterVector(
    const optics::TwoMirrorCameraConfig& design,
    const Eigen::Matrix<double, kTwoMirrorParameterCount, 1>& parameters);

/// Which camera parameters a fit frees; the rest stay at the design.
enum class FitScope {
  kIntrinsics,          ///< focal length and principal point (3)
  kIntrinsicsAndAxial,  ///< … and each mirror's axial offset (5)
  kFull,                ///< all 13
};
const char* FitScopeName(FitScope scope);

struct TwoMirrorFitOptions {
  int max_iterations = 100;
  /// Rounds of dropping detections beyond 4× the RMS (and 4σ) and fitting again.
  int outlier_rounds = 2;
  /// Landmark fits: also fit the narrower scopes on the same detections and keep the lowest
  /// BIC. A one-sided grid (Table 4.4) of a camera near its design cannot support 13
  /// parameters: their freedom fits the noise and costs 3-D accuracy. Checkerboard fits are
  /// always full (the boards' poses need the mirrors' freedom to be told apart from them).
  bool select_scope = true;
  int min_landmarks_per_mirror = 12;
  /// The detections' noise per axis (px): it weighs the detections against the priors.
  double detection_sigma_px = 0.5;
  /// Priors (1-σ) on how far the camera is from its design: assembly tolerances of a camera
  /// aligned the thesis's way (§4.3: a leveler, a blueprint and the eye). They decide only
  /// what the landmarks leave undetermined (a one-sided rig such as Table 4.4's hardly sees a
  /// mirror's tilt across it); a ring rig's landmarks outweigh them. 0 turns a prior off.
  double prior_focal_length_share = 0.02;  ///< of the design focal length
  double prior_principal_point_px = 10.0;
  double prior_lateral_offset = 0.002;  ///< m
  double prior_axial_offset = 0.003;    ///< m
  double prior_tilt = 0.0175;           ///< rad (1°)
  bool IsValid(std::string* error) const;
};

struct TwoMirrorFit {
  optics::TwoMirrorCameraConfig config;  ///< the design with the fitted as_built block
  Eigen::Matrix<double, kTwoMirrorParameterCount, 1> parameters =
      Eigen::Matrix<double, kTwoMirrorParameterCount, 1>::Zero();
  Eigen::Matrix<double, kTwoMirrorParameterCount, 1> sigma =  ///< 1-σ of each parameter
      Eigen::Matrix<double, kTwoMirrorParameterCount, 1>::Zero();
  Eigen::Matrix<double, kTwoMirrorParameterCount, kTwoMirrorParameterCount> covariance =
      Eigen::Matrix<double, kTwoMirrorParameterCount, kTwoMirrorParameterCount>::Zero();
  std::array<int, 2> points{};     ///< detections used per mirror
  std::array<int, 2> rejected{};   ///< detections dropped as outliers per mirror
  std::array<double, 2> rms_px{};  ///< reprojection RMS per mirror
  /// The parameters the fit freed (the σ and covariance are the full model's either way) and
  /// the detections' χ² (residuals in detection σ, squared, summed).
  FitScope scope = FitScope::kFull;
  double chi2 = 0.0;
  int iterations = 0;
  bool converged = false;
  double seconds = 0.0;
  /// Checkerboard fits: the sightings fitted (indices into the input; those left out had no
  /// 4 corners in a mirror to guess a pose from) and each one's fitted pose T_cam_board (CCS).
  std::vector<int> board_indices;
  std::vector<Eigen::Isometry3d> T_cam_board;
};

/// Fits the model to landmark detections (positions known in the CCS). The design camera is
/// the first guess. Fails with the mirror and the count when a mirror sees too few landmarks,
/// and when the fit does not converge or its covariance is singular (a degenerate layout).
Expected<TwoMirrorFit> FitTwoMirrorModel(const std::vector<LandmarkDetection>& detections,
                                         const optics::TwoMirrorCamera& design,
                                         const TwoMirrorFitOptions& options = {});

/// Fits the model to checkerboard sightings: the 13 camera parameters and
/// each sighting's pose T_cam_board (6 more, guessed first from the design's rays of its
/// Mirror 1 corners, else its Mirror 2 corners). The residuals are the corners' exact
/// reprojections in both mirrors; `sigma` and `covariance` are the camera's with the poses
/// left free (marginalised). `min_landmarks_per_mirror` counts corners here. Fails as the
/// landmark fit does, and when no sighting has 4 corners in a mirror.
Expected<TwoMirrorFit> FitTwoMirrorModelToBoards(const std::vector<BoardSighting>& boards,
                                                 const BoardLayout& layout,
                                                 const optics::TwoMirrorCamera& design,
                                                 const TwoMirrorFitOptions& options = {});

}  // namespace omniguide::calib
