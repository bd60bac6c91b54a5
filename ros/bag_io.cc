#include "bag_io.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>

#include <functional>
#include <set>

#include "conversions.h"

namespace omniguide::ros_adapter {

Expected<BagRun> ReadBagRun(
    const std::string& path, const std::string& inputs_topic, const std::string& image_topic,
    const std::function<std::vector<std::pair<std::uint32_t, std::uint32_t>>(
        const std::vector<std::string>&)>& wanted) {
  BagRun run;
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    {
      rosbag::View view(bag, rosbag::TopicQuery(inputs_topic));
      for (const rosbag::MessageInstance& m : view) {
        const std_msgs::String::ConstPtr s = m.instantiate<std_msgs::String>();
        if (!s) return Error::InvalidInput(path + ": " + inputs_topic + " is not std_msgs/String");
        run.inputs.push_back(s->data);
      }
    }
    if (run.inputs.empty()) {
      return Error::InvalidInput(path + ": no messages on " + inputs_topic +
                                 " (record it with the image topic: docs/robot.md)");
    }
    const auto stamps = wanted(run.inputs);
    const std::set<std::pair<std::uint32_t, std::uint32_t>> need(stamps.begin(), stamps.end());
    rosbag::View view(bag, rosbag::TopicQuery(image_topic));
    for (const rosbag::MessageInstance& m : view) {
      const sensor_msgs::Image::ConstPtr image = m.instantiate<sensor_msgs::Image>();
      if (!image)
        return Error::InvalidInput(path + ": " + image_topic + " is not sensor_msgs/Image");
      ++run.images_in_bag;
      const std::pair<std::uint32_t, std::uint32_t> key{image->header.stamp.sec,
                                                        image->header.stamp.nsec};
      if (!need.count(key)) continue;
      Expected<cv::Mat> bgr = FrameFromImage(*image);
      if (!bgr) return Error::InvalidInput(path + ": " + image_topic + ": " + bgr.error().message);
      run.frames[key] = std::move(*bgr);
    }
    for (const auto& key : need) {
      if (!run.frames.count(key)) {
        return Error::InvalidInput(path + ": the frame stamped " + std::to_string(key.first) + "." +
                                   std::to_string(key.second) + " that the run used is not on " +
                                   image_topic + " (" + std::to_string(run.images_in_bag) +
                                   " frames in the bag; was the recorder late or dropping?)");
      }
    }
  } catch (const std::exception& e) {
    return Error::InvalidInput(path + ": not a readable bag (" + e.what() + ")");
  }
  return run;
}

}  // namespace omniguide::ros_adapter
