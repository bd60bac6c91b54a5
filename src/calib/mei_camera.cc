#include "omniguide/calib/mei_camera.h"

#include <cmath>

namespace omniguide::calib {

bool MeiIntrinsics::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(std::isfinite(xi) && xi >= 0.0)) return fail("mei: xi must be finite and >= 0");
  if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0.0 && fy > 0.0)) {
    return fail("mei: fx and fy must be finite and > 0");
  }
  if (!(std::isfinite(skew) && std::isfinite(cx) && std::isfinite(cy))) {
    return fail("mei: skew, cx and cy must be finite");
  }
  if (!(std::isfinite(k1) && std::isfinite(k2) && std::isfinite(p1) && std::isfinite(p2))) {
    return fail("mei: distortion k1, k2, p1, p2 must be finite");
  }
  return true;
}

namespace {

// The radial-tangential distortion of a normalised-plane point, and its Jacobian.
Eigen::Vector2d Distort(const MeiIntrinsics& c, const Eigen::Vector2d& m, Eigen::Matrix2d* J) {
  const double x = m.x(), y = m.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + c.k1 * r2 + c.k2 * r2 * r2;
  if (J) {
    const double dradial = c.k1 + 2.0 * c.k2 * r2;  // d radial / d r2
    (*J)(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * c.p1 * y + 6.0 * c.p2 * x;
    (*J)(0, 1) = 2.0 * x * y * dradial + 2.0 * c.p1 * x + 2.0 * c.p2 * y;
    (*J)(1, 0) = 2.0 * x * y * dradial + 2.0 * c.p1 * x + 2.0 * c.p2 * y;
    (*J)(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * c.p1 * y + 2.0 * c.p2 * x;
  }
  return {x * radial + 2.0 * c.p1 * x * y + c.p2 * (r2 + 2.0 * x * x),
          y * radial + c.p1 * (r2 + 2.0 * y * y) + 2.0 * c.p2 * x * y};
}

}  // namespace

void ToArray(const MeiIntrinsics& c, double* a) {
  a[kXi] = c.xi;
  a[kFx] = c.fx;
  a[kFy] = c.fy;
  a[kSkew] = c.skew;
  a[kCx] = c.cx;
  a[kCy] = c.cy;
  a[kK1] = c.k1;
  a[kK2] = c.k2;
  a[kP1] = c.p1;
  a[kP2] = c.p2;
}

MeiIntrinsics FromArray(const double* a) {
  MeiIntrinsics c;
  c.xi = a[kXi];
  c.fx = a[kFx];
  c.fy = a[kFy];
  c.skew = a[kSkew];
  c.cx = a[kCx];
  c.cy = a[kCy];
  c.k1 = a[kK1];
  c.k2 = a[kK2];
  c.p1 = a[kP1];
  c.p2 = a[kP2];
  return c;
}

std::optional<Eigen::Vector2d> ProjectMei(const MeiIntrinsics& c, const Eigen::Vector3d& point) {
  double intrinsics[kMeiParameterCount];
  ToArray(c, intrinsics);
  Eigen::Vector2d pixel;
  if (!ProjectMeiGeneric(intrinsics, point.data(), pixel.data())) return std::nullopt;
  return pixel;
}

std::optional<Eigen::Vector3d> UnprojectMei(const MeiIntrinsics& c, const Eigen::Vector2d& pixel,
                                            int max_iterations, double tolerance) {
  // K⁻¹.
  const double yd = (pixel.y() - c.cy) / c.fy;
  const Eigen::Vector2d distorted((pixel.x() - c.cx - c.skew * yd) / c.fx, yd);
  // Undistort by Newton from the distorted point itself (the distortion is a small change).
  Eigen::Vector2d m = distorted;
  bool converged = false;
  for (int i = 0; i < max_iterations; ++i) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d residual = Distort(c, m, &J) - distorted;
    if (residual.norm() <= tolerance) {
      converged = true;
      break;
    }
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-12)) return std::nullopt;  // a fold of the distortion
    m -= J.inverse() * residual;
    if (!m.allFinite()) return std::nullopt;
  }
  Eigen::Matrix2d J;
  if (!converged && (Distort(c, m, &J) - distorted).norm() > tolerance) return std::nullopt;
  // On the folded side of a strong distortion (its Jacobian reversed) the root is not the ray
  // the pixel came from.
  Distort(c, m, &J);
  if (!(J.determinant() > 0.0)) return std::nullopt;
  // Lift onto the unit sphere: Xs = λ (x, y, 1) − (0, 0, ξ) with ‖Xs‖ = 1.
  const double r2 = m.squaredNorm();
  const double discriminant = 1.0 + (1.0 - c.xi * c.xi) * r2;
  if (discriminant < 0.0) return std::nullopt;
  const double lambda = (c.xi + std::sqrt(discriminant)) / (1.0 + r2);
  return Eigen::Vector3d(lambda * m.x(), lambda * m.y(), lambda - c.xi);
}

}  // namespace omniguide::calib
