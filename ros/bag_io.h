// Reading a run's bag back, behind a header without ROS in it (see
// robot_handle.h for why): the node's ~inputs log, in order, and the frames it names.
#pragma once

#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::ros_adapter {

/// A frame's header stamp (sec, nsec): how the inputs log names the frames it used.
using FrameStamp = std::pair<std::uint32_t, std::uint32_t>;

/// The std_msgs/String messages on `topic`, in bag order. Fails naming the bag when there are
/// none or they are of another type.
Expected<std::vector<std::string>> ReadBagStrings(const std::string& path,
                                                  const std::string& topic);

struct BagFrames {
  std::map<FrameStamp, cv::Mat> frames;  ///< the wanted ones, by stamp
  int images_in_bag = 0;                 ///< all on the topic
};

/// The frames on `image_topic` stamped as `wanted` says. Fails naming the bag and the first
/// wanted stamp it does not hold.
Expected<BagFrames> ReadBagFrames(const std::string& path, const std::string& image_topic,
                                  const std::vector<FrameStamp>& wanted);

}  // namespace omniguide::ros_adapter
