#include <gtest/gtest.h>

#include "omniguide/sim/world.h"
#include "testing/test_support.h"

namespace omniguide::sim {
namespace {

const char* const kMinimal = R"(version: 1
route:
  centerline: [[-2.0, 0.5], [20.0, 0.5]]
  width: 3.0
  start_curb_distance: 1.0
)";

void ExpectRefused(const std::string& text, std::initializer_list<std::string> fragments) {
  const Expected<World> world = ParseWorldYaml(text, "w.yaml");
  ASSERT_FALSE(world.has_value()) << text;
  EXPECT_EQ(world.error().code, ErrorCode::kInvalidInput);
  for (const std::string& fragment : fragments) {
    EXPECT_NE(world.error().message.find(fragment), std::string::npos)
        << "'" << world.error().message << "' lacks '" << fragment << "'";
  }
}

TEST(WorldIoTest, ShippedWorldsLoad) {
  for (const char* name : {"campus_loop", "straight_short", "corner"}) {
    const Expected<World> world =
        LoadWorldYaml(testing::SourcePath(std::string("config/worlds/") + name + ".yaml"));
    ASSERT_TRUE(world.has_value()) << name << ": " << world.error().message;
    EXPECT_GE(world->route.centerline.size(), 2u);
  }
  const World campus = *LoadWorldYaml(testing::SourcePath("config/worlds/campus_loop.yaml"));
  EXPECT_EQ(campus.obstacles.size(), 3u);
  EXPECT_EQ(campus.curb.disguised.size(), 1u);
  EXPECT_EQ(campus.hands.size(), 5u);
  EXPECT_TRUE(campus.lighting.glare.enabled);
}

TEST(WorldIoTest, MinimalWorldGetsDefaults) {
  const Expected<World> world = ParseWorldYaml(kMinimal, "w.yaml");
  ASSERT_TRUE(world.has_value()) << world.error().message;
  EXPECT_EQ(world->curb.side, CurbSide::kRight);
  EXPECT_NEAR(world->drift.coefficients_cm[1], 9.589e-3, 1e-12);
}

TEST(WorldIoTest, RefusesBadWorlds) {
  ExpectRefused(std::string(kMinimal) + "colour: red\n", {"colour", "unknown key"});
  ExpectRefused(std::string(kMinimal) +
                    "obstacles:\n  - {type: box, position: [5, 0], size: [0.5, -0.5, 1]}\n",
                {"obstacles[0].size", "> 0"});
  ExpectRefused(R"(version: 1
route: {centerline: [[0, 0.5]], width: 3.0, start_curb_distance: 1.0}
)",
                {"route.centerline", "two points"});
  ExpectRefused(std::string(kMinimal) +
                    "obstacles:\n  - {type: box, position: [5, 0, 0.4], size: [0.5, 0.5, 1]}\n",
                {"obstacles[0].position", "off the ground"});
  ExpectRefused(std::string(kMinimal) + "curb: {height: tall}\n",
                {"curb.height", "'tall' is not a number"});
  ExpectRefused(std::string(kMinimal) + "noise: {sonar_dropout: 1.5}\n", {"noise.sonar_dropout"});
  ExpectRefused(std::string(kMinimal) + "hands:\n  - {region: left, duration: 1}\n",
                {"hands[0]", "exactly one of"});
  // The start pose must be start_curb_distance from the curb.
  ExpectRefused(R"(version: 1
route: {centerline: [[-2, 0.0], [20, 0.0]], width: 3.0, start_curb_distance: 1.0}
)",
                {"route", "must be -0.5"});
  ExpectRefused(R"(version: 1
route: {centerline: [[-2, 0.5], [20, 0.5]], width: 6.0, start_curb_distance: 1.0}
)",
                {"route.width", "2.5-4"});
  ExpectRefused("version: 1\nroute: [\n", {"YAML syntax error"});
}

}  // namespace
}  // namespace omniguide::sim
