#include <gtest/gtest.h>

#include "omniguide/core/text_io.h"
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
  for (const char* name : {"campus_loop", "straight_short", "corner", "obstacles"}) {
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

TEST(WorldIoTest, GuideTimeObstaclesAndPedestriansLoad) {
  const Expected<World> world = LoadWorldYaml(testing::SourcePath("config/worlds/obstacles.yaml"));
  ASSERT_TRUE(world.has_value()) << world.error().message;
  ASSERT_EQ(world->obstacles.size(), 8u);
  ASSERT_EQ(world->pedestrians.size(), 2u);
  for (const Obstacle& obstacle : world->obstacles) EXPECT_TRUE(obstacle.presence.guide_only);
  const Obstacle& blocked = world->obstacles[5];
  ASSERT_TRUE(blocked.presence.from_distance.has_value());
  EXPECT_DOUBLE_EQ(*blocked.presence.from_distance, 57.0);
  EXPECT_DOUBLE_EQ(*blocked.presence.duration, 12.0);
  const Obstacle& sign = world->obstacles[6];
  EXPECT_EQ(sign.type, ObstacleType::kOverhang);
  EXPECT_DOUBLE_EQ(sign.bottom, 1.6);
  const Pedestrian& standing = world->pedestrians[0];
  EXPECT_EQ(standing.path.size(), 2u);
  EXPECT_DOUBLE_EQ(standing.wait, 5.0);
  EXPECT_DOUBLE_EQ(*standing.presence.from_distance, 41.0);
}

TEST(WorldIoTest, RefusesBadGuideTimeKeys) {
  const std::string obstacle =
      std::string(kMinimal) + "obstacles:\n  - {type: box, position: [5, 0], size: [0.5, 0.5, 1], ";
  ExpectRefused(obstacle + "phase: later}\n", {"obstacles[0].phase", "guide"});
  ExpectRefused(obstacle + "from_time: 2, from_distance: 3}\n",
                {"obstacles[0].from_time", "at most one"});
  ExpectRefused(obstacle + "from_distance: -1}\n", {"obstacles[0].from_distance", ">= 0"});
  ExpectRefused(obstacle + "duration: 0}\n", {"obstacles[0].duration", "> 0"});
  ExpectRefused(obstacle + "bottom: 1.5}\n", {"obstacles[0].bottom", "only an overhang"});
  ExpectRefused(obstacle + "appear: 3}\n", {"obstacles[0].appear", "unknown key"});
  ExpectRefused(std::string(kMinimal) +
                    "obstacles:\n  - {type: overhang, position: [5, 0], size: [0.1, 1, 0.5], "
                    "bottom: 0.8}\n",
                {"obstacles[0].bottom", "1.2-2.0"});
  ExpectRefused(std::string(kMinimal) +
                    "obstacles:\n  - {type: overhang, position: [5, 0], size: [0.1, 1, 0.5]}\n",
                {"obstacles[0].bottom"});
  const std::string pedestrians = std::string(kMinimal) + "pedestrians:\n  - ";
  ExpectRefused(pedestrians + "{path: [[5, 0]], speed: 3.0}\n",
                {"pedestrians[0].speed", "0.3-2.0"});
  ExpectRefused(pedestrians + "{path: []}\n", {"pedestrians[0].path", "at least one"});
  ExpectRefused(pedestrians + "{path: [[5, 0], [5, 0.01]]}\n",
                {"pedestrians[0].path", "closer than 5 cm"});
  ExpectRefused(pedestrians + "{path: [[5, 0]], height: 3}\n", {"pedestrians[0].height"});
  ExpectRefused(pedestrians + "{path: [[5, 0]], legs: 3}\n",
                {"pedestrians[0].legs", "unknown key"});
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
  ExpectRefused(std::string(kMinimal) +
                    "hands:\n  - {at_distance: 1, region: left_right, duration: 1, "
                    "retry_after: -1}\n",
                {"hands[0].retry_after", "[0, 60)"});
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

// Found by fuzz_world (fuzz/regressions/world): a key that is a list or a mapping threw out
// of the reader instead of being refused, at the top and inside a block.
TEST(WorldIoTest, RefusesKeysThatAreNotNames) {
  ExpectRefused(std::string(kMinimal) + "[1, 2]: 3\n", {"line 6", "a key must be a plain name"});
  ExpectRefused(std::string(kMinimal) + "curb: {? {a: 1} : 2}\n",
                {"curb", "a key must be a plain name"});
  const std::string regression =
      *ReadFile(testing::SourcePath("fuzz/regressions/world/non_scalar_key_52716b24.yaml"));
  ExpectRefused(regression, {"a key must be a plain name"});
}

// Found by fuzz_world (fuzz/regressions/world/huge_sun_intensity.yaml): a sun of intensity
// 2e115 was accepted and the renderer's radiance overflowed to NaN.
TEST(WorldIoTest, RefusesLightBeyondItsRange) {
  ExpectRefused(std::string(kMinimal) +
                    "lighting: {sun: {azimuth_deg: 0, elevation_deg: 40, "
                    "intensity: 2e115}}\n",
                {"lighting.sun.intensity", "must be in [0, 10]"});
  ExpectRefused(std::string(kMinimal) + "lighting: {ambient: 11}\n", {"lighting.ambient"});
  ExpectRefused(std::string(kMinimal) + "lighting: {clouds: [{start: 1, end: 2, gain: 1e9}]}\n",
                {"gain", "must be in [0, 10]"});
  ExpectRefused(std::string(kMinimal) +
                    "lighting: {glare: {azimuth_deg: 0, elevation_deg: -10, radius_deg: 4, "
                    "intensity: 50}}\n",
                {"lighting.glare.intensity"});
  ExpectRefused(*ReadFile(testing::SourcePath("fuzz/regressions/world/huge_sun_intensity.yaml")),
                {"lighting.sun.intensity"});
}

}  // namespace
}  // namespace omniguide::sim
