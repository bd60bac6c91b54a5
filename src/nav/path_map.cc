#include "omniguide/nav/path_map.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "omniguide/core/text_io.h"

namespace omniguide::nav {
namespace {

using Json = nlohmann::ordered_json;

constexpr std::string_view kNodeTypeNames[] = {"general", "start", "end",
                                               "turning", "blind", "inserted"};

Json NodeJson(const PathNode& n) {
  Json j = {{"type", ToString(n.type)},
            {"x", n.position.x()},
            {"y", n.position.y()},
            {"heading", n.heading},
            {"guide_distance", n.guide_distance ? Json(*n.guide_distance) : Json(nullptr)},
            {"curb_side", ToString(n.curb_side)},
            {"travelled", n.travelled}};
  return j;
}

// Reading with the field path in every message.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  Error Fail(const std::string& path, const std::string& reason) const {
    return Error::InvalidInput(source_ + ": " + path + ": " + reason);
  }
  Expected<double> Number(const Json& j, const std::string& key, const std::string& path) const {
    if (!j.contains(key)) return Fail(path + "." + key, "missing");
    if (!j[key].is_number()) return Fail(path + "." + key, "must be a number");
    const double v = j[key].get<double>();
    if (!std::isfinite(v)) return Fail(path + "." + key, "must be finite");
    return v;
  }
  Expected<PathNode> Node(const Json& j, const std::string& path) const {
    if (!j.is_object()) return Fail(path, "must be an object");
    for (const auto& [key, value] : j.items()) {
      (void)value;
      if (key != "type" && key != "x" && key != "y" && key != "heading" &&
          key != "guide_distance" && key != "curb_side" && key != "travelled") {
        return Fail(path + "." + key, "unknown key");
      }
    }
    PathNode n;
    if (!j.contains("type") || !j["type"].is_string()) return Fail(path + ".type", "missing");
    const std::optional<NodeType> type = NodeTypeFromString(j["type"].get<std::string>());
    if (!type) {
      return Fail(path + ".type", "unknown node type '" + j["type"].get<std::string>() +
                                      "' (general, start, end, turning, blind, inserted)");
    }
    n.type = *type;
    OMNIGUIDE_ASSIGN_OR_RETURN(n.position.x(), Number(j, "x", path));
    OMNIGUIDE_ASSIGN_OR_RETURN(n.position.y(), Number(j, "y", path));
    OMNIGUIDE_ASSIGN_OR_RETURN(n.heading, Number(j, "heading", path));
    OMNIGUIDE_ASSIGN_OR_RETURN(n.travelled, Number(j, "travelled", path));
    if (j.contains("guide_distance") && !j["guide_distance"].is_null()) {
      double d = 0.0;
      OMNIGUIDE_ASSIGN_OR_RETURN(d, Number(j, "guide_distance", path));
      if (!(d > 0.0)) return Fail(path + ".guide_distance", "must be > 0 m");
      n.guide_distance = d;
    }
    const std::string side = j.value("curb_side", "right");
    const std::optional<CurbSide> parsed = CurbSideFromString(side);
    if (!parsed) return Fail(path + ".curb_side", "right or left");
    n.curb_side = *parsed;
    return n;
  }

 private:
  std::string source_;
};

}  // namespace

std::string_view ToString(NodeType type) { return kNodeTypeNames[static_cast<int>(type)]; }

std::optional<NodeType> NodeTypeFromString(std::string_view text) {
  for (int i = 0; i < 6; ++i) {
    if (kNodeTypeNames[i] == text) return static_cast<NodeType>(i);
  }
  return std::nullopt;
}

bool PathMap::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& reason) {
    if (error) *error = reason;
    return false;
  };
  if (nodes.size() < 2) return fail("a map needs at least a start and an end node");
  if (nodes.front().type != NodeType::kStart) return fail("the first node must be the start");
  if (nodes.back().type != NodeType::kEnd) return fail("the last node must be the end");
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    if (nodes[i].travelled < nodes[i - 1].travelled) {
      return fail("node " + std::to_string(i) + ": travelled distance goes backwards");
    }
  }
  if (!planned.empty() &&
      (planned.front().type != NodeType::kStart || planned.back().type != NodeType::kEnd)) {
    return fail("the planned path must start and end like the recorded one");
  }
  for (std::size_t i = 1; i < planned.size(); ++i) {
    if (planned[i].travelled < planned[i - 1].travelled) {
      return fail("planned[" + std::to_string(i) + "]: travelled distance goes backwards");
    }
  }
  if (!(set_distance > 0.0)) return fail("set_distance must be > 0 m");
  return true;
}

std::string ToJson(const PathMap& map) {
  Json nodes = Json::array(), planned = Json::array(), guide = Json::array();
  for (const PathNode& n : map.nodes) nodes.push_back(NodeJson(n));
  for (const PathNode& n : map.planned) planned.push_back(NodeJson(n));
  for (const GuideSample& g : map.guide_line) {
    guide.push_back({g.robot.x(), g.robot.y(), g.heading, g.gamma, g.distance});
  }
  Json j = {{"version", PathMap::kVersion},
            {"set_distance", map.set_distance},
            {"nodes", nodes},
            {"planned", planned},
            {"guide_line_columns", {"robot_x", "robot_y", "heading", "gamma", "distance"}},
            {"guide_line", guide},
            {"odometer_coefficients_m", map.odometer_coefficients_m},
            {"camera_yaml", map.camera_yaml}};
  if (!map.world.empty()) {
    Json truth = Json::array();
    for (const Eigen::Vector2d& p : map.truth_path) truth.push_back({p.x(), p.y()});
    j["simulation"] = {{"world", map.world},
                       {"seed", map.seed ? Json(*map.seed) : Json(nullptr)},
                       {"truth_path", truth}};
  }
  return j.dump(1) + "\n";
}

