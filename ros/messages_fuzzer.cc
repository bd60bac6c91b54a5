// The ROS node's message decoding: the bytes choose one of the three messages the
// node subscribes to (sensor_msgs/Image, sensor_msgs/PointCloud, nav_msgs/Odometry), fill
// every field conversions.cc reads (sizes that disagree with the data, NaN and infinite
// values, any encoding), and hand it to the conversion the node's callback calls. C++17, as
// everything that includes ROS message headers (ros/CMakeLists.txt).
#include <cstdint>
#include <cstring>
#include <string>

#include "conversions.h"

namespace {

/// Reads fields off the fuzzer's bytes; once they run out every read gives zero.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  template <typename T>
  T Take() {
    T value{};
    const std::size_t n = std::min(sizeof(T), size_ - offset_);
    std::memcpy(&value, data_ + offset_, n);
    offset_ += n;
    return value;
  }
  /// Up to `max` bytes as a length-prefixed blob.
  std::string Blob(std::size_t max) {
    const std::size_t n = std::min<std::size_t>({Take<std::uint16_t>(), max, size_ - offset_});
    std::string out(reinterpret_cast<const char*>(data_ + offset_), n);
    offset_ += n;
    return out;
  }
  std::size_t left() const { return size_ - offset_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t offset_ = 0;
};

std::string Encoding(Bytes& in) {
  static const char* const kKnown[] = {"bgr8", "rgb8", "mono8", "bgra8", "16UC1", ""};
  const std::uint8_t pick = in.Take<std::uint8_t>();
  if (pick < 240) return kKnown[pick % 6];
  return in.Blob(16);
}

void Image(Bytes& in) {
  sensor_msgs::Image image;
  image.encoding = Encoding(in);
  // Sizes from the full 32-bit range half the time, small ones (that can match the data) else.
  const bool wide = in.Take<std::uint8_t>() & 1;
  image.width = wide ? in.Take<std::uint32_t>() : in.Take<std::uint8_t>();
  image.height = wide ? in.Take<std::uint32_t>() : in.Take<std::uint8_t>();
  image.step = wide ? in.Take<std::uint32_t>() : in.Take<std::uint16_t>();
  const std::string data = in.Blob(1 << 16);
  image.data.assign(data.begin(), data.end());
  (void)omniguide::ros_adapter::FrameFromImage(image);
}

void Cloud(Bytes& in) {
  sensor_msgs::PointCloud cloud;
  const std::size_t points = in.Take<std::uint8_t>() % 40;
  for (std::size_t i = 0; i < points; ++i) {
    geometry_msgs::Point32 p;
    p.x = in.Take<float>();
    p.y = in.Take<float>();
    p.z = in.Take<float>();
    cloud.points.push_back(p);
  }
  const std::size_t channels = in.Take<std::uint8_t>() % 4;
  for (std::size_t c = 0; c < channels; ++c) {
    sensor_msgs::ChannelFloat32 channel;
    static const char* const kNames[] = {"transducer", "stamp_offset", "intensity"};
    const std::uint8_t pick = in.Take<std::uint8_t>();
    channel.name = pick < 250 ? kNames[pick % 3] : in.Blob(16);
    const std::size_t values = in.Take<std::uint8_t>() % 2 ? points : in.Take<std::uint8_t>() % 40;
    for (std::size_t v = 0; v < values; ++v) channel.values.push_back(in.Take<float>());
    cloud.channels.push_back(channel);
  }
  const double stamp = in.Take<double>();
  const double max_range = in.Take<std::uint8_t>() % 2 ? 5.0 : in.Take<double>();
  (void)omniguide::ros_adapter::SonarFromCloud(cloud, stamp, max_range);
}

void Odometry(Bytes& in) {
  nav_msgs::Odometry message;
  message.pose.pose.position.x = in.Take<double>();
  message.pose.pose.position.y = in.Take<double>();
  message.pose.pose.orientation.z = in.Take<double>();
  message.pose.pose.orientation.w = in.Take<double>();
  if (in.Take<std::uint8_t>() & 1) {
    message.pose.pose.orientation.x = in.Take<double>();
    message.pose.pose.orientation.y = in.Take<double>();
  }
  message.twist.twist.linear.x = in.Take<double>();
  message.twist.twist.angular.z = in.Take<double>();
  std::optional<omniguide::robot::Odometry> previous;
  if (in.Take<std::uint8_t>() & 1) {
    omniguide::robot::Odometry p;
    p.pose = omniguide::Pose2{in.Take<double>(), in.Take<double>(), in.Take<double>()};
    p.distance = in.Take<double>();
    previous = p;
  }
  (void)omniguide::ros_adapter::OdometryFromMessage(message, in.Take<double>(), previous);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  switch (in.Take<std::uint8_t>() % 3) {
    case 0:
      Image(in);
      break;
    case 1:
      Cloud(in);
      break;
    default:
      Odometry(in);
      break;
  }
  return 0;
}
