#include "node_io.h"

#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>
#include <atomic>
#include <csignal>
#include <limits>
#include <mutex>

#include "conversions.h"

namespace omniguide::ros_adapter {
namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

geometry_msgs::Quaternion YawQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

nav_msgs::Path PathMessage(const std::vector<Pose2>& poses) {
  nav_msgs::Path path;
  path.header.frame_id = "odom";
  path.header.stamp = ros::Time::now();
  for (const Pose2& pose : poses) {
    geometry_msgs::PoseStamped p;
    p.header = path.header;
    p.pose.position.x = pose.x;
    p.pose.position.y = pose.y;
    p.pose.orientation = YawQuaternion(pose.yaw);
    path.poses.push_back(p);
  }
  return path;
}

nav_msgs::Odometry OdometryMessage(const Pose2& pose, const robot::VelocityCommand& velocity,
                                   const ros::Time& stamp, const std::string& frame) {
  nav_msgs::Odometry m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.child_frame_id = "base_link";
  m.pose.pose.position.x = pose.x;
  m.pose.pose.position.y = pose.y;
  m.pose.pose.orientation = YawQuaternion(pose.yaw);
  m.twist.twist.linear.x = velocity.linear;
  m.twist.twist.angular.z = velocity.angular;
  return m;
}

}  // namespace

struct NodeIo::Impl {
  std::unique_ptr<ros::NodeHandle> node, local;
  std::unique_ptr<ros::AsyncSpinner> spinner;
};

// What a ticker's timer callback and the ticker share: the callback runs `tick` under
// `mutex` and not at all once `stopped`, so the ticker's destructor (which sets it under
// the same mutex) waits for a tick in progress and none follows. The callback holds its own
// reference: the timer may outlive the ticker until roscpp lets go of it.
struct TickerState {
  std::mutex mutex;
  bool stopped = false;
  std::function<void()> tick;
};

struct NodeIo::Ticker::Impl {
  std::shared_ptr<TickerState> state;
  ros::SteadyTimer timer;
};

