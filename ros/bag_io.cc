#include "bag_io.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>

#include <set>

#include "conversions.h"

namespace omniguide::ros_adapter {

Expected<std::vector<std::string>> ReadBagStrings(const std::string& path,
                                                  const std::string& topic) {
  std::vector<std::string> strings;
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& m : view) {
      const std_msgs::String::ConstPtr s = m.instantiate<std_msgs::String>();
      if (!s) return Error::InvalidInput(path + ": " + topic + " is not std_msgs/String");
      strings.push_back(s->data);
    }
  } catch (const std::exception& e) {
    return Error::InvalidInput(path + ": not a readable bag (" + e.what() + ")");
  }
  if (strings.empty()) {
    return Error::InvalidInput(path + ": no messages on " + topic +
                               " (record it with the image topic: docs/robot.md)");
  }
  return strings;
}

Expected<BagFrames> ReadBagFrames(const std::string& path, const std::string& image_topic,
                                  const std::vector<FrameStamp>& wanted) {
  BagFrames out;
  const std::set<FrameStamp> need(wanted.begin(), wanted.end());
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery(image_topic));
    for (const rosbag::MessageInstance& m : view) {
      const sensor_msgs::Image::ConstPtr image = m.instantiate<sensor_msgs::Image>();
      if (!image) {
        return Error::InvalidInput(path + ": " + image_topic + " is not sensor_msgs/Image");
      }
      ++out.images_in_bag;
      const FrameStamp key{image->header.stamp.sec, image->header.stamp.nsec};
      if (!need.count(key)) continue;
      Expected<cv::Mat> bgr = FrameFromImage(*image);
      if (!bgr) return Error::InvalidInput(path + ": " + image_topic + ": " + bgr.error().message);
      out.frames[key] = std::move(*bgr);
    }
  } catch (const std::exception& e) {
    return Error::InvalidInput(path + ": not a readable bag (" + e.what() + ")");
  }
  for (const FrameStamp& key : need) {
    if (!out.frames.count(key)) {
      return Error::InvalidInput(path + ": the frame stamped " + std::to_string(key.first) + "." +
                                 std::to_string(key.second) + " that the run used is not on " +
                                 image_topic + " (" + std::to_string(out.images_in_bag) +
                                 " frames in the bag; was the recorder late or dropping?)");
    }
  }
  return out;
}

}  // namespace omniguide::ros_adapter
