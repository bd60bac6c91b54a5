#include "omniguide/optics/hyperbolic_mirror.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "omniguide/core/units.h"
#include "optics/segment_clip.h"

namespace omniguide::optics {

Expected<HyperbolicMirror> HyperbolicMirror::Create(double a, double b,
                                                    std::optional<double> rim_radius) {
  if (!std::isfinite(a) || a <= 0.0) {
    return Error::InvalidInput("a must be a positive number of metres, got " + std::to_string(a));
  }
  if (!std::isfinite(b) || b <= 0.0) {
    return Error::InvalidInput("b must be a positive number of metres, got " + std::to_string(b));
  }
  const double focal_plane_radius = a * a / b;
  const double rim = rim_radius.value_or(focal_plane_radius);
  if (!std::isfinite(rim) || rim <= 0.0) {
    return Error::InvalidInput("rim_radius must be a positive number of metres, got " +
                               std::to_string(rim));
  }
  // A rim beyond the focal plane would let the back of the sheet face the scene; the design
  // condition (ERRATA 2) puts it exactly on the plane, so that is the upper bound.
  if (rim > focal_plane_radius * (1.0 + 1e-9)) {
    return Error::InvalidInput("rim_radius " + std::to_string(rim) +
                               " m exceeds a^2/b = " + std::to_string(focal_plane_radius) +
                               " m (the rim must not extend past the mirror's focal plane)");
  }
  return HyperbolicMirror(a, b, std::min(rim, focal_plane_radius));
}

HyperbolicMirror::HyperbolicMirror(double a, double b, double rim_radius)
    : a_(a), b_(b), c_(std::hypot(a, b)), rim_radius_(rim_radius) {
  rim_z_ = SurfaceZ(rim_radius_);
  if (rim_radius_ == focal_plane_radius()) rim_z_ = 0.0;  // exact, avoids a 1e-17 residue
}

double HyperbolicMirror::SurfaceZ(double rho) const {
  return -c_ + b_ * std::sqrt(1.0 + (rho * rho) / (a_ * a_));
}

double HyperbolicMirror::rim_elevation() const { return std::atan2(rim_z_, rim_radius_); }

double HyperbolicMirror::rim_image_tangent() const { return rim_radius_ / (rim_z_ + 2.0 * c_); }

double HyperbolicMirror::Implicit(const Eigen::Vector3d& p) const {
  const double zc = p.z() + c_;
  return zc * zc / (b_ * b_) - (p.x() * p.x() + p.y() * p.y()) / (a_ * a_) - 1.0;
}

Eigen::Vector3d HyperbolicMirror::OutwardNormal(const Eigen::Vector3d& point) const {
  // −∇F for F = (Z + c)²/b² − ρ²/a² − 1, which is positive inside the convex region.
  const Eigen::Vector3d n(point.x() / (a_ * a_), point.y() / (a_ * a_),
                          -(point.z() + c_) / (b_ * b_));
  return n.normalized();
}

double HyperbolicMirror::ImageTangentFromElevation(double elevation) const {
  const double k = b_ * b_ + c_ * c_;
  return a_ * a_ * std::cos(elevation) / (2.0 * b_ * c_ - k * std::sin(elevation));
}

double HyperbolicMirror::ElevationFromImageTangent(double t) const {
  // t (2bc − K sin α) = a² cos α  ⇔  a² cos α + tK sin α = 2bct  ⇔  R cos(α − φ) = 2bct,
  // with R = √(a⁴ + t²K²), φ = atan2(tK, a²); the mirror's branch is α = φ − acos(2bct/R).
  const double g = a_ * a_;
  const double k = b_ * b_ + c_ * c_;
  const double r = std::hypot(g, t * k);
  const double phi = std::atan2(t * k, g);
  return phi - std::acos(std::clamp(2.0 * b_ * c_ * t / r, -1.0, 1.0));
}

std::optional<Eigen::Vector3d> HyperbolicMirror::PointOnFocusRay(const Eigen::Vector3d& s) const {
  const double denominator = b_ - c_ * s.z();
  if (denominator <= 0.0) return std::nullopt;
  return s * (a_ * a_ / denominator);
}

std::optional<Eigen::Vector3d> HyperbolicMirror::PointOnLensRay(const Eigen::Vector3d& w) const {
  const double denominator = c_ * w.z() - b_;
  if (denominator <= 0.0) return std::nullopt;
  return Eigen::Vector3d(0.0, 0.0, -2.0 * c_) + w * (a_ * a_ / denominator);
}

std::optional<double> HyperbolicMirror::IntersectLine(const Eigen::Vector3d& o,
                                                      const Eigen::Vector3d& d,
                                                      double s_min) const {
  const double ia2 = 1.0 / (a_ * a_), ib2 = 1.0 / (b_ * b_);
  const double oz = o.z() + c_;
  const double qa = d.z() * d.z() * ib2 - (d.x() * d.x() + d.y() * d.y()) * ia2;
  const double qb = 2.0 * (oz * d.z() * ib2 - (o.x() * d.x() + o.y() * d.y()) * ia2);
  const double qc = oz * oz * ib2 - (o.x() * o.x() + o.y() * o.y()) * ia2 - 1.0;
  double roots[2];
  int count = 0;
  if (std::abs(qa) < 1e-300) {
    if (qb == 0.0) return std::nullopt;
    roots[count++] = -qc / qb;
  } else {
    const double discriminant = qb * qb - 4.0 * qa * qc;
    if (discriminant < 0.0) return std::nullopt;
    // Numerically stable pair of roots.
    const double q = -0.5 * (qb + std::copysign(std::sqrt(discriminant), qb));
    roots[count++] = q / qa;
    if (q != 0.0) roots[count++] = qc / q;
  }
  std::sort(roots, roots + count);
  for (int i = 0; i < count; ++i) {
    const double s = roots[i];
    if (s <= s_min) continue;
    if (o.z() + s * d.z() + c_ > 0.0) return s;  // upper sheet only
  }
  return std::nullopt;
}

bool HyperbolicMirror::SegmentHitsBody(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) const {
  // The body {vertex_z ≤ Z ≤ rim_z, F ≥ 0} is convex; clip the segment to the slab, then F
  // (a quadratic along the segment) is ≥ 0 somewhere iff its maximum on the interval is.
  const Eigen::Vector3d d = p1 - p0;
  double lo = 0.0, hi = 1.0;
  if (!ClipToSlab(p0.z(), d.z(), vertex_z(), rim_z_, lo, hi)) return false;
  const auto f = [&](double s) { return Implicit(p0 + s * d); };
  if (f(lo) >= 0.0 || f(hi) >= 0.0) return true;
  // F(s) = A s² + B s + C; interior extremum at s* = −B / (2A) when A < 0 (a maximum).
  const double ia2 = 1.0 / (a_ * a_), ib2 = 1.0 / (b_ * b_);
  const double qa = d.z() * d.z() * ib2 - (d.x() * d.x() + d.y() * d.y()) * ia2;
  const double qb = 2.0 * ((p0.z() + c_) * d.z() * ib2 - (p0.x() * d.x() + p0.y() * d.y()) * ia2);
  if (qa >= 0.0) return false;
  const double s_star = -qb / (2.0 * qa);
  return s_star > lo && s_star < hi && f(s_star) >= 0.0;
}

}  // namespace omniguide::optics