NodeIo::Ticker::Ticker(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NodeIo::Ticker::Ticker(Ticker&&) noexcept = default;
NodeIo::Ticker::~Ticker() {
  if (!impl_) return;  // moved from
  impl_->timer.stop();
  std::lock_guard<std::mutex> lock(impl_->state->mutex);
  impl_->state->stopped = true;
  impl_->state->tick = nullptr;  // what it captured may be destroyed next
}

NodeIo::NodeIo(int argc, char** argv, const std::string& name, int threads)
    : impl_(std::make_unique<Impl>()) {
  ros::init(argc, argv, name, ros::init_options::NoSigintHandler);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  impl_->node = std::make_unique<ros::NodeHandle>();
  impl_->local = std::make_unique<ros::NodeHandle>("~");
  impl_->spinner = std::make_unique<ros::AsyncSpinner>(threads);
  impl_->spinner->start();
}

NodeIo::~NodeIo() {
  impl_->spinner->stop();
  ros::shutdown();
}

std::string NodeIo::Param(const std::string& name, const std::string& fallback) const {
  std::string v;
  impl_->local->param<std::string>(name, v, fallback);
  return v;
}
double NodeIo::Param(const std::string& name, double fallback) const {
  double v;
  impl_->local->param<double>(name, v, fallback);
  return v;
}
int NodeIo::Param(const std::string& name, int fallback) const {
  int v;
  impl_->local->param<int>(name, v, fallback);
  return v;
}
bool NodeIo::Param(const std::string& name, bool fallback) const {
  bool v;
  impl_->local->param<bool>(name, v, fallback);
  return v;
}

RobotTopics NodeIo::Topics(const RobotTopics& defaults) const {
  RobotTopics t;
  t.image = Param("image_topic", defaults.image);
  t.odometry = Param("odometry_topic", defaults.odometry);
  t.sonar = Param("sonar_topic", defaults.sonar);
  t.cmd_vel = Param("cmd_vel_topic", defaults.cmd_vel);
  t.exposure = Param("exposure_topic", defaults.exposure);
  return t;
}

bool NodeIo::ok() const { return ros::ok() && !g_stop; }
bool NodeIo::stop_requested() { return g_stop; }
double NodeIo::now() const { return ros::Time::now().toSec(); }
double NodeIo::wall_now() const { return ros::WallTime::now().toSec(); }
void NodeIo::Info(const std::string& line) const { ROS_INFO("%s", line.c_str()); }
void NodeIo::Warn(const std::string& line) const { ROS_WARN("%s", line.c_str()); }
void NodeIo::Error(const std::string& line) const { ROS_ERROR("%s", line.c_str()); }

NodeIo::Ticker NodeIo::EveryWall(double period, std::function<void()> tick) {
  auto state = std::make_shared<TickerState>();
  state->tick = std::move(tick);
  auto impl = std::make_unique<Ticker::Impl>();
  impl->state = state;
  impl->timer = impl_->node->createSteadyTimer(ros::WallDuration(period),
                                               [state](const ros::SteadyTimerEvent&) {
                                                 std::lock_guard<std::mutex> lock(state->mutex);
                                                 if (!state->stopped) state->tick();
                                               });
  return Ticker(std::move(impl));
}

// ---- omniguide_ros ------------------------------------------------------------------------

struct GuideNodeOutputs::Impl {
  ros::Publisher state, guide_line, obstacles, taught, path;
  tf2_ros::StaticTransformBroadcaster mount;
};

GuideNodeOutputs::GuideNodeOutputs(NodeIo& io) : impl_(std::make_unique<Impl>()) {
  ros::NodeHandle& local = *io.impl_->local;
  impl_->state = local.advertise<std_msgs::String>("state", 10);
  impl_->guide_line = local.advertise<visualization_msgs::Marker>("guide_line", 2);
  impl_->obstacles = local.advertise<visualization_msgs::MarkerArray>("obstacles", 2);
  impl_->taught = local.advertise<nav_msgs::Path>("taught_path", 1, /*latch=*/true);
  impl_->path = local.advertise<nav_msgs::Path>("path", 1, /*latch=*/true);
}

GuideNodeOutputs::~GuideNodeOutputs() = default;

void GuideNodeOutputs::State(const std::string& json) {
  std_msgs::String m;
  m.data = json;
  impl_->state.publish(m);
}

void GuideNodeOutputs::GuideLine(bool found, double gamma, double distance, CurbSide curb_side) {
  visualization_msgs::Marker m;
  m.header.frame_id = "base_link";
  m.header.stamp = ros::Time::now();
  m.ns = "guide_line";
  m.type = visualization_msgs::Marker::LINE_STRIP;
  m.action = found ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
  m.scale.x = 0.03;
  m.color.r = 0.9f;
  m.color.g = 0.3f;
  m.color.b = 0.2f;
  m.color.a = 1.0f;
  m.pose.orientation.w = 1.0;
  if (found) {
    // The curb's edge: direction γ from the heading, d from the axle on the curb's side.
    const double side = -SideSign(curb_side);
    const double ax = std::cos(gamma), ay = std::sin(gamma);
    const double fx = -side * distance * ay, fy = side * distance * ax;
    for (const double s : {-1.0, 3.0}) {
      geometry_msgs::Point p;
      p.x = fx + s * ax;
      p.y = fy + s * ay;
      m.points.push_back(p);
    }
  }
  impl_->guide_line.publish(m);
}

void GuideNodeOutputs::Obstacles(const std::vector<ObstacleBox>& boxes) {
  visualization_msgs::MarkerArray array;
  visualization_msgs::Marker clear;
  clear.header.frame_id = "base_link";
  clear.action = visualization_msgs::Marker::DELETEALL;
  array.markers.push_back(clear);
  int id = 0;
  for (const ObstacleBox& b : boxes) {
    visualization_msgs::Marker box;
    box.header.frame_id = "base_link";
    box.header.stamp = ros::Time::now();
    box.ns = "obstacles";
    box.id = id++;
    box.type = visualization_msgs::Marker::CUBE;
    const double depth = std::max(b.depth, 0.05), height = std::max(b.height, 0.02);
    box.pose.position.x = b.nearest + 0.5 * depth;
    box.pose.position.y = 0.5 * (b.y_left + b.y_right);
    box.pose.position.z = 0.5 * height;
    box.pose.orientation.w = 1.0;
    box.scale.x = depth;
    box.scale.y = std::max(b.y_left - b.y_right, 0.02);
    box.scale.z = height;
    box.color.r = b.blocking ? 1.0f : 0.3f;
    box.color.g = b.blocking ? 0.2f : 0.8f;
    box.color.b = 0.2f;
    box.color.a = 0.6f;
    array.markers.push_back(box);
  }
  impl_->obstacles.publish(array);
}

void GuideNodeOutputs::TaughtPath(const std::vector<Pose2>& poses) {
  impl_->taught.publish(PathMessage(poses));
}
void GuideNodeOutputs::Path(const std::vector<Pose2>& poses) {
  impl_->path.publish(PathMessage(poses));
}

void GuideNodeOutputs::Mount(const Pose3& T_base_cam) {
  geometry_msgs::TransformStamped mount;
  mount.header.stamp = ros::Time::now();
  mount.header.frame_id = "base_link";
  mount.child_frame_id = "omni_camera";
  mount.transform.translation.x = T_base_cam.translation().x();
  mount.transform.translation.y = T_base_cam.translation().y();
  mount.transform.translation.z = T_base_cam.translation().z();
  const Eigen::Quaterniond q(T_base_cam.linear());
  mount.transform.rotation.x = q.x();
  mount.transform.rotation.y = q.y();
  mount.transform.rotation.z = q.z();
  mount.transform.rotation.w = q.w();
  impl_->mount.sendTransform(mount);
}

// ---- omniguide_sim_ros --------------------------------------------------------------------

struct SimOutputs::Impl {
  bool wall_stamps = false;
  ros::Publisher clock, image, odometry, sonar, truth, person;
  ros::Subscriber cmd_vel, exposure, requests;
  mutable std::mutex mutex;
  double sim_now = 0.0;
  Twist twist;
  ClockRequests requests_received;
  std::optional<double> exposure_request;
  ros::Time Stamp(double t) const {
    return wall_stamps ? ros::Time(ros::WallTime::now().toSec()) : ros::Time(1.0 + t);
  }
};

SimOutputs::SimOutputs(NodeIo& io, const RobotTopics& topics, bool wall_stamps,
                       const std::string& request_topic)
    : impl_(std::make_unique<Impl>()) {
  ros::NodeHandle& node = *io.impl_->node;
  impl_->wall_stamps = wall_stamps;
  impl_->clock = node.advertise<rosgraph_msgs::Clock>("/clock", 10);
  impl_->image = node.advertise<sensor_msgs::Image>(topics.image, 1);
  impl_->odometry = node.advertise<nav_msgs::Odometry>(topics.odometry, 10);
  impl_->sonar = node.advertise<sensor_msgs::PointCloud>(topics.sonar, 10);
  impl_->truth = node.advertise<nav_msgs::Odometry>("/sim/true_pose", 10);
  impl_->person = node.advertise<geometry_msgs::PointStamped>("/sim/person", 10);
  Impl* impl = impl_.get();
  impl_->cmd_vel = node.subscribe<geometry_msgs::Twist>(
      topics.cmd_vel, 10,
      [impl](const geometry_msgs::TwistConstPtr& m) {
        std::lock_guard<std::mutex> lock(impl->mutex);
        impl->twist.command.linear = m->linear.x;
        impl->twist.command.angular = m->angular.z;
        impl->twist.received = impl->sim_now;
        ++impl->twist.count;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  impl_->exposure = node.subscribe<std_msgs::Float64>(
      topics.exposure, 10, [impl](const std_msgs::Float64ConstPtr& m) {
        std::lock_guard<std::mutex> lock(impl->mutex);
        impl->exposure_request = m->data;
      });
  if (!request_topic.empty()) {
    // Only the newest matters, but every one is counted: deep enough that none is dropped.
    impl_->requests = node.subscribe<std_msgs::String>(
        request_topic, 100,
        [impl](const std_msgs::StringConstPtr& m) {
          std::lock_guard<std::mutex> lock(impl->mutex);
          ++impl->requests_received.count;
          impl->requests_received.json = m->data;
        },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  }
}

std::uint64_t SimOutputs::StampNs(double t) const { return impl_->Stamp(t).toNSec(); }

SimOutputs::ClockRequests SimOutputs::LatestRequest() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->requests_received;
}

SimOutputs::~SimOutputs() = default;

void SimOutputs::Clock(double t) {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->sim_now = t;
  }
  if (impl_->wall_stamps) return;
  rosgraph_msgs::Clock clock;
  clock.clock = impl_->Stamp(t);
  impl_->clock.publish(clock);
}

void SimOutputs::Image(const cv::Mat& bgr, double t, int sequence) {
  sensor_msgs::Image image = ImageFromFrame(bgr);
  image.header.stamp = impl_->Stamp(t);
  image.header.frame_id = "omni_camera";
  image.header.seq = static_cast<std::uint32_t>(sequence);
  impl_->image.publish(image);
}

void SimOutputs::Odometry(const Pose2& pose, const robot::VelocityCommand& velocity, double t) {
  impl_->odometry.publish(OdometryMessage(pose, velocity, impl_->Stamp(t), "odom"));
}

void SimOutputs::Sonar(const robot::SonarScan& scan, double t, double max_range) {
  sensor_msgs::PointCloud cloud = CloudFromSonar(scan, t, max_range);
  cloud.header.stamp = impl_->Stamp(t);
  cloud.header.frame_id = "base_link";
  impl_->sonar.publish(cloud);
}

void SimOutputs::SonarGarbage(const robot::SonarScan& scan, double t, double max_range, int kind) {
  sensor_msgs::PointCloud cloud = CloudFromSonar(scan, t, max_range);
  cloud.header.stamp = impl_->Stamp(t);
  cloud.header.frame_id = "base_link";
  switch (kind % 3) {
    case 0:
      cloud.points[4].x = std::numeric_limits<float>::quiet_NaN();
      break;
    case 1: {
      // Transducer 11 (rear) reading -0.5 m: its point half a metre in front of the robot's
      // rear, behind the transducer.
      const auto& mount = robot::PioneerSonarRing()[11];
      cloud.points[11].x =
          static_cast<float>(mount.position_base.x() - 0.5 * std::cos(mount.heading));
      cloud.points[11].y =
          static_cast<float>(mount.position_base.y() - 0.5 * std::sin(mount.heading));
      break;
    }
    default:
      cloud.header.stamp = impl_->Stamp(t - 1.0);
      break;
  }
  impl_->sonar.publish(cloud);
}

void SimOutputs::Truth(const Pose2& pose, const std::optional<Eigen::Vector2d>& person, double t) {
  impl_->truth.publish(OdometryMessage(pose, {}, impl_->Stamp(t), "world"));
  if (person) {
    geometry_msgs::PointStamped p;
    p.header.stamp = impl_->Stamp(t);
    p.header.frame_id = "world";
    p.point.x = person->x();
    p.point.y = person->y();
    impl_->person.publish(p);
  }
}

SimOutputs::Twist SimOutputs::LatestTwist() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->twist;
}

std::optional<double> SimOutputs::TakeExposure() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::optional<double> request = impl_->exposure_request;
  impl_->exposure_request.reset();
  return request;
}

}  // namespace omniguide::ros_adapter
