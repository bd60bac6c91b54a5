// `omniguide learn`: the teach phase end to end on the built-in simulator (thesis Ch. 5).
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

namespace omniguide::app {

struct LearnArgs {
  std::string world_path;
  std::string camera_path;       ///< empty: the shipped camera
  std::string calibration_path;  ///< calibration.yaml for the software (empty: the design)
  std::string odometer_data;     ///< empty: data/thesis/odometer_table_4_1.csv
  std::optional<std::uint64_t> seed;
  std::string out;          ///< map.json
  std::string figures;      ///< directory for the map figures (empty: none)
  std::string trace;        ///< CSV of every cycle with ground truth (empty: none)
  std::string summary_out;  ///< also write the JSON summary here (empty: no)
  bool curb_anchor = true;  ///< false: the odometer model alone places the nodes
  bool json = false;
  bool progress = true;  ///< on a terminal
  int threads = 2;
  bool whole_frames = false;  ///< render whole frames, not only the pixels perception reads
  double max_time = 900.0;
};

/// Exit code as RunCli's.
int RunLearn(const LearnArgs& args, std::ostream& out, std::ostream& err);

}  // namespace omniguide::app
