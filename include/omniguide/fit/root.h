// Bracketed scalar root finding (Brent's method), used where a closed form is not trusted or
// not available (e.g. the exact mirror reflection in optics).
#pragma once

#include <functional>
#include <optional>

namespace omniguide::fit {

struct RootOptions {
  double x_tolerance = 1e-15;  ///< absolute tolerance on x (added to 4·ε·|x|)
  int max_iterations = 200;
};

/// Finds x in [lo, hi] with f(x) = 0, given f(lo) and f(hi) of opposite signs (or zero).
/// Returns nullopt when the bracket does not hold or the iteration does not converge.
/// Cost: O(log) evaluations, superlinear near a simple root.
std::optional<double> FindRootBrent(const std::function<double(double)>& f, double lo, double hi,
                                    const RootOptions& options = {});

}  // namespace omniguide::fit
