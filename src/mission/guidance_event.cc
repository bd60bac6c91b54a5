#include "omniguide/mission/guidance_event.h"

#include <fmt/format.h>

#include <algorithm>

namespace omniguide::mission {

const char* ToString(GuidanceEventKind kind) {
  switch (kind) {
    case GuidanceEventKind::kCalibrated:
      return "calibrated";
    case GuidanceEventKind::kStretch:
      return "stretch";
    case GuidanceEventKind::kPersonLost:
      return "person_lost";
    case GuidanceEventKind::kPersonTooFar:
      return "person_too_far";
    case GuidanceEventKind::kPersonBack:
      return "person_back";
    case GuidanceEventKind::kMakingRoom:
      return "making_room";
    case GuidanceEventKind::kRegionChanged:
      return "region_changed";
    case GuidanceEventKind::kObstacleSeen:
      return "obstacle_seen";
    case GuidanceEventKind::kAvoiding:
      return "avoiding";
    case GuidanceEventKind::kBlocked:
      return "blocked";
    case GuidanceEventKind::kSidewalkClear:
      return "sidewalk_clear";
    case GuidanceEventKind::kObstaclePassed:
      return "obstacle_passed";
    case GuidanceEventKind::kTurnStarted:
      return "turn_started";
    case GuidanceEventKind::kTurnDone:
      return "turn_done";
    case GuidanceEventKind::kSafetyStop:
      return "safety_stop";
    case GuidanceEventKind::kSafetyClear:
      return "safety_clear";
    case GuidanceEventKind::kObstacleStop:
      return "obstacle_stop";
    case GuidanceEventKind::kObstacleClear:
      return "obstacle_clear";
    case GuidanceEventKind::kGaveUp:
      return "gave_up";
    case GuidanceEventKind::kArrived:
      return "arrived";
    case GuidanceEventKind::kFault:
      return "fault";
    case GuidanceEventKind::kNote:
      return "note";
  }
  return "?";
}

std::vector<std::string> LogLines(const std::vector<GuidanceEvent>& events) {
  std::vector<std::string> lines;
  for (const GuidanceEvent& e : events) {
    if (!e.text.empty()) lines.push_back(fmt::format("{:8.2f} s  {}", e.time, e.text));
  }
  return lines;
}

int CountEvents(const std::vector<GuidanceEvent>& events, GuidanceEventKind kind) {
  return static_cast<int>(std::count_if(events.begin(), events.end(),
                                        [kind](const GuidanceEvent& e) { return e.kind == kind; }));
}

}  // namespace omniguide::mission
