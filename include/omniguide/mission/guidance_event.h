// What the guide mission does, as a typed stream: every mode change, stop and its reason,
// obstacle decision, turn, person lost or back, and the arrival is one GuidanceEvent that the
// cycle's stages emit. The mission's log lines, the summary's counts, the ROS node's ~state
// and spoken guidance all read this stream; none of them parses the log's words.
#pragma once

#include <string>
#include <vector>

#include "omniguide/robot/interfaces.h"

namespace omniguide::mission {

enum class GuidanceEventKind {
  kCalibrated,      ///< perception calibrated at the start (text: intensities, exposure)
  kStretch,         ///< a new stretch of the route begins at node `node` (curb or blind)
  kPersonLost,      ///< nobody behind for the lost timeout: the robot stopped (count)
  kPersonTooFar,    ///< the person fell behind: the robot stopped and waits (`distance`: gap)
  kPersonBack,      ///< the person is back (`distance`: gap): going on
  kMakingRoom,      ///< the person stands close behind: the robot moves off slowly
  kRegionChanged,   ///< speed sync changed its gap region (no log line; counted)
  kObstacleSeen,    ///< a blocking obstacle came within the avoidance distance (counted)
  kAvoiding,        ///< passing an obstacle (`side`: "left" / "right")
  kBlocked,         ///< the sidewalk is blocked all across: stopped, waiting (counted)
  kSidewalkClear,   ///< the blocked sidewalk is clear again: going on
  kObstaclePassed,  ///< an obstacle was passed: back to the route (counted)
  kTurnStarted,     ///< a turn in place starts at node `node`
  kTurnDone,        ///< the turn in place is done (`node`: the segment now driven)
  kSafetyStop,      ///< the safety supervisor stopped the robot (`reason`; counted)
  kSafetyClear,     ///< the supervisor's stop is over
  kObstacleStop,    ///< the collision monitor stopped the robot (`reason`: what; counted)
  kObstacleClear,   ///< the collision monitor's stop is over
  kGaveUp,          ///< the mission ends without arriving (`reason`)
  kArrived,         ///< at the end node (`distance`: m driven)
  kFault,           ///< a sensor or stage failed this cycle (no frame, a refused command)
  kNote,            ///< anything else worth a log line (a calibration offset, a stage error)
};

/// "calibrated", "stretch", "person_lost", … (snake case; stable: the ROS ~state uses them).
const char* ToString(GuidanceEventKind kind);

struct GuidanceEvent {
  robot::Time time = 0.0;  ///< s, the mission clock when it happened
  GuidanceEventKind kind = GuidanceEventKind::kNote;
  /// The log line (empty for events that only count, as kRegionChanged).
  std::string text;
  int node = -1;          ///< planned node it concerns, or -1
  double distance = 0.0;  ///< m: the gap to the person, the obstacle's distance, m driven
  std::string side;       ///< "left" / "right" for kAvoiding and kObstaclePassed
  std::string reason;     ///< why (a stop's or giving up's reason), when there is one
};

/// The mission's log as "    t.tt s  text" lines, one per event with text, in order.
std::vector<std::string> LogLines(const std::vector<GuidanceEvent>& events);
/// How many events of `kind` the stream holds.
int CountEvents(const std::vector<GuidanceEvent>& events, GuidanceEventKind kind);

}  // namespace omniguide::mission
