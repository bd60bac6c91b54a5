#include "omniguide/fit/root.h"

#include <gtest/gtest.h>

#include <cmath>

namespace omniguide::fit {
namespace {

TEST(RootTest, FindsRootsToMachinePrecision) {
  const std::optional<double> root = FindRootBrent([](double x) { return x * x - 2.0; }, 0.0, 2.0);
  ASSERT_TRUE(root.has_value());
  EXPECT_NEAR(*root, std::sqrt(2.0), 1e-15);
  const std::optional<double> cosine =
      FindRootBrent([](double x) { return std::cos(x) - x; }, 0, 1);
  ASSERT_TRUE(cosine.has_value());
  EXPECT_NEAR(std::cos(*cosine), *cosine, 1e-15);
}

TEST(RootTest, RefusesAMissingBracket) {
  EXPECT_FALSE(FindRootBrent([](double x) { return x * x + 1.0; }, -1.0, 1.0).has_value());
  EXPECT_FALSE(FindRootBrent([](double) { return std::nan(""); }, -1.0, 1.0).has_value());
  EXPECT_EQ(*FindRootBrent([](double x) { return x; }, 0.0, 1.0), 0.0);
}

}  // namespace
}  // namespace omniguide::fit
