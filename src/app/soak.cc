#include "app/soak.h"

#include <fmt/format.h>
#include <malloc.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "omniguide/nav/path_map.h"

namespace omniguide::app {
namespace {

using Json = nlohmann::ordered_json;

/// Resident set size now (MiB), from /proc/self/statm; NaN where that cannot be read.
double ResidentMiB() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return std::nan("");
  return static_cast<double>(pages_resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) /
         (1024.0 * 1024.0);
}

/// Heap bytes in use now (MiB: glibc's mallinfo2, small and mmapped blocks): unlike the
/// resident size, it does not wait on the allocator handing pages back, so a leak shows as
/// steady growth lap on lap.
double HeapInUseMiB() {
  const struct mallinfo2 info = ::mallinfo2();
  return static_cast<double>(info.uordblks + info.hblkhd) / (1024.0 * 1024.0);
}

}  // namespace

int RunGuideLaps(const GuideArgs& args, int laps, std::ostream& out, std::ostream& err) {
  // The seed of lap 1: as a single run would pick it (the map's teach seed + 100).
  std::uint64_t first_seed = 0;
  if (args.seed) {
    first_seed = *args.seed;
  } else {
    Expected<nav::PathMap> map = nav::LoadMap(args.map_path);
    if (!map) {
      err << "omniguide: error: " << map.error().message << "\n";
      return 2;
    }
    first_seed = map->seed.value_or(0) + 100;
  }
  Json rows = Json::array();
  int worst = 0;
  err << fmt::format("soak: {} guide laps of {} in one process\n", laps, args.world_path);
  err << "  lap  seed  arrived  cycles  ms/cycle  resident MiB  heap in use MiB\n";
  for (int lap = 1; lap <= laps; ++lap) {
    GuideArgs one = args;
    one.seed = first_seed + static_cast<std::uint64_t>(lap - 1);
    one.json = true;
    one.progress = false;
    const bool last = lap == laps;
    if (!last) one.figures = one.trace = one.summary_out = "";
    std::ostringstream summary_text, log;
    const int code = RunGuide(one, summary_text, log);
    worst = std::max(worst, code);
    Json summary;
    try {
      summary = Json::parse(summary_text.str());
    } catch (const Json::exception&) {
      err << log.str();  // the run failed before it had a summary: say why and stop
      return code != 0 ? code : 1;
    }
    const double cycles = summary.value("cycles", 0.0);
    const double ms_per_cycle = cycles > 0 ? 1000.0 * summary.value("wall_s", 0.0) / cycles : 0;
    const double resident = ResidentMiB(), heap = HeapInUseMiB();
    rows.push_back({{"lap", lap},
                    {"seed", *one.seed},
                    {"completed", summary.value("completed", false)},
                    {"reason", summary.value("reason", std::string())},
                    {"cycles", cycles},
                    {"ms_per_cycle", ms_per_cycle},
                    {"resident_mib", resident},
                    {"heap_in_use_mib", heap}});
    err << fmt::format("  {:3d}  {:4d}  {:7s}  {:6.0f}  {:8.1f}  {:12.1f}  {:15.2f}\n", lap,
                       *one.seed, summary.value("completed", false) ? "yes" : "no", cycles,
                       ms_per_cycle, resident, heap);
  }
  // Growth: the last lap against the second (the first lap also fills the process's one-time
  // allocations: OpenCV's buffers, the camera's tables, the allocator's arenas).
  const Json& base = rows.at(1);
  const Json& end = rows.back();
  const double rss_growth = end["resident_mib"].get<double>() - base["resident_mib"].get<double>();
  const double heap_growth =
      end["heap_in_use_mib"].get<double>() - base["heap_in_use_mib"].get<double>();
  const double time_ratio =
      end["ms_per_cycle"].get<double>() / std::max(1e-9, base["ms_per_cycle"].get<double>());
  err << fmt::format(
      "soak: from lap 2 to lap {}: heap in use {:+.2f} MiB, resident memory {:+.1f} MiB, time "
      "per cycle x{:.3f}\n",
      laps, heap_growth, rss_growth, time_ratio);
  if (args.json) {
    out << Json{{"version", 1}, {"world", args.world_path},     {"map", args.map_path},
                {"laps", rows}, {"rss_growth_mib", rss_growth}, {"cycle_time_ratio", time_ratio}}
               .dump(2)
        << "\n";
  }
  return worst;
}

}  // namespace omniguide::app
