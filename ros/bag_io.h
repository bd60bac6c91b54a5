// Reading a run's bag back (issue 13's replay), behind a header without ROS in it (see
// robot_handle.h for why): the node's ~inputs log, in order, and the frames it names.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::ros_adapter {

struct BagRun {
  std::vector<std::string> inputs;  ///< the JSON objects on the inputs topic, in bag order
  /// The frames on the image topic, by header stamp (sec, nsec): only those `wanted` says.
  std::map<std::pair<std::uint32_t, std::uint32_t>, cv::Mat> frames;
  int images_in_bag = 0;
};

/// Reads `inputs_topic` from the bag, then the frames on `image_topic` whose stamps
/// `wanted(inputs)` returns. Fails naming the bag and what is missing.
Expected<BagRun> ReadBagRun(
    const std::string& path, const std::string& inputs_topic, const std::string& image_topic,
    const std::function<std::vector<std::pair<std::uint32_t, std::uint32_t>>(
        const std::vector<std::string>&)>& wanted);

}  // namespace omniguide::ros_adapter
