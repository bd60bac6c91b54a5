// The ROS message conversions on their own (no master): round trips, RosAria's sonar cloud
// without transducer ids, and garbage refused with the reason.
#include "conversions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace omniguide::ros_adapter {
namespace {

geometry_msgs::Quaternion YawQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

TEST(RosConversionsTest, YawRoundTripsAndBadOrientationsAreRefused) {
  for (double yaw = -3.1; yaw <= 3.1; yaw += 0.37) {
    Expected<double> back = YawOf(YawQuaternion(yaw));
    ASSERT_TRUE(back);
    EXPECT_NEAR(*back, yaw, 1e-12);
  }
  geometry_msgs::Quaternion zero;  // all zero: not a rotation
  zero.w = 0.0;
  EXPECT_FALSE(YawOf(zero));
  geometry_msgs::Quaternion nan = YawQuaternion(0.3);
  nan.z = std::nan("");
  const Expected<double> refused = YawOf(nan);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("not finite"), std::string::npos);
}

TEST(RosConversionsTest, OdometryAccumulatesTheDistanceDrivenAndRefusesNaN) {
  nav_msgs::Odometry m;
  m.pose.pose.orientation = YawQuaternion(0.5);
  m.twist.twist.linear.x = 0.4;
  m.twist.twist.angular.z = -0.1;
  Expected<robot::Odometry> first = OdometryFromMessage(m, 1.0, std::nullopt);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->distance, 0.0);
  EXPECT_NEAR(first->pose.yaw, 0.5, 1e-12);
  EXPECT_EQ(first->velocity.linear, 0.4);
  EXPECT_EQ(first->velocity.angular, -0.1);
  m.pose.pose.position.x = 0.3;
  m.pose.pose.position.y = 0.4;
  Expected<robot::Odometry> second = OdometryFromMessage(m, 1.1, *first);
  ASSERT_TRUE(second);
  EXPECT_NEAR(second->distance, 0.5, 1e-12);
  EXPECT_EQ(second->stamp, 1.1);
  m.twist.twist.linear.x = std::nan("");
  const Expected<robot::Odometry> refused = OdometryFromMessage(m, 1.2, *second);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("velocity"), std::string::npos);
}

robot::SonarScan SomeScan(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> range(0.2, 4.8), age(0.0, 0.3);
  robot::SonarScan scan;
  for (int k = 0; k < robot::kSonarCount; ++k) {
    if (k % 5 == 4) continue;  // no echo
    scan.ranges[k] = range(rng);
    scan.stamps[k] = 10.0 - age(rng);
  }
  return scan;
}

TEST(RosConversionsTest, SonarCloudRoundTripsWithAndWithoutTransducerChannels) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const robot::SonarScan scan = SomeScan(seed);
    sensor_msgs::PointCloud cloud = CloudFromSonar(scan, 10.0, 5.0);
    ASSERT_EQ(cloud.points.size(), static_cast<std::size_t>(robot::kSonarCount));
    const SonarConversion with = SonarFromCloud(cloud, 10.0, 5.0);
    EXPECT_EQ(with.rejected, 0) << with.first_rejection;
    // RosAria's own cloud has no channels: the transducer comes from the ring's geometry.
    sensor_msgs::PointCloud plain = cloud;
    plain.channels.clear();
    const SonarConversion without = SonarFromCloud(plain, 10.0, 5.0);
    EXPECT_EQ(without.rejected, 0) << without.first_rejection;
    for (int k = 0; k < robot::kSonarCount; ++k) {
      EXPECT_TRUE(with.present[k]);
      EXPECT_TRUE(without.present[k]) << "transducer " << k << " seed " << seed;
      ASSERT_EQ(with.scan.ranges[k].has_value(), scan.ranges[k].has_value()) << k;
      ASSERT_EQ(without.scan.ranges[k].has_value(), scan.ranges[k].has_value()) << k;
      if (scan.ranges[k]) {
        // Float32 points: a few micrometres.
        EXPECT_NEAR(*with.scan.ranges[k], *scan.ranges[k], 1e-5);
        EXPECT_NEAR(*without.scan.ranges[k], *scan.ranges[k], 1e-5);
        EXPECT_NEAR(with.scan.stamps[k], scan.stamps[k], 1e-6);
      }
      EXPECT_EQ(without.scan.stamps[k], 10.0);  // the message's stamp, without offsets
    }
  }
}

