// The two-mirror omni-camera (thesis Chapter 3): one perspective camera at the shared outer
// focus of two coaxial hyperbolic mirrors, so one image holds two views of the scene with a
// baseline along the optical axis.
//
// Frames (docs/design.md): CCS origin at Mirror 1's focus O₁, +Z from the lens toward the mirrors,
// lens centre at Z = −2c₁, Mirror 2's focus O₂ at Z = −2c₁ + 2c₂ = −baseline. Pixels (u, v)
// have their origin at the top-left pixel's centre; the image of a reflection point M is
// u = cx + f·M_x/(M_z + 2c₁), v = cy + f·M_y/(M_z + 2c₁). Elevation α of a scene point from
// mirror k is the angle of O_k→P above that mirror's focal plane (negative toward the lens);
// azimuth θ = atan2(X, Y) is the same for both mirrors.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>

#include "omniguide/core/expected.h"
#include "omniguide/optics/camera_mount.h"
#include "omniguide/optics/hyperbolic_mirror.h"

namespace omniguide::optics {

enum class MirrorId { kMirror1 = 1, kMirror2 = 2 };  ///< 1: big, far; 2: small, near the lens

enum class ProjectionMethod {
  kClosedForm,       ///< Eq. 3.3 in the ERRATA 1 convention
  kExactReflection,  ///< ray–quadric intersection + law of reflection, root-found
};

/// Why a scene point is or is not seen through a mirror.
enum class Visibility {
  kVisible,
  kAboveFocalPlane,      ///< elevation > rim elevation: behind the mirror's field
  kInsideMirror,         ///< the point lies between the focus and the mirror surface
  kHiddenBehindMirror2,  ///< (Mirror 1) its reflection images inside Mirror 2's disc
  kBlockedByCameraBody,  ///< the incoming ray passes through the camera and lens body
};
std::string_view ToString(Visibility visibility);

struct MirrorShape {
  double a = 0.0;                    ///< m
  double b = 0.0;                    ///< m
  std::optional<double> rim_radius;  ///< m; default a²/b
};

/// The camera and lens behind the lens centre, modelled as a solid cylinder on the axis; it is
/// what the camera sees of itself at the centre of Mirror 2 (thesis §2.2.1: "the camera appears
/// as a black circle"). Defaults: ARCAM-200SO (33 × 33 × 50 mm) with its C-mount lens.
struct CameraBody {
  double radius = 0.025;  ///< m
  double length = 0.10;   ///< m, extending from the lens centre away from the mirrors
};

/// How one mirror sits relative to the lens axis in a built camera. The mirror is
/// moved as a rigid body: first tipped about its own focus, then shifted. Its spin about its own
/// axis is invisible (the mirror is a surface of revolution) and so has no parameter.
struct MirrorAlignment {
  /// Shift of the focus across the lens axis, CCS (x, y) (m).
  Eigen::Vector2d lateral_offset = Eigen::Vector2d::Zero();
  /// Shift of the focus along the lens axis, +Z toward the mirrors (m).
  double axial_offset = 0.0;
  /// The mirror axis tipped by this angle (rad, ≥ 0) …
  double tilt = 0.0;
  /// … toward this azimuth (rad, atan2(X, Y) as everywhere in the CCS).
  double tilt_azimuth = 0.0;
  bool IsNominal() const;
  /// The tilt as a rotation vector (x, y components; z = 0) (rad).
  Eigen::Vector2d TiltVector() const;
};

/// The difference between a built camera and its design (camera.yaml `as_built`). All zero is
/// the design. The lens is the reference: the CCS stays where the design puts it (lens centre
/// at Z = −2c₁ on the lens axis), and the mirrors move relative to it.
struct AsBuilt {
  Eigen::Vector2d principal_point_offset = Eigen::Vector2d::Zero();  ///< px
  double focal_length_error = 0.0;  ///< relative: 0.01 is a focal length 1 % long
  MirrorAlignment mirror1, mirror2;
  bool IsNominal() const;
};

struct TwoMirrorCameraConfig {
  int width = 1600;                               ///< px
  int height = 1200;                              ///< px
  double focal_length_px = 2187.5;                ///< px, as designed
  Eigen::Vector2d principal_point{799.5, 599.5};  ///< px, as designed
  MirrorShape mirror1{0.0958, 0.1154, std::nullopt};
  MirrorShape mirror2{0.0241, 0.0438, std::nullopt};
  CameraBody body;
  CameraMount mount;
  AsBuilt as_built;  ///< how the camera differs from the design (zero: it does not)
};

/// A back-projected pixel: the scene ray through the mirror's focus. (On an as-built camera
/// the reflected rays no longer meet in one point: `origin` is then the reflection point.)
struct MirrorRay {
  MirrorId mirror = MirrorId::kMirror1;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();            ///< O_k in the CCS (m)
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();        ///< unit, from O_k toward the scene
  Eigen::Vector3d reflection_point = Eigen::Vector3d::Zero();  ///< M on the mirror, CCS (m)
  double elevation = 0.0;                                      ///< rad
  double azimuth = 0.0;                                        ///< rad, atan2(X, Y)
};

/// A triangulated scene point with its first-order uncertainty.
struct StereoPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< CCS (m)
  double range = 0.0;                               ///< |P − O₁| (m), Eq. 3.13
  /// Covariance of `point` (m²) for independent pixel noise of the given sigma on u₁, v₁, u₂,
  /// v₂: J Σ Jᵀ with J the 3×4 Jacobian (central differences). Zero when sigma is 0.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  /// √trace(covariance) (m): the RMS 3-D position error.
  double sigma = 0.0;
  /// Standard deviation of the range along the O₁ ray (m).
  double range_sigma = 0.0;
};

