// `omniguide replay --bag run.bag`: a teach (or guide) run through ROS re-run offline from its
// bag. The bag holds the node's ~inputs (every answer the mission got from the
// robot, call by call, and the run's parameters) and the camera's frames; the replay gives
// the same mission those answers again, perception running on the recorded frames, and
// writes the map (and figures) the live run made. The mission is deterministic in its
// inputs, so the nodes come out bit for bit; the replay checks that each call it is asked
// matches the one recorded, and fails where they part.
#pragma once

#include <ostream>
#include <string>

namespace omniguide::ros_adapter {

struct ReplayArgs {
  std::string bag;
  std::string out;            ///< map.json to write (teach runs)
  std::string figures;        ///< directory for the map figure (empty: none)
  std::string odometer_data;  ///< empty: the shipped table, as the node's default
  std::string inputs_topic = "/omniguide/inputs";
  bool json = false;
};

/// Exit code as the CLI's: 0 done, 2 bad input (bag, topic), 1 the replay diverged or failed.
int RunReplay(const ReplayArgs& args, std::ostream& out, std::ostream& err);

/// Makes `omniguide replay` call RunReplay (the CLI is built without ROS otherwise).
void InstallReplay();

}  // namespace omniguide::ros_adapter