TEST(RosConversionsTest, GarbageSonarPointsAreDroppedWithTheReason) {
  sensor_msgs::PointCloud cloud = CloudFromSonar(SomeScan(3), 10.0, 5.0);
  cloud.points[2].x = std::nanf("");
  cloud.channels[0].values[5] = 17.0f;  // no such transducer
  cloud.channels[1].values[6] = 0.5f;   // stamped in the future
  // A negative range: the point behind transducer 8 (rear, facing back).
  const auto& mount = robot::PioneerSonarRing()[8];
  cloud.points[8].x = static_cast<float>(mount.position_base.x() + 0.5 * std::cos(mount.heading));
  cloud.points[8].y = static_cast<float>(mount.position_base.y() + 0.5 * std::sin(mount.heading));
  cloud.points[8].x -= static_cast<float>(1.0 * std::cos(mount.heading));
  cloud.points[8].y -= static_cast<float>(1.0 * std::sin(mount.heading));
  const SonarConversion c = SonarFromCloud(cloud, 10.0, 5.0);
  EXPECT_EQ(c.rejected, 4);
  EXPECT_FALSE(c.present[8]);
  EXPECT_NE(c.first_rejection.find("point 2 is not finite"), std::string::npos);
  EXPECT_FALSE(c.present[2]);
  EXPECT_FALSE(c.present[6]);
  EXPECT_TRUE(c.present[3]);
  // A point behind every transducer (inside the body) on a cloud without ids.
  sensor_msgs::PointCloud inside;
  geometry_msgs::Point32 p;
  p.x = 0.0f;
  p.y = 0.0f;
  inside.points.push_back(p);
  const SonarConversion d = SonarFromCloud(inside, 10.0, 5.0);
  EXPECT_EQ(d.rejected, 1);
}

TEST(RosConversionsTest, ImagesRoundTripAndBadOnesAreRefused) {
  cv::Mat bgr(7, 5, CV_8UC3);
  cv::randu(bgr, 0, 255);
  const sensor_msgs::Image image = ImageFromFrame(bgr);
  Expected<cv::Mat> back = FrameFromImage(image);
  ASSERT_TRUE(back);
  EXPECT_EQ(cv::norm(*back, bgr, cv::NORM_INF), 0.0);
  sensor_msgs::Image rgb = image;
  rgb.encoding = "rgb8";
  Expected<cv::Mat> swapped = FrameFromImage(rgb);
  ASSERT_TRUE(swapped);
  EXPECT_EQ(swapped->at<cv::Vec3b>(1, 1)[0], bgr.at<cv::Vec3b>(1, 1)[2]);
  sensor_msgs::Image bad = image;
  bad.encoding = "yuv422";
  const Expected<cv::Mat> refused = FrameFromImage(bad);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("yuv422"), std::string::npos);
  sensor_msgs::Image short_data = image;
  short_data.data.resize(10);
  EXPECT_FALSE(FrameFromImage(short_data));
  // width × 3 wraps to 2 in 32 bits: a 2-byte message once passed as a frame 1.4 billion
  // pixels wide (fuzz/regressions/ros_messages/width_times_channels_wraps.bin).
  sensor_msgs::Image wraps;
  wraps.encoding = "bgr8";
  wraps.width = 1431655766;
  wraps.height = 1;
  wraps.step = 2;
  wraps.data = {1, 2};
  EXPECT_FALSE(FrameFromImage(wraps));
}

TEST(RosConversionsTest, AnEmergencyStopIsAZeroTwist) {
  robot::VelocityCommand c;
  c.linear = 0.5;
  c.angular = 0.2;
  EXPECT_EQ(TwistFromCommand(c).linear.x, 0.5);
  EXPECT_EQ(TwistFromCommand(c).angular.z, 0.2);
  c.emergency_stop = true;
  EXPECT_EQ(TwistFromCommand(c).linear.x, 0.0);
  EXPECT_EQ(TwistFromCommand(c).angular.z, 0.0);
}

}  // namespace
}  // namespace omniguide::ros_adapter
