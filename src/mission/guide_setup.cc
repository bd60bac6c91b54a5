#include "omniguide/mission/guide_setup.h"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace omniguide::mission {
namespace {

// camera.yaml's lines without comments, trailing blanks or empty lines.
std::vector<std::string> MeaningfulLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) {
      line.pop_back();
    }
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

}  // namespace

std::optional<std::string> CameraDifference(const std::string& taught_yaml,
                                            const std::string& now_yaml) {
  const std::vector<std::string> a = MeaningfulLines(taught_yaml), b = MeaningfulLines(now_yaml);
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const std::string x = i < a.size() ? a[i] : "(nothing)";
    const std::string y = i < b.size() ? b[i] : "(nothing)";
    if (x != y) return "taught with '" + x + "', now '" + y + "'";
  }
  return std::nullopt;
}

Status CheckGuideMap(const nav::PathMap& map, const std::string& map_path) {
  if (map.planned.size() < 2) {
    return Error::InvalidInput(map_path +
                               ": planned: no planned nodes (T); teach with `omniguide learn`, "
                               "which plans the path");
  }
  return Status::Ok();
}

std::vector<std::string> GuideMapWarnings(const nav::PathMap& map, const std::string& map_path,
                                          const std::string& camera_yaml,
                                          const std::string& camera_path) {
  std::vector<std::string> warnings;
  if (!map.camera_yaml.empty()) {
    if (const std::optional<std::string> diff = CameraDifference(map.camera_yaml, camera_yaml)) {
      warnings.push_back(map_path + " was taught with another camera than " + camera_path + ": " +
                         *diff);
    }
  }
  return warnings;
}

GuideOptions GuideOptionsForMap(const nav::PathMap& map, double sidewalk_width) {
  GuideOptions options;
  options.follower.set_distance = map.set_distance;
  options.passing.sidewalk_width = sidewalk_width;
  options.safety.max_sonar_age = 1.0;
  return options;
}

}  // namespace omniguide::mission
