// `omniguide guide`: the guide phase end to end on the built-in simulator (thesis Ch. 6
// without obstacles): a taught map, a person walking behind, speed synchronisation from the
// rear sonars, route following on the map with the curb as the lateral reference.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

#include "omniguide/core/pose.h"

namespace omniguide::app {

struct GuideArgs {
  std::string world_path;
  std::string map_path;
  std::string camera_path;            ///< empty: the shipped camera
  std::string calibration_path;       ///< calibration.yaml for the software (empty: the design)
  std::string odometer_data;          ///< empty: data/thesis/odometer_table_4_1.csv
  std::optional<std::uint64_t> seed;  ///< empty: the map's teach seed + 100 (a different run)
  std::string figures;                ///< directory for the figures (empty: none)
  std::string trace;                  ///< CSV of every cycle with ground truth (empty: none)
  std::string summary_out;            ///< also write the JSON summary here (empty: no)
  /// The true start against the taught one (m, m, rad in the start's frame).
  Pose2 start_offset;
  bool json = false;
  bool progress = true;  ///< on a terminal
  int threads = 2;
  bool whole_frames = false;  ///< render whole frames, not only the pixels perception reads
  double max_time = 900.0;
};

/// Exit code as RunCli's: 0 arrived, 1 not arrived (or a runtime failure), 2 bad input.
int RunGuide(const GuideArgs& args, std::ostream& out, std::ostream& err);

}  // namespace omniguide::app
