#include "omniguide/optics/two_mirror_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "omniguide/core/units.h"
#include "omniguide/fit/root.h"
#include "optics/segment_clip.h"

namespace omniguide::optics {
namespace {

std::string Num(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

}  // namespace

std::string_view ToString(Visibility visibility) {
  switch (visibility) {
    case Visibility::kVisible:
      return "visible";
    case Visibility::kAboveFocalPlane:
      return "above the mirror's focal plane";
    case Visibility::kInsideMirror:
      return "inside the mirror";
    case Visibility::kHiddenBehindMirror2:
      return "imaged behind Mirror 2";
    case Visibility::kBlockedByCameraBody:
      return "blocked by the camera body";
  }
  return "unknown";
}

bool MirrorAlignment::IsNominal() const {
  return lateral_offset.isZero(0.0) && axial_offset == 0.0 && tilt == 0.0;
}

Eigen::Vector2d MirrorAlignment::TiltVector() const {
  // The axis +Z tipped toward azimuth φ, (sin τ sin φ, sin τ cos φ, cos τ), is +Z turned by τ
  // about ẑ × (sin φ, cos φ, 0) = (−cos φ, sin φ, 0).
  return tilt * Eigen::Vector2d(-std::cos(tilt_azimuth), std::sin(tilt_azimuth));
}

bool AsBuilt::IsNominal() const {
  return principal_point_offset.isZero(0.0) && focal_length_error == 0.0 && mirror1.IsNominal() &&
         mirror2.IsNominal();
}

namespace {

// Bounds on what counts as a misalignment of a design rather than another camera: past them
// the design's mirror roles (which mirror is seen where) are no longer guaranteed.
constexpr double kMaxFocalLengthError = 0.2;    // relative
constexpr double kMaxLateralShareOfRim = 0.25;  // lateral offset / rim radius
constexpr double kMaxAxialShareOfC = 0.25;      // axial offset / c
constexpr double kMaxTiltRad = 5.0 * kPi / 180.0;

Status CheckAlignment(const MirrorAlignment& alignment, const HyperbolicMirror& mirror,
                      const std::string& key) {
  if (!alignment.lateral_offset.allFinite() || !std::isfinite(alignment.axial_offset) ||
      !std::isfinite(alignment.tilt) || !std::isfinite(alignment.tilt_azimuth)) {
    return Error::InvalidInput(key + ": offsets and tilt must be finite numbers");
  }
  if (alignment.lateral_offset.norm() > kMaxLateralShareOfRim * mirror.rim_radius()) {
    return Error::InvalidInput(key + ".lateral_offset " + Num(alignment.lateral_offset.norm()) +
                               " m is more than a quarter of the mirror's rim radius (" +
                               Num(mirror.rim_radius()) + " m): not a misalignment of this design");
  }
  if (std::abs(alignment.axial_offset) > kMaxAxialShareOfC * mirror.c()) {
    return Error::InvalidInput(key + ".axial_offset " + Num(alignment.axial_offset) +
                               " m is more than a quarter of the mirror's c (" + Num(mirror.c()) +
                               " m): not a misalignment of this design");
  }
  if (alignment.tilt < 0.0 || alignment.tilt > kMaxTiltRad) {
    return Error::InvalidInput(key + ".tilt_deg must be in [0, 5], got " +
                               Num(alignment.tilt * 180.0 / kPi));
  }
  return Status();
}

Pose3 MirrorPose(const Eigen::Vector3d& design_focus, const MirrorAlignment& alignment) {
  Pose3 T_cam_mirror = Pose3::Identity();
  const Eigen::Vector2d tilt = alignment.TiltVector();
  const Eigen::Vector3d rotation(tilt.x(), tilt.y(), 0.0);
  if (rotation.norm() > 0.0) {
    T_cam_mirror.linear() = Eigen::AngleAxisd(rotation.norm(), rotation.normalized()).matrix();
  }
  T_cam_mirror.translation() =
      design_focus + Eigen::Vector3d(alignment.lateral_offset.x(), alignment.lateral_offset.y(),
                                     alignment.axial_offset);
  return T_cam_mirror;
}

}  // namespace

Eigen::Vector3d UnifiedModel::ToMeiFrame(const Eigen::Vector3d& p_ccs) const {
  const Eigen::Vector3d p = p_ccs - focus;
  return {p.x(), p.y(), -p.z()};
}

Expected<TwoMirrorCamera> TwoMirrorCamera::Create(const TwoMirrorCameraConfig& config) {
  constexpr int kMinImageSide = 16, kMaxImageSide = 100000;
  if (config.width < kMinImageSide || config.width > kMaxImageSide) {
    return Error::InvalidInput("image.width must be in [16, 100000] px, got " +
                               std::to_string(config.width));
  }
  if (config.height < kMinImageSide || config.height > kMaxImageSide) {
    return Error::InvalidInput("image.height must be in [16, 100000] px, got " +
                               std::to_string(config.height));
  }
  if (!std::isfinite(config.focal_length_px) || config.focal_length_px <= 0.0) {
    return Error::InvalidInput("focal_length_px must be a positive number of pixels, got " +
                               Num(config.focal_length_px));
  }
  const Eigen::Vector2d& pp = config.principal_point;
  if (!pp.allFinite() || pp.x() < 0.0 || pp.y() < 0.0 || pp.x() > config.width - 1.0 ||
      pp.y() > config.height - 1.0) {
    return Error::InvalidInput("principal_point (" + Num(pp.x()) + ", " + Num(pp.y()) +
                               ") lies outside the " + std::to_string(config.width) + "x" +
                               std::to_string(config.height) + " image");
  }
  Expected<HyperbolicMirror> mirror1 =
      HyperbolicMirror::Create(config.mirror1.a, config.mirror1.b, config.mirror1.rim_radius);
  if (!mirror1) return Error::InvalidInput("mirror1: " + mirror1.error().message);
  Expected<HyperbolicMirror> mirror2 =
      HyperbolicMirror::Create(config.mirror2.a, config.mirror2.b, config.mirror2.rim_radius);
  if (!mirror2) return Error::InvalidInput("mirror2: " + mirror2.error().message);
  if (mirror2->c() >= mirror1->c()) {
    return Error::InvalidInput(
        "mirror2 must be the mirror nearer the lens: its c = " + Num(mirror2->c()) +
        " m must be smaller than mirror1's c = " + Num(mirror1->c()) + " m");
  }
  const double baseline = mirror1->focus_distance() - mirror2->focus_distance();
  const double mirror2_top = -baseline + mirror2->rim_z();
  if (mirror2_top >= mirror1->vertex_z()) {
    return Error::InvalidInput("mirror2 (rim plane at Z = " + Num(mirror2_top) +
                               " m) would intersect mirror1 (vertex at Z = " +
                               Num(mirror1->vertex_z()) + " m); increase the baseline");
  }
  const double f = config.focal_length_px;
  if (mirror2->rim_image_tangent() >= mirror1->rim_image_tangent()) {
    return Error::InvalidInput(
        "mirror2 images outside mirror1: its rim images at r = " +
        Num(f * mirror2->rim_image_tangent()) + " px, mirror1's rim at r = " +
        Num(f * mirror1->rim_image_tangent()) + " px, so mirror1 would be hidden entirely");
  }
  if (!std::isfinite(config.body.radius) || config.body.radius < 0.0 ||
      !std::isfinite(config.body.length) || config.body.length < 0.0) {
    return Error::InvalidInput("camera_body radius and length must be non-negative metres");
  }
  std::string mount_error;
  if (!config.mount.IsValid(&mount_error)) return Error::InvalidInput("mount: " + mount_error);
  const AsBuilt& built = config.as_built;
  if (!built.principal_point_offset.allFinite() || !std::isfinite(built.focal_length_error)) {
    return Error::InvalidInput(
        "as_built: principal_point_offset_px and focal_length_error "
        "must be finite numbers");
  }
  const Eigen::Vector2d built_pp = pp + built.principal_point_offset;
  if (built_pp.x() < 0.0 || built_pp.y() < 0.0 || built_pp.x() > config.width - 1.0 ||
      built_pp.y() > config.height - 1.0) {
    return Error::InvalidInput("as_built.principal_point_offset_px moves the principal point to (" +
                               Num(built_pp.x()) + ", " + Num(built_pp.y()) +
                               "), outside the image");
  }
  if (std::abs(built.focal_length_error) > kMaxFocalLengthError) {
    return Error::InvalidInput("as_built.focal_length_error must be in [-0.2, 0.2], got " +
                               Num(built.focal_length_error));
  }
  if (Status status = CheckAlignment(built.mirror1, *mirror1, "as_built.mirror1"); !status) {
    return status.error();
  }
  if (Status status = CheckAlignment(built.mirror2, *mirror2, "as_built.mirror2"); !status) {
    return status.error();
  }
  if (mirror2_top + built.mirror2.axial_offset +
          mirror2->rim_radius() * std::sin(built.mirror2.tilt) >=
      mirror1->vertex_z() + built.mirror1.axial_offset) {
    return Error::InvalidInput("as_built: the axial offsets make mirror2 touch mirror1");
  }
  return TwoMirrorCamera(config, *mirror1, *mirror2);
}

TwoMirrorCamera::TwoMirrorCamera(const TwoMirrorCameraConfig& config, HyperbolicMirror mirror1,
                                 HyperbolicMirror mirror2)
    : config_(config),
      mirror1_(mirror1),
      mirror2_(mirror2),
      baseline_(mirror1.focus_distance() - mirror2.focus_distance()),
      nominal_(config.as_built.IsNominal()),
      focal_length_px_(config.focal_length_px * (1.0 + config.as_built.focal_length_error)),
      principal_point_(config.principal_point + config.as_built.principal_point_offset) {
  if (nominal_) {
    // Exactly the design's numbers, so the aligned camera's arithmetic is unchanged.
    focal_length_px_ = config.focal_length_px;
    principal_point_ = config.principal_point;
  }
  T_cam_mirror1_ = MirrorPose(Eigen::Vector3d::Zero(), config.as_built.mirror1);
  T_cam_mirror2_ = MirrorPose(Eigen::Vector3d(0.0, 0.0, -baseline_), config.as_built.mirror2);
}

TwoMirrorCamera TwoMirrorCamera::Nominal() const {
  TwoMirrorCameraConfig design = config_;
  design.as_built = AsBuilt();
  return TwoMirrorCamera(design, mirror1_, mirror2_);
}

Eigen::Vector3d TwoMirrorCamera::focus(MirrorId id) const {
  if (!nominal_) return T_cam_mirror(id).translation();
  return id == MirrorId::kMirror1 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(0.0, 0.0, -baseline_);
}

double TwoMirrorCamera::rim_image_radius_px(MirrorId id) const {
  return focal_length_px_ * mirror(id).rim_image_tangent();
}

std::pair<double, double> TwoMirrorCamera::visible_elevation_range(MirrorId id) const {
  if (id == MirrorId::kMirror2) return {-kPi / 2.0, mirror2_.rim_elevation()};
  return {mirror1_.ElevationFromImageTangent(mirror2_.rim_image_tangent()),
          mirror1_.rim_elevation()};
}

bool TwoMirrorCamera::SegmentHitsCameraBody(const Eigen::Vector3d& p0,
                                            const Eigen::Vector3d& p1) const {
  const double radius = config_.body.radius;
  if (radius <= 0.0 || config_.body.length <= 0.0) return false;
  const double z_max = lens_centre().z(), z_min = z_max - config_.body.length;
  const Eigen::Vector3d d = p1 - p0;
  double lo = 0.0, hi = 1.0;
  if (!ClipToSlab(p0.z(), d.z(), z_min, z_max, lo, hi)) return false;
  // ρ²(s) = |xy(p0) + s·xy(d)|² is convex; its minimum on [lo, hi].
  const Eigen::Vector2d o = p0.head<2>(), e = d.head<2>();
  const double ee = e.squaredNorm();
  const double s_star = ee > 0.0 ? std::clamp(-o.dot(e) / ee, lo, hi) : lo;
  return (o + s_star * e).squaredNorm() <= radius * radius;
}

Visibility TwoMirrorCamera::CheckVisibility(const Eigen::Vector3d& p_ccs, MirrorId id) const {
  const HyperbolicMirror& m = mirror(id);
  // The focus frame: axes shared with the CCS when aligned; as built, the mirror's own.
  const Eigen::Vector3d p = nominal_ ? Eigen::Vector3d(p_ccs - focus(id))
                                     : Eigen::Vector3d(T_cam_mirror(id).inverse() * p_ccs);
  const double distance = p.norm();
  if (!(distance > 0.0)) return Visibility::kInsideMirror;
  // Elevation above the rim's (α > α_rim) ⇔ cross((ρ_rim, z_rim), (ρ, z)) > 0; no atan2.
  const double rho = p.head<2>().norm();
  const double above = m.rim_radius() * p.z() - m.rim_z() * rho;
  if (above > 1e-12 * distance * m.rim_radius()) return Visibility::kAboveFocalPlane;
  const std::optional<Eigen::Vector3d> reflection = m.PointOnFocusRay(p / distance);
  if (!reflection) return Visibility::kAboveFocalPlane;
  if (distance <= reflection->norm()) return Visibility::kInsideMirror;
  // As built this is the design's reflection point in the moved mirror: near enough for the
  // occlusion tests, and Project confirms the mirror at the exact pixel.
  const Eigen::Vector3d reflection_ccs = nominal_ ? Eigen::Vector3d(*reflection + focus(id))
                                                  : Eigen::Vector3d(T_cam_mirror(id) * *reflection);
  if (id == MirrorId::kMirror1) {
    const double tangent =
        reflection_ccs.head<2>().norm() / (reflection_ccs.z() + mirror1_.focus_distance());
    // Mirror 2 hides the reflection from the lens. (A scene ray that would pass through
    // Mirror 2's body on its way in is steep enough to land in this disc too; pinned by a test.)
    if (tangent <= mirror2_.rim_image_tangent()) return Visibility::kHiddenBehindMirror2;
  }
  if (SegmentHitsCameraBody(p_ccs, reflection_ccs)) return Visibility::kBlockedByCameraBody;
  return Visibility::kVisible;
}

Eigen::Vector2d TwoMirrorCamera::ProjectClosedForm(const Eigen::Vector3d& p_ccs,
                                                   MirrorId id) const {
  if (!nominal_) {
    return ProjectExactAsBuilt(p_ccs, id).value_or(
        Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
  }
  // Eq. 3.3, ERRATA 1 convention, with p relative to the mirror's focus:
  //   u − cx = f a² p_x / (2bc‖p‖ − (b² + c²) p_z).
  const HyperbolicMirror& m = mirror(id);
  const Eigen::Vector3d p = p_ccs - focus(id);
  const double scale = config_.focal_length_px * m.a() * m.a() /
                       (2.0 * m.b() * m.c() * p.norm() - (m.b() * m.b() + m.c() * m.c()) * p.z());
  return config_.principal_point + scale * p.head<2>();
}

std::optional<Eigen::Vector2d> TwoMirrorCamera::ProjectExact(const Eigen::Vector3d& p_ccs,
                                                             MirrorId id) const {
  if (!nominal_) return ProjectExactAsBuilt(p_ccs, id);
  const HyperbolicMirror& m = mirror(id);
  const Eigen::Vector3d p = p_ccs - focus(id);
  const double rho = p.head<2>().norm();
  if (rho <= 0.0) return config_.principal_point;  // on the axis: the image centre
  const Eigen::Vector2d e = p.head<2>() / rho;     // the meridional direction
  const Eigen::Vector3d lens(0.0, 0.0, -m.focus_distance());
  // Signed 2-D cross product, in the meridional plane, between the ray reflected at M and the
  // direction from M to P, as a function of the lens ray's image tangent t. Zero at the image.
  const auto residual = [&](double t) {
    const Eigen::Vector3d w = Eigen::Vector3d(t * e.x(), t * e.y(), 1.0).normalized();
    const std::optional<double> s = m.IntersectLine(lens, w, 0.0);
    if (!s) return std::numeric_limits<double>::quiet_NaN();
    const Eigen::Vector3d hit = lens + *s * w;
    const Eigen::Vector3d n = m.OutwardNormal(hit);
    const Eigen::Vector3d reflected = w - 2.0 * w.dot(n) * n;
    const Eigen::Vector3d to_point = p - hit;
    const double r_rho = reflected.head<2>().dot(e), r_z = reflected.z();
    const double q_rho = to_point.head<2>().dot(e), q_z = to_point.z();
    return r_rho * q_z - r_z * q_rho;
  };
  const double t_max = m.rim_image_tangent();
  const std::optional<double> t = fit::FindRootBrent(residual, 1e-12 * t_max, t_max);
  if (!t) return std::nullopt;
  return config_.principal_point + config_.focal_length_px * *t * e;
}

std::optional<Eigen::Vector2d> TwoMirrorCamera::Project(const Eigen::Vector3d& p_ccs, MirrorId id,
                                                        ProjectionMethod method) const {
  if (CheckVisibility(p_ccs, id) != Visibility::kVisible) return std::nullopt;
  if (!nominal_) {
    const std::optional<Eigen::Vector2d> pixel = ProjectExactAsBuilt(p_ccs, id);
    if (!pixel || MirrorAtPixel(*pixel) != id) return std::nullopt;
    return pixel;
  }
  if (method == ProjectionMethod::kExactReflection) return ProjectExact(p_ccs, id);
  return ProjectClosedForm(p_ccs, id);
}

std::optional<Eigen::Vector3d> TwoMirrorCamera::TraceLensRay(const Eigen::Vector2d& pixel,
                                                             MirrorId id,
                                                             Eigen::Vector3d* reflected) const {
  if (!pixel.allFinite()) return std::nullopt;
  const HyperbolicMirror& m = mirror(id);
  const Pose3& T = T_cam_mirror(id);
  const Eigen::Vector2d offset = (pixel - principal_point_) / focal_length_px_;
  const Eigen::Vector3d w = Eigen::Vector3d(offset.x(), offset.y(), 1.0).normalized();
  const Eigen::Vector3d lens_m = T.inverse() * lens_centre();
  const Eigen::Vector3d w_m = T.linear().transpose() * w;
  const std::optional<double> s = m.IntersectLine(lens_m, w_m, 0.0);
  if (!s) return std::nullopt;
  const Eigen::Vector3d hit = lens_m + *s * w_m;
  if (hit.z() > m.rim_z() + 1e-12) return std::nullopt;  // beyond the rim
  if (reflected) {
    const Eigen::Vector3d n = m.OutwardNormal(hit);
    *reflected = T.linear() * (w_m - 2.0 * w_m.dot(n) * n);
  }
  return T * hit;
}

std::optional<Eigen::Vector2d> TwoMirrorCamera::ProjectExactAsBuilt(const Eigen::Vector3d& p_ccs,
                                                                    MirrorId id) const {
  const HyperbolicMirror& m = mirror(id);
  const Pose3& T = T_cam_mirror(id);
  const Eigen::Vector3d p = T.inverse() * p_ccs, lens = T.inverse() * lens_centre();
  if (!p.allFinite() || !(p.norm() > 0.0)) return std::nullopt;
  // Start from the design's reflection point of P (exact when aligned).
  const std::optional<Eigen::Vector3d> start = m.PointOnFocusRay(p.normalized());
  if (!start) return std::nullopt;
  const double a2 = m.a() * m.a();
  const auto surface = [&](const Eigen::Vector2d& xy) {
    return Eigen::Vector3d(xy.x(), xy.y(), m.SurfaceZ(xy.norm()));
  };
  // Gradient of the light path |M − lens| + |M − P| over M = (x, y, Z(ρ)) on the sheet: zero
  // where the law of reflection holds (Fermat).
  const auto gradient = [&](const Eigen::Vector2d& xy) {
    const Eigen::Vector3d point = surface(xy);
    const Eigen::Vector3d pull = (point - lens).normalized() + (point - p).normalized();
    const double slope = m.b() / (a2 * std::sqrt(1.0 + xy.squaredNorm() / a2));  // dZ/dρ ÷ ρ
    return Eigen::Vector2d(pull.x() + pull.z() * slope * xy.x(),
                           pull.y() + pull.z() * slope * xy.y());
  };
  Eigen::Vector2d xy = start->head<2>();
  const double step = 1e-7 * m.a();
  constexpr int kMaxIterations = 30;
  bool converged = false;
  for (int iteration = 0; iteration < kMaxIterations && !converged; ++iteration) {
    const Eigen::Vector2d g = gradient(xy);
    Eigen::Matrix2d hessian;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d delta = Eigen::Vector2d::Zero();
      delta(k) = step;
      hessian.col(k) = (gradient(xy + delta) - gradient(xy - delta)) / (2.0 * step);
    }
    const Eigen::Vector2d update = hessian.partialPivLu().solve(-g);
    if (!update.allFinite()) return std::nullopt;
    xy += update;
    converged = update.norm() < 1e-14 * m.a() + 1e-16;
  }
  const Eigen::Vector3d hit = surface(xy);
  if (!hit.allFinite() || hit.z() > m.rim_z() + 1e-12) return std::nullopt;
  // The stationary path must be a reflection toward P, not through the mirror.
  const Eigen::Vector3d w = (hit - lens).normalized(), n = m.OutwardNormal(hit);
  const Eigen::Vector3d reflected = w - 2.0 * w.dot(n) * n;
  if (!(reflected.dot((p - hit).normalized()) > 1.0 - 1e-9)) return std::nullopt;
  const Eigen::Vector3d hit_ccs = T * hit;
  const double depth = hit_ccs.z() - lens_centre().z();
  if (!(depth > 0.0)) return std::nullopt;
  return principal_point_ + focal_length_px_ * hit_ccs.head<2>() / depth;
}

std::optional<MirrorId> TwoMirrorCamera::MirrorAtPixel(const Eigen::Vector2d& pixel) const {
  if (!nominal_) {
    if (TraceLensRay(pixel, MirrorId::kMirror2, nullptr)) return MirrorId::kMirror2;
    if (TraceLensRay(pixel, MirrorId::kMirror1, nullptr)) return MirrorId::kMirror1;
    return std::nullopt;
  }
  const double t = (pixel - principal_point_).norm() / focal_length_px_;
  if (t <= mirror2_.rim_image_tangent()) return MirrorId::kMirror2;
  if (t <= mirror1_.rim_image_tangent()) return MirrorId::kMirror1;
  return std::nullopt;
}

std::optional<Eigen::Vector3d> TwoMirrorCamera::ReflectionPoint(const Eigen::Vector2d& pixel,
                                                                MirrorId id) const {
  if (!pixel.allFinite()) return std::nullopt;
  const HyperbolicMirror& m = mirror(id);
  const Eigen::Vector2d offset = (pixel - principal_point_) / focal_length_px_;
  const double t = offset.norm();
  if (t > m.rim_image_tangent()) return std::nullopt;
  if (id == MirrorId::kMirror1 && t <= mirror2_.rim_image_tangent()) return std::nullopt;
  return m.PointOnLensRay(Eigen::Vector3d(offset.x(), offset.y(), 1.0).normalized());
}

std::optional<Eigen::Vector3d> TwoMirrorCamera::SceneDirection(const Eigen::Vector2d& pixel,
                                                               MirrorId id) const {
  const std::optional<Eigen::Vector3d> hit = ReflectionPoint(pixel, id);
  if (!hit) return std::nullopt;
  return hit->normalized();  // the focal property: P lies on F→M beyond M
}

std::optional<MirrorRay> TwoMirrorCamera::BackProject(const Eigen::Vector2d& pixel,
                                                      MirrorId id) const {
  if (!nominal_) {
    Eigen::Vector3d reflected;
    const std::optional<Eigen::Vector3d> hit = TraceLensRay(pixel, id, &reflected);
    if (!hit) return std::nullopt;
    // Mirror 2 stands in front of Mirror 1's centre.
    if (id == MirrorId::kMirror1 && TraceLensRay(pixel, MirrorId::kMirror2, nullptr)) {
      return std::nullopt;
    }
    MirrorRay ray;
    ray.mirror = id;
    ray.origin = *hit;  // no common viewpoint as built
    ray.reflection_point = *hit;
    ray.direction = reflected;
    ray.elevation = std::atan2(reflected.z(), reflected.head<2>().norm());
    ray.azimuth = std::atan2(reflected.x(), reflected.y());
    return ray;
  }
  const std::optional<Eigen::Vector3d> hit = ReflectionPoint(pixel, id);
  if (!hit) return std::nullopt;
  MirrorRay ray;
  ray.mirror = id;
  ray.origin = focus(id);
  ray.reflection_point = *hit + ray.origin;
  ray.direction = hit->normalized();  // the focal property: P lies on F→M beyond M
  ray.elevation = std::atan2(hit->z(), hit->head<2>().norm());
  ray.azimuth = std::atan2(hit->x(), hit->y());
  return ray;
}

std::optional<Eigen::Vector3d> TwoMirrorCamera::TriangulatePoint(
    const Eigen::Vector2d& pixel1, const Eigen::Vector2d& pixel2) const {
  if (!nominal_) {
    const std::optional<MirrorRay> ray1 = BackProject(pixel1, MirrorId::kMirror1);
    const std::optional<MirrorRay> ray2 = BackProject(pixel2, MirrorId::kMirror2);
    if (!ray1 || !ray2) return std::nullopt;
    // Closest approach of o₁ + s d₁ and o₂ + t d₂ (unit d): the midpoint of the shortest segment.
    const Eigen::Vector3d w0 = ray1->origin - ray2->origin;
    const double b = ray1->direction.dot(ray2->direction);
    const double d = ray1->direction.dot(w0), e = ray2->direction.dot(w0);
    const double denominator = 1.0 - b * b;
    if (!(denominator > 1e-15)) return std::nullopt;  // parallel rays: no depth
    const double s = (b * e - d) / denominator, t = (e - b * d) / denominator;
    if (!(s > 0.0) || !(t > 0.0)) return std::nullopt;
    return 0.5 * (ray1->origin + s * ray1->direction + ray2->origin + t * ray2->direction);
  }
  const std::optional<Eigen::Vector3d> s1 = SceneDirection(pixel1, MirrorId::kMirror1);
  const std::optional<Eigen::Vector3d> s2 = SceneDirection(pixel2, MirrorId::kMirror2);
  if (!s1 || !s2) return std::nullopt;
  // Elevations as (cos α, sin α) = (ρ, z) of the unit directions: no trigonometric calls.
  const double cos1 = s1->head<2>().norm(), sin1 = s1->z();
  const double cos2 = s2->head<2>().norm(), sin2 = s2->z();
  // Law of sines in O₁O₂P (Eq. 3.12–3.13 with the signs of this CCS): O₂ is nearer the lens,
  // the angle at O₂ is 90° − α₂ and at P it is α₂ − α₁, so d = h cos α₂ / sin(α₂ − α₁).
  const double sin_disparity = sin2 * cos1 - cos2 * sin1;
  if (!(sin_disparity > 0.0) || !(cos1 > 0.0) || !(cos2 > 0.0)) return std::nullopt;
  const double range = baseline_ * cos2 / sin_disparity;
  // Circular mean of the two azimuths: the sum of the horizontal unit vectors (sin θ, cos θ).
  const Eigen::Vector2d azimuth = (s1->head<2>() / cos1 + s2->head<2>() / cos2).normalized();
  const double horizontal = range * cos1;  // Eq. 3.15
  return Eigen::Vector3d(horizontal * azimuth.x(), horizontal * azimuth.y(), range * sin1);
}

std::optional<StereoPoint> TwoMirrorCamera::Triangulate(const Eigen::Vector2d& pixel1,
                                                        const Eigen::Vector2d& pixel2,
                                                        double pixel_sigma) const {
  const std::optional<Eigen::Vector3d> point = TriangulatePoint(pixel1, pixel2);
  if (!point) return std::nullopt;
  StereoPoint result;
  result.point = *point;
  result.range = point->norm();
  if (!(pixel_sigma > 0.0)) return result;

  // First-order propagation: Σ = σ² J Jᵀ, J = ∂P/∂(u₁, v₁, u₂, v₂) by central differences
  // (one-sided at a mirror's edge). Step 1e-3 px: truncation error ~1e-6 relative.
  constexpr double kStep = 1e-3;
  Eigen::Matrix<double, 3, 4> jacobian;
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector4d delta = Eigen::Vector4d::Zero();
    delta(k) = kStep;
    const auto evaluate = [&](double sign) {
      return TriangulatePoint(pixel1 + sign * delta.head<2>(), pixel2 + sign * delta.tail<2>());
    };
    const std::optional<Eigen::Vector3d> plus = evaluate(1.0), minus = evaluate(-1.0);
    if (plus && minus) {
      jacobian.col(k) = (*plus - *minus) / (2.0 * kStep);
    } else if (plus) {
      jacobian.col(k) = (*plus - *point) / kStep;
    } else if (minus) {
      jacobian.col(k) = (*point - *minus) / kStep;
    } else {
      jacobian.col(k).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  result.covariance = pixel_sigma * pixel_sigma * jacobian * jacobian.transpose();
  result.sigma = std::sqrt(result.covariance.trace());
  const Eigen::Vector3d along = point->normalized();
  result.range_sigma = std::sqrt(along.dot(result.covariance * along));
  return result;
}

UnifiedModel TwoMirrorCamera::Unified(MirrorId id) const {
  const HyperbolicMirror& m = mirror(id);
  const double k = m.b() * m.b() + m.c() * m.c();
  UnifiedModel model;
  model.xi = 2.0 * m.b() * m.c() / k;
  model.gamma = config_.focal_length_px * m.a() * m.a() / k;
  model.principal_point = config_.principal_point;
  model.focus =
      id == MirrorId::kMirror1 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(0.0, 0.0, -baseline_);
  return model;
}

}  // namespace omniguide::optics
