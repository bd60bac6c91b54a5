#include "omniguide/core/curb_side.h"

#include <gtest/gtest.h>

namespace omniguide {
namespace {

TEST(CurbSideTest, OneSignAndTheNamesFilesUse) {
  EXPECT_EQ(SideSign(CurbSide::kRight), 1.0);
  EXPECT_EQ(SideSign(CurbSide::kLeft), -1.0);
  for (CurbSide side : {CurbSide::kRight, CurbSide::kLeft}) {
    EXPECT_EQ(CurbSideFromString(ToString(side)), side);
  }
  EXPECT_EQ(CurbSideFromString("Right"), std::nullopt);
  EXPECT_EQ(CurbSideFromString(""), std::nullopt);
}

}  // namespace
}  // namespace omniguide
