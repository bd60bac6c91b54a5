#include "omniguide/fit/root.h"

#include <cmath>
#include <limits>
#include <utility>

namespace omniguide::fit {

// Brent (1973), "Algorithms for Minimization without Derivatives", ch. 4: inverse quadratic
// interpolation and secant steps, falling back to bisection when they do not make progress.
std::optional<double> FindRootBrent(const std::function<double(double)>& f, double lo, double hi,
                                    const RootOptions& options) {
  double a = lo, b = hi;
  double fa = f(a), fb = f(b);
  if (!std::isfinite(fa) || !std::isfinite(fb)) return std::nullopt;
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  if ((fa > 0.0) == (fb > 0.0)) return std::nullopt;
  double c = a, fc = fa, d = b - a, e = d;
  constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if ((fb > 0.0) == (fc > 0.0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tolerance = 2.0 * kEpsilon * std::abs(b) + 0.5 * options.x_tolerance;
    const double midpoint = 0.5 * (c - b);
    if (std::abs(midpoint) <= tolerance || fb == 0.0) return b;
    if (std::abs(e) >= tolerance && std::abs(fa) > std::abs(fb)) {
      const double s = fb / fa;
      double p, q;
      if (a == c) {  // secant
        p = 2.0 * midpoint * s;
        q = 1.0 - s;
      } else {  // inverse quadratic interpolation
        const double qa = fa / fc, r = fb / fc;
        p = s * (2.0 * midpoint * qa * (qa - r) - (b - a) * (r - 1.0));
        q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * midpoint * q - std::abs(tolerance * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = midpoint;
        e = d;
      }
    } else {
      d = midpoint;
      e = d;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tolerance ? d : (midpoint > 0.0 ? tolerance : -tolerance);
    fb = f(b);
    if (!std::isfinite(fb)) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace omniguide::fit
