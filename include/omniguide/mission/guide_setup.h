// What every front end (the CLI, the ROS node, the replay) checks and builds before a guide
// run, in one place: a map fit to guide on, the camera it was taught with, and the mission's
// options from the map.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "omniguide/core/expected.h"
#include "omniguide/mission/guide.h"
#include "omniguide/nav/path_map.h"

namespace omniguide::mission {

/// The first line (comments and blank lines aside) where two camera.yaml texts differ, as
/// "taught with 'X', now 'Y'"; none when they agree.
std::optional<std::string> CameraDifference(const std::string& taught_yaml,
                                            const std::string& now_yaml);

/// A map a guide run can follow: it holds planned nodes (T). The error (bad input) names the
/// file.
Status CheckGuideMap(const nav::PathMap& map, const std::string& map_path);

/// What a user should hear before guiding on `map`: it was taught with another camera than
/// the one given (`camera_yaml`, from `camera_path`). Empty when nothing is off.
std::vector<std::string> GuideMapWarnings(const nav::PathMap& map, const std::string& map_path,
                                          const std::string& camera_yaml,
                                          const std::string& camera_path);

/// The guide options for `map`: the curb distance it was taught at, the sidewalk's width
/// (m: the map does not learn it, a user or the world gives it), and sonar readings up to 1 s
/// old accepted (the ring fires every transducer within that on a Pioneer).
GuideOptions GuideOptionsForMap(const nav::PathMap& map, double sidewalk_width);

}  // namespace omniguide::mission
