// The mission options omniguide_ros runs with, in one place: the live node and `omniguide
// replay` (which must run the very same mission on a recorded run) both build them here.
#pragma once

#include "omniguide/mission/guide.h"
#include "omniguide/mission/guide_setup.h"
#include "omniguide/mission/teach.h"
#include "omniguide/nav/path_map.h"

namespace omniguide::ros_adapter {

struct TeachParameters {
  double start_curb_distance = 1.0;  ///< m: where the robot stands from the curb at the start
  CurbSide curb_side = CurbSide::kRight;
  double max_time = 900.0;  ///< s
};

inline mission::TeachOptions TeachOptionsFor(const TeachParameters& p) {
  mission::TeachOptions options;
  options.follower.curb_side = p.curb_side;
  options.perception.guide_line.curb_side = p.curb_side;
  options.follower.set_distance = p.start_curb_distance;
  options.max_time = p.max_time;
  return options;
}

struct GuideParameters {
  double sidewalk_width = 3.0;  ///< m: the map does not learn it
  double max_time = 900.0;      ///< s
  /// s: odometry older than this stops the robot. RosAria publishes its pose at 10 Hz: three
  /// missed messages (the simulator's supervisor default is 0.5 s).
  double max_odometry_age = 0.3;
};

inline mission::GuideOptions GuideOptionsFor(const GuideParameters& p, const nav::PathMap& map) {
  mission::GuideOptions options = mission::GuideOptionsForMap(map, p.sidewalk_width);
  options.timing.max_time = p.max_time;
  options.safety.max_odometry_age = p.max_odometry_age;
  return options;
}

}  // namespace omniguide::ros_adapter
