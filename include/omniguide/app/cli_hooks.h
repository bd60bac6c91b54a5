// Verbs whose work lives outside the library (docs/design.md: the core never includes ROS): the
// CLI parses their flags, an adapter built beside it does the work. `omniguide replay` is
// the ROS adapter's (ros/replay.cc); an omniguide built without ROS says so.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace omniguide::app {

struct ReplayRequest {
  std::string bag;
  std::string out;
  std::string figures;
  std::string odometer_data;
  std::string inputs_topic;  ///< empty: the adapter's default (/omniguide/inputs)
  bool json = false;
};
using ReplayHandler =
    std::function<int(const ReplayRequest&, std::ostream& out, std::ostream& err)>;

/// Set by the ROS adapter's InstallReplay (main.cc of a ROS build).
void SetReplayHandler(ReplayHandler handler);
const ReplayHandler& GetReplayHandler();

}  // namespace omniguide::app
