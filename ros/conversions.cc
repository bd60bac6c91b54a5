#include "conversions.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace omniguide::ros_adapter {
namespace {

bool Finite(double v) { return std::isfinite(v); }

const sensor_msgs::ChannelFloat32* Channel(const sensor_msgs::PointCloud& cloud,
                                           const std::string& name) {
  for (const sensor_msgs::ChannelFloat32& c : cloud.channels) {
    if (c.name == name && c.values.size() == cloud.points.size()) return &c;
  }
  return nullptr;
}

}  // namespace

Expected<double> YawOf(const geometry_msgs::Quaternion& q) {
  if (!Finite(q.x) || !Finite(q.y) || !Finite(q.z) || !Finite(q.w)) {
    return Error::InvalidInput("orientation is not finite");
  }
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  // A unit quaternion, to float precision (some drivers publish floats).
  if (std::abs(norm - 1.0) > 1e-3) {
    return Error::InvalidInput("orientation is not a unit quaternion (norm " +
                               std::to_string(norm) + ")");
  }
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

Expected<robot::Odometry> OdometryFromMessage(const nav_msgs::Odometry& message, double stamp,
                                              const std::optional<robot::Odometry>& previous) {
  const geometry_msgs::Point& p = message.pose.pose.position;
  if (!Finite(p.x) || !Finite(p.y)) return Error::InvalidInput("odometry position is not finite");
  Expected<double> yaw = YawOf(message.pose.pose.orientation);
  if (!yaw) return Error::InvalidInput("odometry " + yaw.error().message);
  const double v = message.twist.twist.linear.x, w = message.twist.twist.angular.z;
  if (!Finite(v) || !Finite(w)) return Error::InvalidInput("odometry velocity is not finite");
  if (!Finite(stamp)) return Error::InvalidInput("odometry stamp is not finite");
  robot::Odometry odometry;
  odometry.stamp = stamp;
  odometry.pose = Pose2{p.x, p.y, *yaw};
  odometry.velocity.linear = v;
  odometry.velocity.angular = w;
  if (previous) {
    odometry.distance =
        previous->distance + (odometry.pose.translation() - previous->pose.translation()).norm();
  }
  return odometry;
}

SonarConversion SonarFromCloud(const sensor_msgs::PointCloud& cloud, double stamp,
                               double max_range) {
  SonarConversion out;
  const auto& ring = robot::PioneerSonarRing();
  const sensor_msgs::ChannelFloat32* ids = Channel(cloud, "transducer");
  const sensor_msgs::ChannelFloat32* offsets = Channel(cloud, "stamp_offset");
  const auto reject = [&](const std::string& why) {
    if (out.rejected++ == 0) out.first_rejection = why;
  };
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector2d point(cloud.points[i].x, cloud.points[i].y);
    if (!point.allFinite()) {
      reject("point " + std::to_string(i) + " is not finite");
      continue;
    }
    int which = -1;
    if (ids) {
      const double id = ids->values[i];
      if (!(id >= 0.0 && id < robot::kSonarCount && id == std::floor(id))) {
        reject("point " + std::to_string(i) + " names no transducer");
        continue;
      }
      which = static_cast<int>(id);
    } else {
      // The transducer whose axis passes nearest the point, with the point in front of it.
      double best = 1e9;
      for (int k = 0; k < robot::kSonarCount; ++k) {
        const Eigen::Vector2d axis(std::cos(ring[k].heading), std::sin(ring[k].heading));
        const Eigen::Vector2d from = point - ring[k].position_base;
        const double along = from.dot(axis);
        if (along <= 0.0) continue;
        const double off = std::abs(axis.x() * from.y() - axis.y() * from.x());
        if (off < best) {
          best = off;
          which = k;
        }
      }
      // Farther off every axis than a reading can be (a 5 m echo within its ±10° cone).
      if (which < 0 || best > max_range * std::sin(10.0 * M_PI / 180.0) + 0.05) {
        reject("point " + std::to_string(i) + " lies on no transducer's axis");
        continue;
      }
    }
    const Eigen::Vector2d axis(std::cos(ring[which].heading), std::sin(ring[which].heading));
    const double range = (point - ring[which].position_base).norm();
    if (!(range > 0.0) || (point - ring[which].position_base).dot(axis) <= 0.0) {
      reject("point " + std::to_string(i) + " is not in front of transducer " +
             std::to_string(which) + " (a negative or zero range)");
      continue;
    }
    double reading_stamp = stamp;
    if (offsets) {
      const double offset = offsets->values[i];
      if (!Finite(offset) || offset > 0.0) {
        reject("point " + std::to_string(i) + " has a stamp offset that is not <= 0");
        continue;
      }
      reading_stamp += offset;
    }
    out.present[which] = true;
    out.scan.stamps[which] = reading_stamp;
    out.scan.ranges[which] =
        range >= max_range - 1e-3 ? std::nullopt : std::optional<double>(range);
  }
  return out;
}

