#include "omniguide/core/floor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace omniguide {
namespace {

// FloorToInt is std::floor over its domain: negatives, integers and the floats just either
// side of them, where a truncation alone is wrong or a correction could be off by one.
template <class Real>
void ExpectFloorEverywhere() {
  std::mt19937 random(3);
  std::uniform_real_distribution<Real> wide(-1e6, 1e6);
  for (int k = 0; k < 200000; ++k) {
    const Real x = wide(random);
    ASSERT_EQ(FloorToInt(x), static_cast<int>(std::floor(x))) << x;
  }
  for (int n = -1000; n <= 1000; ++n) {
    const Real at = static_cast<Real>(n);
    for (const Real x : {at, std::nextafter(at, Real(-1e9)), std::nextafter(at, Real(1e9))}) {
      ASSERT_EQ(FloorToInt(x), static_cast<int>(std::floor(x))) << x;
    }
  }
  EXPECT_EQ(FloorToInt(Real(-0.0)), 0);
  EXPECT_EQ(FloorToInt(Real(-0.5)), -1);
  EXPECT_EQ(FloorToInt(Real(2e9)), 2000000000);
}

TEST(FloorToIntTest, IsFloorForFloatsAndDoubles) {
  ExpectFloorEverywhere<float>();
  ExpectFloorEverywhere<double>();
}

}  // namespace
}  // namespace omniguide