/// Mirror k as an equivalent unified (Mei) camera. With p = P − O_k and the Mei frame
/// (x, y, z)_Mei = (p_x, p_y, −p_z) (a reflection, not a rotation: a mirror image is
/// mirror-reversed), the closed-form projection is exactly Mei's model
///   u = cx + γ x / (z + ξ‖p‖),  v = cy + γ y / (z + ξ‖p‖),
/// with ξ = 2bc/(b² + c²), γ = f·a²/(b² + c²) (px), the same principal point, no distortion.
struct UnifiedModel {
  double xi = 0.0;
  double gamma = 0.0;  ///< px
  Eigen::Vector2d principal_point = Eigen::Vector2d::Zero();
  /// Maps a CCS point to the Mei frame of this mirror.
  Eigen::Vector3d ToMeiFrame(const Eigen::Vector3d& p_ccs) const;
  Eigen::Vector3d focus = Eigen::Vector3d::Zero();  ///< O_k (CCS)
};

class TwoMirrorCamera {
 public:
  /// Validates the configuration; errors name the offending key as in camera.yaml.
  static Expected<TwoMirrorCamera> Create(const TwoMirrorCameraConfig& config);

  const TwoMirrorCameraConfig& config() const { return config_; }
  const HyperbolicMirror& mirror(MirrorId id) const {
    return id == MirrorId::kMirror1 ? mirror1_ : mirror2_;
  }
  /// Whether the camera is exactly the design (no `as_built` difference). Only then are the
  /// views central and the closed forms (Eq. 3.3, 3.12–3.15) exact.
  bool is_nominal() const { return nominal_; }
  /// The same camera as designed: what software is given when it has no calibration.
  TwoMirrorCamera Nominal() const;
  /// Focal length and principal point as built (the design's with the `as_built` errors).
  double focal_length_px() const { return focal_length_px_; }
  const Eigen::Vector2d& principal_point() const { return principal_point_; }
  /// |O₁O₂| = 2c₁ − 2c₂ (m), as designed.
  double baseline() const { return baseline_; }
  /// O_k in the CCS, as built.
  Eigen::Vector3d focus(MirrorId id) const;
  /// Mirror k's focus frame in the CCS, as built (identity rotation when aligned).
  const Pose3& T_cam_mirror(MirrorId id) const {
    return id == MirrorId::kMirror1 ? T_cam_mirror1_ : T_cam_mirror2_;
  }
  /// The lens centre (0, 0, −2c₁).
  Eigen::Vector3d lens_centre() const { return {0.0, 0.0, -mirror1_.focus_distance()}; }
  /// Radius of the mirror's rim in the image (px).
  double rim_image_radius_px(MirrorId id) const;
  /// Elevation range [min, max] (rad) that mirror k shows in the image: Mirror 1 starts where
  /// it emerges from behind Mirror 2; Mirror 2 starts at −π/2 (its centre sees the camera).
  std::pair<double, double> visible_elevation_range(MirrorId id) const;
  Pose3 T_base_cam() const { return config_.mount.T_base_cam(); }

