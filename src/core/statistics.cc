#include "omniguide/core/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace omniguide {

double Percentile(std::vector<double> values, double q, PercentileRule rule, double if_empty) {
  if (values.empty()) return if_empty;
  q = std::clamp(q, 0.0, 1.0);
  const double n = static_cast<double>(values.size());
  const std::size_t index = rule == PercentileRule::kNearestRank
                                ? static_cast<std::size_t>(std::max(1.0, std::ceil(q * n))) - 1
                                : static_cast<std::size_t>(q * (n - 1.0));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(index),
                   values.end());
  return values[index];
}

}  // namespace omniguide
