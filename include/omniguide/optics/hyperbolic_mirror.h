// One hyperbolic mirror of the two-mirror omni-camera (thesis §3.1.1, Eq. 3.1–3.3).
//
// The thesis writes the mirror as R²/a² − Z²/b² = −1 with c = √(a² + b²) (Eq. 3.1–3.2).
// This class works in the mirror's *focus frame*: origin at the inner focus F (the mirror's
// single viewpoint), +Z along the axis from the lens toward the mirror, the lens centre (the
// outer focus) at (0, 0, −2c). The reflecting sheet is
//     (Z + c)²/b² − ρ²/a² = 1,  Z + c ≥ b,  ρ = √(X² + Y²),
// and it is cut at the rim, by default on the focal plane Z = 0 at ρ = a²/b (ERRATA 2), so the
// mirror sees elevations α ∈ (−π/2, 0] (α measured from the focal plane, negative toward the
// lens). Image quantities are given as the *image tangent* t = r/f (radial image distance over
// focal length), so they hold for any focal length unit (metres on the sensor or pixels).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "omniguide/core/expected.h"

namespace omniguide::optics {

class HyperbolicMirror {
 public:
  /// a, b > 0 (m). rim_radius (m) in (0, a²/b]; unset means a²/b (rim on the focal plane).
  static Expected<HyperbolicMirror> Create(double a, double b,
                                           std::optional<double> rim_radius = std::nullopt);

  double a() const { return a_; }
  double b() const { return b_; }
  /// Half the focus distance, c = √(a² + b²) (Eq. 3.2) (m).
  double c() const { return c_; }
  /// Distance between the mirror's focus and the lens centre, d = 2c (Eq. 3.17) (m).
  double focus_distance() const { return 2.0 * c_; }
  /// The default rim radius a²/b, the semi-latus rectum (ERRATA 2) (m).
  double focal_plane_radius() const { return a_ * a_ / b_; }
  double rim_radius() const { return rim_radius_; }
  /// Z of the rim plane in the focus frame (0 for the default rim) (m).
  double rim_z() const { return rim_z_; }
  /// Z of the vertex in the focus frame, b − c < 0 (m).
  double vertex_z() const { return b_ - c_; }
  /// Elevation of the rim as seen from the focus (0 for the default rim) (rad).
  double rim_elevation() const;
  /// Image tangent of the rim, t = rim_radius / (rim_z + 2c).
  double rim_image_tangent() const;

  /// Surface height Z(ρ) of the sheet in the focus frame, for any ρ ≥ 0 (m).
  double SurfaceZ(double rho) const;
  /// Unit normal at a point of the sheet, pointing out of the mirror (toward the lens side).
  Eigen::Vector3d OutwardNormal(const Eigen::Vector3d& point_focus) const;

  /// Image tangent t = r/f of a scene direction of elevation α (Eq. 3.3 in the ERRATA 1
  /// convention): t = a² cos α / (2bc − (b² + c²) sin α). Domain α ∈ (−π/2, π/2).
  double ImageTangentFromElevation(double elevation) const;
  /// Inverse of ImageTangentFromElevation, for t ≥ 0 (closed form): α ∈ [−π/2, …).
  double ElevationFromImageTangent(double tangent) const;

  /// Where the ray from a scene point toward the focus meets the sheet, given the unit
  /// direction from the focus toward the scene point: M = s · a² / (b − c s_z) (focal-radius
  /// form of the conic). nullopt when the line misses the sheet (s_z ≥ b/c). Ignores the rim.
  std::optional<Eigen::Vector3d> PointOnFocusRay(const Eigen::Vector3d& unit_direction) const;
  /// Where a ray leaving the lens centre along the unit direction w first meets the sheet,
  /// M = L + w · a² / (c w_z − b); nullopt when it misses (w_z ≤ b/c). Ignores the rim.
  std::optional<Eigen::Vector3d> PointOnLensRay(const Eigen::Vector3d& unit_direction) const;

  /// First intersection (parameter s > s_min) of the line origin + s·direction with the sheet,
  /// by solving the quadric's quadratic directly (no focal property). Ignores the rim.
  std::optional<double> IntersectLine(const Eigen::Vector3d& origin,
                                      const Eigen::Vector3d& direction, double s_min) const;
  /// Whether the closed segment p0–p1 passes through the mirror's solid body (the convex region
  /// between the sheet and the rim plane). Used for occlusion by the back of a mirror.
  bool SegmentHitsBody(const Eigen::Vector3d& p0_focus, const Eigen::Vector3d& p1_focus) const;

 private:
  HyperbolicMirror(double a, double b, double rim_radius);
  double Implicit(const Eigen::Vector3d& p) const;  // > 0 inside the sheet's convex region

  double a_ = 0.0, b_ = 0.0, c_ = 0.0, rim_radius_ = 0.0, rim_z_ = 0.0;
};

}  // namespace omniguide::optics
