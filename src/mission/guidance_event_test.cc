#include "omniguide/mission/guidance_event.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace omniguide::mission {
namespace {

TEST(GuidanceEventTest, EveryKindHasItsOwnName) {
  std::set<std::string> names;
  for (int k = 0; k <= static_cast<int>(GuidanceEventKind::kNote); ++k) {
    const std::string name = ToString(static_cast<GuidanceEventKind>(k));
    EXPECT_NE(name, "?");
    EXPECT_TRUE(names.insert(name).second) << name;
  }
}

TEST(GuidanceEventTest, TheLogIsTheTextOfTheEventsThatHaveOne) {
  const auto event = [](double time, GuidanceEventKind kind, std::string text) {
    GuidanceEvent e;
    e.time = time;
    e.kind = kind;
    e.text = std::move(text);
    return e;
  };
  const std::vector<GuidanceEvent> events = {
      event(1.5, GuidanceEventKind::kSafetyStop, "safety stop: no frame"),
      event(1.7, GuidanceEventKind::kRegionChanged, ""),
      event(123.456, GuidanceEventKind::kSafetyStop, "safety stop: sonar")};
  const std::vector<std::string> lines = LogLines(events);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "    1.50 s  safety stop: no frame");
  EXPECT_EQ(lines[1], "  123.46 s  safety stop: sonar");
  EXPECT_EQ(CountEvents(events, GuidanceEventKind::kSafetyStop), 2);
  EXPECT_EQ(CountEvents(events, GuidanceEventKind::kRegionChanged), 1);
  EXPECT_EQ(CountEvents(events, GuidanceEventKind::kArrived), 0);
}

}  // namespace
}  // namespace omniguide::mission
