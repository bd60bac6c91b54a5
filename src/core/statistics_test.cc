#include "omniguide/core/statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace omniguide {
namespace {

TEST(PercentileTest, NearestRankIsTheSmallestSampleWithAtLeastQOfThemAtOrBelow) {
  const std::vector<double> v = {5.0, 1.0, 4.0, 2.0, 3.0};
  EXPECT_EQ(Percentile(v, 0.0), 1.0);  // rank at least 1
  EXPECT_EQ(Percentile(v, 0.2), 1.0);
  EXPECT_EQ(Percentile(v, 0.21), 2.0);
  EXPECT_EQ(Percentile(v, 0.5), 3.0);
  EXPECT_EQ(Percentile(v, 0.95), 5.0);
  EXPECT_EQ(Percentile(v, 1.0), 5.0);
  EXPECT_EQ(Percentile(v, 7.0), 5.0);  // q clamped to [0, 1]
}

TEST(PercentileTest, LowerIndexNeverLiesAboveTheInterpolatedPosition) {
  // Twelve samples 1…12: q = 0.9 interpolates at position 9.9 (0-based), the lower index
  // takes 10 (x₁₀); the nearest rank, ⌈10.8⌉ = 11, takes 11.
  std::vector<double> v(12);
  for (int i = 0; i < 12; ++i) v[i] = 12.0 - i;
  EXPECT_EQ(Percentile(v, 0.9, PercentileRule::kLowerIndex), 10.0);
  EXPECT_EQ(Percentile(v, 0.9, PercentileRule::kNearestRank), 11.0);
  EXPECT_EQ(Percentile(v, 0.0, PercentileRule::kLowerIndex), 1.0);
  EXPECT_EQ(Percentile(v, 1.0, PercentileRule::kLowerIndex), 12.0);
}

TEST(PercentileTest, MatchesAFullSortOnRandomSamples) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int n : {1, 2, 7, 100, 1001}) {
    std::vector<double> v(n);
    for (double& x : v) x = noise(rng);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    for (double q : {0.05, 0.1, 0.5, 0.9, 0.95}) {
      const auto rank = static_cast<std::size_t>(std::max(1.0, std::ceil(q * n)));
      EXPECT_EQ(Percentile(v, q), sorted[rank - 1]) << n << " " << q;
      const auto lower = static_cast<std::size_t>(q * (n - 1));
      EXPECT_EQ(Percentile(v, q, PercentileRule::kLowerIndex), sorted[lower]) << n << " " << q;
    }
  }
}

TEST(PercentileTest, NoSamplesGiveTheValueAskedFor) {
  EXPECT_TRUE(std::isnan(Percentile({}, 0.5)));
  EXPECT_EQ(Percentile({}, 0.95, PercentileRule::kNearestRank, 0.0), 0.0);
}

}  // namespace
}  // namespace omniguide
