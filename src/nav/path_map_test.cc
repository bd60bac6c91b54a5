#include "omniguide/nav/path_map.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "omniguide/core/text_io.h"
#include "omniguide/nav/path_planning.h"

namespace omniguide::nav {
namespace {

PathNode Node(NodeType type, double x, double y, double travelled) {
  PathNode n;
  n.type = type;
  n.position = {x, y};
  n.travelled = travelled;
  n.guide_distance = type == NodeType::kBlind ? std::nullopt : std::optional<double>(1.0);
  return n;
}

// A straight run of general points every 0.5 m with a turning point at 10 m, a blind stretch
// from 14 m to 16 m and the end at 20 m.
std::vector<PathNode> Recorded() {
  std::vector<PathNode> s;
  s.push_back(Node(NodeType::kStart, 0.0, 0.0, 0.0));
  for (double x = 0.5; x < 20.0 - 1e-9; x += 0.5) {
    NodeType type = NodeType::kGeneral;
    if (std::abs(x - 10.0) < 1e-9) type = NodeType::kTurning;
    if (x >= 14.0 - 1e-9 && x <= 16.0 + 1e-9) type = NodeType::kBlind;
    s.push_back(Node(type, x, 0.0, x));
  }
  s.push_back(Node(NodeType::kEnd, 20.0, 0.0, 20.0));
  return s;
}

TEST(PathPlanningTest, KeepsEveryExtremeNodeAndInsertsEveryThreshold) {
  const std::vector<PathNode> s = Recorded();
  const std::vector<PathNode> t = PlanPath(s, PathPlanningOptions{3.0});
  EXPECT_LT(t.size(), s.size());
  // Every non-general node of S survives, in order.
  std::size_t j = 0;
  for (const PathNode& n : s) {
    if (n.type == NodeType::kGeneral) continue;
    while (j < t.size() && t[j].travelled != n.travelled) ++j;
    ASSERT_LT(j, t.size()) << "lost the " << ToString(n.type) << " node at " << n.travelled;
    EXPECT_EQ(t[j].type, n.type);
  }
  // Between kept nodes the gap never exceeds the threshold plus one recording step, and
  // inserted points sit exactly a threshold (3 m) after the last kept node (ERRATA 18).
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double gap = (t[i].position - t[i - 1].position).norm();
    EXPECT_LE(gap, 3.0 + 0.5 + 1e-9);
    if (t[i].type == NodeType::kInserted) {
      EXPECT_NEAR(gap, 3.0, 1e-9);
    }
    EXPECT_NE(t[i].type, NodeType::kGeneral);
  }
  // 0 → 3, 6, 9 → turning 10 → 13 → blind 14…16 → 19 → end 20.
  int inserted = 0;
  for (const PathNode& n : t) inserted += n.type == NodeType::kInserted;
  EXPECT_EQ(inserted, 5);
  EXPECT_FALSE(PathPlanningOptions{0.0}.IsValid(nullptr));
}

TEST(PathMapTest, JsonRoundTripAndAtomicSave) {
  PathMap map;
  map.nodes = Recorded();
  map.planned = PlanPath(map.nodes, {});
  map.guide_line.push_back({{1.0, 2.0}, 0.1, -0.02, 0.98});
  map.odometer_coefficients_m = {-0.004, 9.589e-3, 4.09e-3};
  map.camera_yaml = "version: 1\n";
  map.world = "config/worlds/straight_short.yaml";
  map.seed = 3;
  const Expected<PathMap> back = ParseMapJson(ToJson(map), "map.json");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->nodes.size(), map.nodes.size());
  EXPECT_EQ(back->planned.size(), map.planned.size());
  EXPECT_EQ(back->nodes[20].type, map.nodes[20].type);
  EXPECT_EQ(back->nodes[30].guide_distance.has_value(), map.nodes[30].guide_distance.has_value());
  EXPECT_DOUBLE_EQ(back->guide_line[0].distance, 0.98);
  EXPECT_EQ(*back->seed, 3u);
  EXPECT_EQ(ToJson(*back), ToJson(map));  // stable bytes

  const std::filesystem::path path = std::filesystem::path(::testing::TempDir()) / "map.json";
  ASSERT_TRUE(SaveMap(map, path));
  ASSERT_TRUE(LoadMap(path));
  // An invalid map is refused and the file on disk stays as it was.
  PathMap broken = map;
  broken.nodes.erase(broken.nodes.begin());
  EXPECT_FALSE(SaveMap(broken, path));
  EXPECT_TRUE(LoadMap(path));
  std::filesystem::remove(path);
}

TEST(PathMapTest, BadFilesNameTheField) {
  const std::string good = ToJson([] {
    PathMap m;
    m.nodes = Recorded();
    return m;
  }());
  const auto error_of = [](const std::string& text) {
    const Expected<PathMap> m = ParseMapJson(text, "map.json");
    return m ? std::string() : m.error().message;
  };
  EXPECT_NE(error_of("{").find("not JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"version": 2})").find("version"), std::string::npos);
  std::string bad_type = good;
  bad_type.replace(bad_type.find("\"general\""), 9, "\"bend\"");
  EXPECT_NE(error_of(bad_type).find("nodes[1].type"), std::string::npos) << error_of(bad_type);
  std::string unknown = good;
  unknown.replace(unknown.find("\"set_distance\""), 14, "\"set_distanse\"");
  EXPECT_NE(error_of(unknown).find("unknown key"), std::string::npos);
  std::string nan = good;
  nan.replace(nan.find("\"x\": 0.5"), 8, "\"x\": \"a\"");
  EXPECT_NE(error_of(nan).find("nodes[1].x"), std::string::npos) << error_of(nan);
}

}  // namespace
}  // namespace omniguide::nav