Expected<PathMap> ParseMapJson(const std::string& text, const std::string& source) {
  const Reader r(source);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {
    // Malformed text, and numbers JSON can write but a double cannot hold (1e999).
    return Error::InvalidInput(source + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object()) return r.Fail("(root)", "must be an object");
  for (const auto& [key, value] : j.items()) {
    (void)value;
    if (key != "version" && key != "set_distance" && key != "nodes" && key != "planned" &&
        key != "guide_line_columns" && key != "guide_line" && key != "odometer_coefficients_m" &&
        key != "camera_yaml" && key != "simulation") {
      return r.Fail(key, "unknown key");
    }
  }
  if (!j.contains("version") || !j["version"].is_number_integer()) {
    return r.Fail("version", "missing");
  }
  if (j["version"].get<int>() != PathMap::kVersion) {
    return r.Fail("version", "is " + std::to_string(j["version"].get<int>()) +
                                 ", this build reads version " + std::to_string(PathMap::kVersion));
  }
  PathMap map;
  OMNIGUIDE_ASSIGN_OR_RETURN(map.set_distance, r.Number(j, "set_distance", "(root)"));
  for (const char* key : {"nodes", "planned"}) {
    if (!j.contains(key) || !j[key].is_array()) return r.Fail(key, "must be an array");
    std::vector<PathNode>& out = std::string_view(key) == "nodes" ? map.nodes : map.planned;
    for (std::size_t i = 0; i < j[key].size(); ++i) {
      Expected<PathNode> n = r.Node(j[key][i], std::string(key) + "[" + std::to_string(i) + "]");
      if (!n) return n.error();
      out.push_back(*n);
    }
  }
  if (j.contains("guide_line")) {
    if (!j["guide_line"].is_array()) return r.Fail("guide_line", "must be an array");
    for (std::size_t i = 0; i < j["guide_line"].size(); ++i) {
      const Json& row = j["guide_line"][i];
      if (!row.is_array() || row.size() != 5) {
        return r.Fail("guide_line[" + std::to_string(i) + "]", "must be 5 numbers");
      }
      double v[5];
      for (int k = 0; k < 5; ++k) {
        if (!row[k].is_number() || !std::isfinite(row[k].get<double>())) {
          return r.Fail("guide_line[" + std::to_string(i) + "]", "must be 5 finite numbers");
        }
        v[k] = row[k].get<double>();
      }
      map.guide_line.push_back({{v[0], v[1]}, v[2], v[3], v[4]});
    }
  }
  if (j.contains("odometer_coefficients_m")) {
    if (!j["odometer_coefficients_m"].is_array()) {
      return r.Fail("odometer_coefficients_m", "must be an array of numbers");
    }
    for (const Json& c : j["odometer_coefficients_m"]) {
      if (!c.is_number()) return r.Fail("odometer_coefficients_m", "must be numbers");
      map.odometer_coefficients_m.push_back(c.get<double>());
    }
  }
  if (j.contains("camera_yaml")) {
    if (!j["camera_yaml"].is_string()) return r.Fail("camera_yaml", "must be a string");
    map.camera_yaml = j["camera_yaml"].get<std::string>();
  }
  if (j.contains("simulation")) {
    const Json& s = j["simulation"];
    if (!s.is_object() || !s.contains("world") || !s["world"].is_string()) {
      return r.Fail("simulation.world", "must be a string");
    }
    map.world = s["world"].get<std::string>();
    if (s.contains("seed") && !s["seed"].is_null()) {
      if (!s["seed"].is_number_unsigned()) return r.Fail("simulation.seed", "must be >= 0");
      map.seed = s["seed"].get<std::uint64_t>();
    }
    if (s.contains("truth_path")) {
      const Json& truth = s["truth_path"];
      if (!truth.is_array()) return r.Fail("simulation.truth_path", "must be an array");
      for (std::size_t i = 0; i < truth.size(); ++i) {
        const Json& p = truth[i];
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number() ||
            !std::isfinite(p[0].get<double>()) || !std::isfinite(p[1].get<double>())) {
          return r.Fail("simulation.truth_path[" + std::to_string(i) + "]",
                        "must be 2 finite numbers");
        }
        map.truth_path.emplace_back(p[0].get<double>(), p[1].get<double>());
      }
    }
  }
  std::string reason;
  if (!map.IsValid(&reason)) return Error::InvalidInput(source + ": " + reason);
  return map;
}

Expected<PathMap> LoadMap(const std::filesystem::path& path) {
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  return ParseMapJson(*text, path.string());
}

Status SaveMap(const PathMap& map, const std::filesystem::path& path) {
  std::string reason;
  if (!map.IsValid(&reason)) return Error::InvalidInput("refusing to save the map: " + reason);
  return WriteFileAtomically(path, ToJson(map));
}

}  // namespace omniguide::nav
