// What `omniguide guide` writes once the run is over: the figures (the guided path, each
// avoidance top-down, the gap to the person, the speed profile) and the summary (JSON and
// text), from the mission's result and the truth.
#pragma once

#include <cstdint>
#include <string>

#include "app/guide.h"
#include "app/guide_truth.h"
#include "app/summary.h"
#include "omniguide/mission/guide.h"

namespace omniguide::app {

/// guide_path.png, avoidance_K.png (one per obstacle passed), guide_gap.png, guide_speed.png
/// into `dir`.
Status WriteGuideFigures(const std::string& dir, const nav::PathMap& map, const sim::World& world,
                         const RouteTruth& route, const GuideTruth& truth,
                         const mission::GuideResult& result,
                         const nav::SpeedSyncOptions& sync_options);

struct GuideRunInfo {
  std::string world_path, map_path;
  std::uint64_t seed = 0;
  double wall_s = 0.0;  ///< s of wall time the run took
};

Json GuideSummaryJson(const GuideRunInfo& info, const sim::World& world, const RouteTruth& route,
                      const GuideTruth& truth, const mission::GuideResult& result);
/// The summary as a person reads it, with the scenario table's rows (each obstacle and
/// pedestrian, from the truth).
std::string GuideSummaryText(const GuideRunInfo& info, const sim::World& world,
                             const RouteTruth& route, const GuideTruth& truth,
                             const mission::GuideResult& result);

}  // namespace omniguide::app
