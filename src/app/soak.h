// `omniguide guide --laps N`: the guide run N times back to back in one
// process, each lap a fresh simulator on the same map with its own noise seed, and per lap
// the heap in use, the resident memory and the wall time per cycle, so growth (a leak, a
// cache that never stops filling, slower cycles) shows between the first laps and the last.
#pragma once

#include <ostream>

#include "app/guide.h"

namespace omniguide::app {

/// Runs `laps` ≥ 2 guide laps (lap k with seed s + k, s the run's seed) and prints a table of
/// them to `err` and, with args.json, a JSON object {laps: [...], heap_growth_mib,
/// rss_growth_mib, cycle_time_ratio} to `out`. Figures, trace and summary are of the last lap. Exit
/// code as RunGuide's for the worst lap.
int RunGuideLaps(const GuideArgs& args, int laps, std::ostream& out, std::ostream& err);

}  // namespace omniguide::app
