// The unified omnidirectional camera model with lens distortion (Mei & Rives 2007), as OpenCV's
// `cv::omnidir` uses it: the generic single-view model the camera calibrator fits to
// checkerboard views of any central catadioptric or fisheye camera, and the
// form each mirror of a fitted two-mirror camera is exported in.
//
// A point X in the camera frame goes onto the unit sphere, Xs = X / ‖X‖, is projected from the
// point ξ behind the sphere's centre onto the normalised plane, m = (xs, ys) / (zs + ξ), is
// distorted (radial k1, k2; tangential p1, p2: the Brown–Conrady terms OpenCV uses), and is
// mapped to pixels by K = [fx s cx; 0 fy cy; 0 0 1]. ξ = 0 is a pinhole, ξ = 1 a parabolic
// mirror; a hyperbolic mirror with a perspective lens lies between.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <string>

namespace omniguide::calib {

struct MeiIntrinsics {
  double xi = 1.0;                ///< mirror parameter ξ ≥ 0
  double fx = 400.0, fy = 400.0;  ///< px (the generalised focal lengths, γ in Mei's paper)
  double skew = 0.0;              ///< px, K's (0, 1) entry
  double cx = 640.0, cy = 480.0;  ///< px, principal point
  double k1 = 0.0, k2 = 0.0;      ///< radial distortion
  double p1 = 0.0, p2 = 0.0;      ///< tangential distortion
  /// ξ ≥ 0 and finite, focal lengths > 0, everything finite; the error names the field.
  bool IsValid(std::string* error) const;
};

/// The ten intrinsics in the order a solver holds them.
enum MeiParameter { kXi, kFx, kFy, kSkew, kCx, kCy, kK1, kK2, kP1, kP2, kMeiParameterCount };

/// The projection on any scalar type (double, or a solver's dual numbers): `intrinsics` in
/// MeiParameter order, `point` in the camera frame. False where the model cannot image the
/// point (the origin, or zs + ξ ≤ 0: behind the projection centre).
template <typename T>
bool ProjectMeiGeneric(const T* intrinsics, const T* point, T* pixel) {
  using std::sqrt;
  const T norm = sqrt(point[0] * point[0] + point[1] * point[1] + point[2] * point[2]);
  if (!(norm > T(0))) return false;
  const T denominator = point[2] / norm + intrinsics[kXi];
  if (!(denominator > T(0))) return false;
  // The normalised plane, then radial and tangential distortion, then K.
  const T x = point[0] / norm / denominator, y = point[1] / norm / denominator;
  const T r2 = x * x + y * y;
  const T radial = T(1) + intrinsics[kK1] * r2 + intrinsics[kK2] * r2 * r2;
  const T p1 = intrinsics[kP1], p2 = intrinsics[kP2];
  const T xd = x * radial + T(2) * p1 * x * y + p2 * (r2 + T(2) * x * x);
  const T yd = y * radial + p1 * (r2 + T(2) * y * y) + T(2) * p2 * x * y;
  pixel[0] = intrinsics[kFx] * xd + intrinsics[kSkew] * yd + intrinsics[kCx];
  pixel[1] = intrinsics[kFy] * yd + intrinsics[kCy];
  return true;
}

/// The intrinsics as a MeiParameter-ordered array, and back.
void ToArray(const MeiIntrinsics& camera, double* intrinsics);
MeiIntrinsics FromArray(const double* intrinsics);

/// The pixel of a camera-frame point (m), or nothing where the model cannot image it (the
/// origin, or zs + ξ ≤ 0: behind the projection centre).
std::optional<Eigen::Vector2d> ProjectMei(const MeiIntrinsics& camera,
                                          const Eigen::Vector3d& point_camera);

/// The unit ray (camera frame) a pixel sees, or nothing where no ray maps to it: the
/// distortion does not invert there (Newton on the normalised plane, `max_iterations`, to
/// `tolerance` in normalised units; a root where the distortion has folded over, its Jacobian
/// reversed, is refused), or the lifted point leaves the sphere (ξ > 1 and the pixel beyond
/// the rim of the image circle). ProjectMei(UnprojectMei(px)) = px; UnprojectMei(ProjectMei(X))
/// is X's direction wherever the distortion is one-to-one between the axis and X.
std::optional<Eigen::Vector3d> UnprojectMei(const MeiIntrinsics& camera,
                                            const Eigen::Vector2d& pixel, int max_iterations = 20,
                                            double tolerance = 1e-12);

/// The same for a point given in another frame (a checkerboard's), with the pose of that frame
/// in the camera's: point_camera = T_camera_object · point_object.
inline std::optional<Eigen::Vector2d> ProjectMei(const MeiIntrinsics& camera,
                                                 const Eigen::Isometry3d& T_camera_object,
                                                 const Eigen::Vector3d& point_object) {
  return ProjectMei(camera, T_camera_object * point_object);
}

}  // namespace omniguide::calib
