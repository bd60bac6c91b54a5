// Internal geometry helper shared by the occlusion tests (mirror body, camera body, robot box).
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

namespace omniguide::optics {

/// Clips the parameter interval [lo, hi] of the line x(s) = origin + s·direction, along one
/// axis, to the slab min ≤ x ≤ max (Kay–Kajiya slab test). Returns false when the clipped
/// interval is empty. A direction of (nearly) zero keeps the interval iff origin is inside.
inline bool ClipToSlab(double origin, double direction, double min, double max, double& lo,
                       double& hi) {
  if (std::abs(direction) < 1e-300) return origin >= min && origin <= max;
  double s0 = (min - origin) / direction, s1 = (max - origin) / direction;
  if (s0 > s1) std::swap(s0, s1);
  lo = std::max(lo, s0);
  hi = std::min(hi, s1);
  return lo <= hi;
}

}  // namespace omniguide::optics
