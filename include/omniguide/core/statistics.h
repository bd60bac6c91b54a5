// Order statistics the library, its verbs and its tests share.
#pragma once

#include <limits>
#include <vector>

namespace omniguide {

/// Which sample a percentile is, of n sorted samples x₁ ≤ … ≤ xₙ.
enum class PercentileRule {
  /// x_k with k = ⌈q·n⌉ (at least 1): the smallest sample with at least q of them at or
  /// below it. The summaries' p50 / p95 figures.
  kNearestRank,
  /// x_k with k = ⌊q·(n − 1)⌋ + 1: the sample below the interpolated position, never above
  /// it. Robust extents of a point cluster (its near and far faces, its underside).
  kLowerIndex,
};

/// Percentile q ∈ [0, 1] of `values` (clamped to it); `if_empty` when there are none.
double Percentile(std::vector<double> values, double q,
                  PercentileRule rule = PercentileRule::kNearestRank,
                  double if_empty = std::numeric_limits<double>::quiet_NaN());

}  // namespace omniguide
