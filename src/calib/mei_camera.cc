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

std::optional<Eigen::Vector2d> ProjectMei(const MeiIntrinsics& c, const Eigen::Vector3d& point) {
  const double norm = point.norm();
  if (!(norm > 0.0)) return std::nullopt;
  const Eigen::Vector3d on_sphere = point / norm;
  const double denominator = on_sphere.z() + c.xi;
  if (!(denominator > 0.0)) return std::nullopt;
  // The normalised plane, then radial and tangential distortion.
  const double x = on_sphere.x() / denominator, y = on_sphere.y() / denominator;
  const double r2 = x * x + y * y;
  const double radial = 1.0 + c.k1 * r2 + c.k2 * r2 * r2;
  const double xd = x * radial + 2.0 * c.p1 * x * y + c.p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + c.p1 * (r2 + 2.0 * y * y) + 2.0 * c.p2 * x * y;
  return Eigen::Vector2d(c.fx * xd + c.skew * yd + c.cx, c.fy * yd + c.cy);
}

}  // namespace omniguide::calib