  /// Whether P (CCS, m) is seen through mirror k, and if not, why.
  Visibility CheckVisibility(const Eigen::Vector3d& p_ccs, MirrorId id) const;
  /// Projection of P through mirror k, nullopt unless CheckVisibility says kVisible.
  std::optional<Eigen::Vector2d> Project(
      const Eigen::Vector3d& p_ccs, MirrorId id,
      ProjectionMethod method = ProjectionMethod::kClosedForm) const;
  /// Closed-form projection without the visibility test (P below the mirror's focal plane and
  /// not at O_k); for hot loops that have already decided visibility. On an as-built camera it
  /// is the exact projection (the closed form does not hold there), or NaN where that fails.
  Eigen::Vector2d ProjectClosedForm(const Eigen::Vector3d& p_ccs, MirrorId id) const;
  /// Exact projection by ray tracing, without the occlusion tests; nullopt if no reflection
  /// reaches P. Aligned: ray–quadric intersection, law of reflection, Brent root on the image
  /// radius in P's meridional plane. As built: the reflection point where the light path
  /// lens → M → P is stationary (Fermat), by Newton in the mirror's focus frame.
  std::optional<Eigen::Vector2d> ProjectExact(const Eigen::Vector3d& p_ccs, MirrorId id) const;

  /// Which mirror a pixel shows: Mirror 2 within its rim image, Mirror 1 in the ring out to its
  /// rim image, none beyond.
  std::optional<MirrorId> MirrorAtPixel(const Eigen::Vector2d& pixel) const;
  /// Back-projects a pixel through mirror k (exact: lens ray ∩ mirror, then the focal
  /// property). nullopt when the pixel is outside that mirror's image.
  std::optional<MirrorRay> BackProject(const Eigen::Vector2d& pixel, MirrorId id) const;

  /// Triangulates a scene point from its Mirror 1 and Mirror 2 pixels by the law of sines in
  /// the triangle O₁O₂P (Eq. 3.12–3.15, sign fixed by the round trip, ERRATA 5):
  ///   d = h cos α₂ / sin(α₂ − α₁),  P = d (cos α₁ sin θ, cos α₁ cos θ, sin α₁).
  /// θ is the circular mean of the two azimuths. On an as-built camera the two rays need not
  /// meet: the point is the midpoint of their closest approach. nullopt when a pixel is outside its
  /// mirror or the disparity α₂ − α₁ is not positive. pixel_sigma (px) ≥ 0 fills the covariance.
  std::optional<StereoPoint> Triangulate(const Eigen::Vector2d& pixel1,
                                         const Eigen::Vector2d& pixel2,
                                         double pixel_sigma = 0.0) const;

  /// Mirror k as a unified (Mei) camera (see UnifiedModel), as designed.
  UnifiedModel Unified(MirrorId id) const;
  /// Whether the segment p0–p1 (CCS) passes through the camera and lens body.
  bool SegmentHitsCameraBody(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) const;

 private:
  TwoMirrorCamera(const TwoMirrorCameraConfig& config, HyperbolicMirror mirror1,
                  HyperbolicMirror mirror2);
  /// The reflection point (mirror k's focus frame) of a pixel's lens ray, or nullopt outside
  /// that mirror's image.
  std::optional<Eigen::Vector3d> ReflectionPoint(const Eigen::Vector2d& pixel, MirrorId id) const;
  /// Unit direction from O_k toward the scene for a pixel of mirror k.
  std::optional<Eigen::Vector3d> SceneDirection(const Eigen::Vector2d& pixel, MirrorId id) const;
  std::optional<Eigen::Vector3d> TriangulatePoint(const Eigen::Vector2d& pixel1,
                                                  const Eigen::Vector2d& pixel2) const;
  /// As built: the lens ray of a pixel meets mirror k's sheet inside its rim at the returned
  /// CCS point (nullopt otherwise); `reflected` gets the unit reflected direction (CCS).
  std::optional<Eigen::Vector3d> TraceLensRay(const Eigen::Vector2d& pixel, MirrorId id,
                                              Eigen::Vector3d* reflected) const;
  std::optional<Eigen::Vector2d> ProjectExactAsBuilt(const Eigen::Vector3d& p_ccs,
                                                     MirrorId id) const;

  TwoMirrorCameraConfig config_;
  HyperbolicMirror mirror1_;
  HyperbolicMirror mirror2_;
  double baseline_ = 0.0;
  bool nominal_ = true;
  double focal_length_px_ = 0.0;
  Eigen::Vector2d principal_point_ = Eigen::Vector2d::Zero();
  Pose3 T_cam_mirror1_ = Pose3::Identity();
  Pose3 T_cam_mirror2_ = Pose3::Identity();
};

}  // namespace omniguide::optics