sensor_msgs::PointCloud CloudFromSonar(const robot::SonarScan& scan, double stamp,
                                       double max_range) {
  sensor_msgs::PointCloud cloud;
  cloud.channels.resize(2);
  cloud.channels[0].name = "transducer";
  cloud.channels[1].name = "stamp_offset";
  const auto& ring = robot::PioneerSonarRing();
  for (int k = 0; k < robot::kSonarCount; ++k) {
    const double range = scan.ranges[k].value_or(max_range);
    const Eigen::Vector2d at =
        ring[k].position_base +
        range * Eigen::Vector2d(std::cos(ring[k].heading), std::sin(ring[k].heading));
    geometry_msgs::Point32 p;
    p.x = static_cast<float>(at.x());
    p.y = static_cast<float>(at.y());
    p.z = 0.0f;
    cloud.points.push_back(p);
    cloud.channels[0].values.push_back(static_cast<float>(k));
    cloud.channels[1].values.push_back(static_cast<float>(std::min(0.0, scan.stamps[k] - stamp)));
  }
  return cloud;
}

Expected<cv::Mat> FrameFromImage(const sensor_msgs::Image& image) {
  int channels = 0;
  if (image.encoding == "bgr8" || image.encoding == "rgb8") {
    channels = 3;
  } else if (image.encoding == "mono8") {
    channels = 1;
  } else {
    return Error::InvalidInput("image encoding '" + image.encoding +
                               "' (bgr8, rgb8 or mono8 expected)");
  }
  // In 64 bits: width × channels wraps in 32 (width 1431655766 × 3 is 2), which let a 2-byte
  // message through as a frame 1.4 billion pixels wide. cv::Mat sizes are ints.
  const std::uint64_t row_bytes = std::uint64_t{image.width} * static_cast<std::uint64_t>(channels);
  constexpr std::uint64_t kMaxSide = std::numeric_limits<int>::max();
  if (image.width == 0 || image.height == 0 || image.width > kMaxSide || image.height > kMaxSide ||
      image.step < row_bytes || image.data.size() < std::uint64_t{image.step} * image.height) {
    return Error::InvalidInput("image of " + std::to_string(image.width) + "x" +
                               std::to_string(image.height) + " with step " +
                               std::to_string(image.step) + " holds " +
                               std::to_string(image.data.size()) + " bytes");
  }
  const cv::Mat view(static_cast<int>(image.height), static_cast<int>(image.width),
                     channels == 3 ? CV_8UC3 : CV_8UC1,
                     const_cast<std::uint8_t*>(image.data.data()), image.step);
  cv::Mat bgr;
  if (image.encoding == "bgr8") {
    bgr = view.clone();
  } else if (image.encoding == "rgb8") {
    cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  } else {
    cv::cvtColor(view, bgr, cv::COLOR_GRAY2BGR);
  }
  return bgr;
}

sensor_msgs::Image ImageFromFrame(const cv::Mat& bgr) {
  sensor_msgs::Image image;
  image.encoding = "bgr8";
  image.width = static_cast<std::uint32_t>(bgr.cols);
  image.height = static_cast<std::uint32_t>(bgr.rows);
  image.step = static_cast<std::uint32_t>(bgr.cols * 3);
  image.is_bigendian = 0;
  image.data.resize(static_cast<std::size_t>(image.step) * image.height);
  for (int r = 0; r < bgr.rows; ++r) {
    std::memcpy(image.data.data() + static_cast<std::size_t>(r) * image.step, bgr.ptr(r),
                image.step);
  }
  return image;
}

geometry_msgs::Twist TwistFromCommand(const robot::VelocityCommand& command) {
  geometry_msgs::Twist twist;
  if (!command.emergency_stop) {
    twist.linear.x = command.linear;
    twist.angular.z = command.angular;
  }
  return twist;
}

}  // namespace omniguide::ros_adapter
