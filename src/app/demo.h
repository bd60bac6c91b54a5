// `omniguide demo`: teach a route, plan it, then guide a person along the map just made (with
// another noise seed), writing the map, both summaries and all figures into one directory.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

namespace omniguide::app {

struct DemoArgs {
  std::string world_path;
  std::string out;                    ///< directory
  std::optional<std::uint64_t> seed;  ///< the teach run's (default: the world's); guide uses +100
  int threads = 2;
  bool whole_frames = false;  ///< render whole frames, not only the pixels perception reads
  bool json = false;
  bool progress = true;
};

int RunDemo(const DemoArgs& args, std::ostream& out, std::ostream& err);

}  // namespace omniguide::app
