#include "ros_robot.h"

#include <std_msgs/Float64.h>
#include <std_msgs/String.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <thread>

#include "conversions.h"

namespace omniguide::ros_adapter {

bool RosRobotOptions::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  for (const std::string* topic :
       {&topics.image, &topics.odometry, &topics.sonar, &topics.cmd_vel, &topics.exposure}) {
    if (topic->empty()) return fail("topic names must not be empty");
  }
  if (!(exposure_settle >= 0.0 && exposure_settle < 5.0)) {
    return fail("exposure_settle must be in [0, 5) s");
  }
  if (!(exposure_range.first > 0.0 && exposure_range.second > exposure_range.first)) {
    return fail("exposure range must be 0 < min < max");
  }
  if (!(sonar_max_range > 0.0)) return fail("sonar_max_range must be > 0 m");
  if (!(frame_wait > 0.0 && frame_wait <= 10.0)) return fail("frame_wait must be in (0, 10] s");
  if (!(late_frame >= 0.0 && late_frame <= frame_wait)) {
    return fail("late_frame must be in [0, frame_wait] s");
  }
  return limits.IsValid(error);
}

RosRobot::RosRobot(ros::NodeHandle& node, const RosRobotOptions& options)
    : options_(options), start_(ros::Time::now()) {
  // Only the newest frame matters (a late one is stale): queue 1. Odometry and sonar: a few,
  // so a burst is not lost before the spinner runs.
  image_sub_ = node.subscribe(options_.topics.image, 1, &RosRobot::OnImage, this,
                              ros::TransportHints().tcpNoDelay());
  odometry_sub_ = node.subscribe(options_.topics.odometry, 10, &RosRobot::OnOdometry, this,
                                 ros::TransportHints().tcpNoDelay());
  sonar_sub_ = node.subscribe(options_.topics.sonar, 10, &RosRobot::OnSonar, this,
                              ros::TransportHints().tcpNoDelay());
  cmd_vel_pub_ = node.advertise<geometry_msgs::Twist>(options_.topics.cmd_vel, 1);
  exposure_pub_ = node.advertise<std_msgs::Float64>(options_.topics.exposure, 1, /*latch=*/true);
  if (!options_.clock_request_topic.empty()) {
    ros::NodeHandle local("~");
    // Deep: the simulator must see the newest; each is small. Latched: a request made before
    // the simulator's subscription has connected (the node's first, on a loaded machine)
    // would otherwise be lost, and a simulator holding t = 0 for it would wait while the
    // node waits for time to move.
    clock_request_pub_ =
        local.advertise<std_msgs::String>(options_.clock_request_topic, 100, /*latch=*/true);
  }
  if (!options_.inputs_topic.empty()) {
    ros::NodeHandle local("~");
    // Deep: a recorder must not lose one (the replay follows the calls one by one).
    inputs_pub_ = local.advertise<std_msgs::String>(options_.inputs_topic, 1000);
  }
  last_command_wall_ = std::chrono::steady_clock::now();
  cycle_start_ = start_;
  exposure_history_.emplace_back(ros::Time(0, 1), exposure_);
}

RosRobot::~RosRobot() {
  if (clock_request_pub_) {
    // Nothing waits on ROS time any more: a simulator in lockstep may run free.
    std_msgs::String m;
    m.data = nlohmann::json{{"free", true}, {"seq", ++clock_requests_}}.dump();
    clock_request_pub_.publish(m);
  }
  // ros::Subscriber::shutdown waits for a callback in progress and none runs after it.
  image_sub_.shutdown();
  odometry_sub_.shutdown();
  sonar_sub_.shutdown();
}

void RosRobot::RequestTime(const ros::Time& until, const std::optional<ros::Time>& after_frame) {
  if (!clock_request_pub_) return;
  std_msgs::String m;
  m.data = nlohmann::json{{"until_ns", until.toNSec()},
                          {"after_frame_ns", after_frame ? nlohmann::json(after_frame->toNSec())
                                                         : nlohmann::json(nullptr)},
                          {"twist", {last_twist_.linear, last_twist_.angular}},
                          {"seq", ++clock_requests_}}
               .dump();
  clock_request_pub_.publish(m);
}

void RosRobot::RequestFrameOrTime(const ros::Time& until,
                                  std::optional<ros::Time>& requested_after) {
  // Once per frame seen: a frame that arrived and does not count (too early, or taken before
  // the exposure was set) asks for the next one.
  const ros::Time newest = latest_image_ ? latest_image_->header.stamp : ros::Time();
  if (requested_after && *requested_after >= newest) return;
  requested_after = std::max(newest, returned_stamp_);
  RequestTime(until, requested_after);
}

bool RosRobot::NextFrameIn(const ros::Time& earliest) const {
  return latest_image_ && latest_image_->header.stamp > returned_stamp_ &&
         latest_image_->header.stamp >= earliest;
}

void RosRobot::LogInput(const std::string& json) {
  if (!inputs_pub_) return;
  std_msgs::String m;
  m.data = json;
  inputs_pub_.publish(m);
}

bool RosRobot::WaitForInputSubscriber(double timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (inputs_pub_ && inputs_pub_.getNumSubscribers() == 0) {
    if (!Going() || std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

robot::Time RosRobot::Now() const {
  const robot::Time t = SessionTime(ros::Time::now());
  const_cast<RosRobot*>(this)->LogInput(nlohmann::json{{"c", "now"}, {"t", t}}.dump());
  return t;
}

void RosRobot::OnImage(const sensor_msgs::ImageConstPtr& message) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_image_ = message;
    ++health_.frames;
  }
  arrived_.notify_all();
}

void RosRobot::OnOdometry(const nav_msgs::OdometryConstPtr& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!message->header.stamp.isZero() && message->header.stamp < last_odometry_stamp_) {
    ++health_.refused;
    health_.last_refusal = "odometry: stamp earlier than the previous message's";
    return;
  }
  Expected<robot::Odometry> odometry =
      OdometryFromMessage(*message, SessionTime(message->header.stamp), odometry_);
  if (!odometry) {
    ++health_.refused;
    health_.last_refusal = "odometry: " + odometry.error().message;
    return;
  }
  last_odometry_stamp_ = message->header.stamp;
  odometry_ = *odometry;
  ++health_.odometry;
  arrived_.notify_all();
}

void RosRobot::OnSonar(const sensor_msgs::PointCloudConstPtr& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Garbage (a reading that is not finite or not positive, a stamp out of order) makes the
  // whole ring untrustworthy until a clean message comes: every reading is made older than
  // any sonar age the missions accept, so the supervisor stops the robot in this cycle
  // ("sonar is silent", the refusal in the node's state), and the next clean message
  // restores it.
  const auto distrust = [&](const std::string& why, int count) {
    health_.refused += count;
    health_.last_refusal = "sonar: " + why;
    for (int k = 0; k < robot::kSonarCount; ++k) scan_.stamps[k] = -1e9;
  };
  if (message->header.stamp < last_sonar_stamp_) {
    distrust("stamp earlier than the previous message's", 1);
    return;
  }
  const SonarConversion converted =
      SonarFromCloud(*message, SessionTime(message->header.stamp), options_.sonar_max_range);
  last_sonar_stamp_ = message->header.stamp;
  if (converted.rejected > 0) {
    distrust(converted.first_rejection, converted.rejected);
    return;
  }
  for (int k = 0; k < robot::kSonarCount; ++k) {
    if (!converted.present[k]) continue;
    scan_.ranges[k] = converted.scan.ranges[k];
    scan_.stamps[k] = converted.scan.stamps[k];
  }
  ++health_.sonar;
}

Expected<robot::OmniFrame> RosRobot::Capture() {
  std::unique_lock<std::mutex> lock(mutex_);
  // Right after a cycle's end the cycle has already waited for its frame (Advance): a frame
  // still missing is missing, and the newest frame is taken with the exposure it was taken
  // at (exposure_history_). Otherwise (the calibration's grabs after setting an exposure)
  // the frame must have the exposure just set, a frame period or two away.
  const bool in_cycle = cycle_waited_;
  cycle_waited_ = false;
  const double wait = in_cycle ? 0.0 : options_.frame_wait;
  const ros::Time deadline = ros::Time::now() + ros::Duration(wait);
  // In a cycle any new frame; otherwise one that has the exposure just set.
  const ros::Time ready = in_cycle ? ros::Time(0, 0) : exposure_ready_;
  std::optional<ros::Time> requested_after;
  while (!NextFrameIn(ready)) {
    if (wait > 0.0) RequestFrameOrTime(deadline, requested_after);
    if (!Going()) return Error::Runtime("camera: the node is stopping");
    if (ros::Time::now() >= deadline) {
      return CaptureFailed(
          latest_image_ ? "camera: no new frame on " + options_.topics.image + " for " +
                              std::to_string(wait) + " s (last stamped " +
                              std::to_string(SessionTime(latest_image_->header.stamp)) + " s)"
                        : "camera: no frame on " + options_.topics.image + " yet",
          lock);
    }
    arrived_.wait_for(lock, std::chrono::milliseconds(2));
  }
  const sensor_msgs::ImageConstPtr image = latest_image_;
  returned_stamp_ = image->header.stamp;
  if (!in_cycle) {
    // A capture outside a cycle's wait (the calibration's, the first cycle's) starts the
    // cycle as its frame comes: the first cycle's end is then a cycle after it, not after the
    // robot was made (long past, which would end that cycle at once, without its frame).
    cycle_start_ = ros::Time::now();
    elapsed_ = 0.0;
  }
  // The exposure the frame was taken at: the last one set that was ready by its stamp.
  double exposure = exposure_history_.front().second;
  for (const auto& [ready, value] : exposure_history_) {
    if (ready <= image->header.stamp) exposure = value;
  }
  lock.unlock();
  Expected<cv::Mat> bgr = FrameFromImage(*image);
  if (!bgr) {
    std::unique_lock<std::mutex> relock(mutex_);
    ++health_.refused;
    health_.last_refusal = "camera: " + bgr.error().message;
    return CaptureFailed("camera: " + bgr.error().message, relock);
  }
  const robot::Time stamp = SessionTime(image->header.stamp);
  LogInput(nlohmann::json{{"c", "capture"},
                          {"ok", true},
                          {"sec", image->header.stamp.sec},
                          {"nsec", image->header.stamp.nsec},
                          {"stamp", stamp},
                          {"exposure", exposure}}
               .dump());
  return robot::OmniFrame{stamp, std::move(*bgr), exposure, nullptr};
}

Error RosRobot::CaptureFailed(const std::string& why, std::unique_lock<std::mutex>& lock) {
  lock.unlock();
  LogInput(nlohmann::json{{"c", "capture"}, {"ok", false}, {"error", why}}.dump());
  return Error::Runtime(why);
}

double RosRobot::exposure() const {
  double e;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    e = exposure_;
  }
  const_cast<RosRobot*>(this)->LogInput(nlohmann::json{{"c", "exposure"}, {"v", e}}.dump());
  return e;
}

Status RosRobot::SetExposure(double exposure) {
  const auto [lo, hi] = options_.exposure_range;
  if (!(exposure >= lo && exposure <= hi)) {
    return Error::InvalidInput("exposure " + std::to_string(exposure) + " outside [" +
                               std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  LogInput(nlohmann::json{{"c", "set_exposure"}, {"v", exposure}}.dump());
  std_msgs::Float64 request;
  request.data = exposure;
  exposure_pub_.publish(request);
  std::lock_guard<std::mutex> lock(mutex_);
  exposure_ = exposure;
  exposure_ready_ = ros::Time::now() + ros::Duration(options_.exposure_settle);
  exposure_history_.emplace_back(exposure_ready_, exposure);
  // Only what a frame still to come could have been taken with.
  while (exposure_history_.size() > 2 && exposure_history_[1].first <= returned_stamp_) {
    exposure_history_.pop_front();
  }
  return Status::Ok();
}

Status RosRobot::Command(const robot::VelocityCommand& command) {
  if (!std::isfinite(command.linear) || !std::isfinite(command.angular)) {
    return Error::InvalidInput("velocity command must be finite");
  }
  robot::VelocityCommand clamped = command;
  clamped.linear =
      std::clamp(command.linear, -options_.limits.max_linear, options_.limits.max_linear);
  clamped.angular =
      std::clamp(command.angular, -options_.limits.max_angular, options_.limits.max_angular);
  std::lock_guard<std::mutex> lock(mutex_);
  // Under the lock, so a cycle mark never names a twist not yet published.
  const geometry_msgs::Twist twist = TwistFromCommand(clamped);
  cmd_vel_pub_.publish(twist);
  last_twist_.linear = twist.linear.x;
  last_twist_.angular = twist.angular.z;
  last_command_wall_ = std::chrono::steady_clock::now();
  return Status::Ok();
}

robot::Odometry RosRobot::ReadOdometry() const {
  robot::Odometry o;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (odometry_) {
      o = *odometry_;
    } else {
      // Nothing yet: not finite, so the missions treat it as unusable.
      o.stamp = -1e9;
      o.pose = Pose2{std::nan(""), std::nan(""), std::nan("")};
      o.distance = std::nan("");
    }
  }
  const auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  const_cast<RosRobot*>(this)->LogInput(nlohmann::json{
      {"c", "odometry"},
      {"stamp", o.stamp},
      {"x", number(o.pose.x)},
      {"y", number(o.pose.y)},
      {"yaw", number(o.pose.yaw)},
      {"distance", number(o.distance)},
      {"v", o.velocity.linear},
      {"w", o.velocity.angular}}.dump());
  return o;
}

robot::SonarScan RosRobot::Read() {
  robot::SonarScan scan;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    scan = scan_;
  }
  nlohmann::json ranges = nlohmann::json::array(), stamps = nlohmann::json::array();
  for (int k = 0; k < robot::kSonarCount; ++k) {
    ranges.push_back(scan.ranges[k] ? nlohmann::json(*scan.ranges[k]) : nlohmann::json(nullptr));
    stamps.push_back(scan.stamps[k]);
  }
  LogInput(nlohmann::json{{"c", "sonar"}, {"ranges", ranges}, {"stamps", stamps}}.dump());
  return scan;
}

void RosRobot::Advance(double seconds, double cycle_period) {
  elapsed_ += seconds;
  const ros::Time target = cycle_start_ + ros::Duration(elapsed_);
  if (elapsed_ < cycle_period - 1e-9) {
    // A sub-step (the collision monitor's): plain waiting; the cycle's start stays. In small
    // slices, so an interrupt ends it (ros::Time::sleepUntil waits for a stopped clock).
    {
      std::lock_guard<std::mutex> lock(mutex_);
      RequestTime(target, std::nullopt);
    }
    const ros::WallDuration slice(0.001);
    while (Going() && ros::Time::now() < target) slice.sleep();
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  // The cycle starts with the next frame, as it arrives: it is what the cycle is for, and
  // taking it at once keeps the latency to the processing (a frame that waited for a
  // fixed-rate cycle would be up to a cycle old). The next frame is the first one stamped
  // from half a cycle after the last one captured: stamps against stamps, so a frame's
  // delivery delay (a camera's transport, the simulator's rendering) does not count. (Against
  // the cycle's end, as before, a delay over half a cycle made every frame look early: the
  // cycle waited out late_frame and took it 0.3 s old, one cycle in five in sim time.)
  const ros::Time earliest = returned_stamp_.isZero()
                                 ? ros::Time(0, 0)
                                 : returned_stamp_ + ros::Duration(0.5 * cycle_period);
  const ros::Time latest = target + ros::Duration(options_.late_frame);
  std::optional<ros::Time> requested_after;
  while (Going()) {
    const ros::Time now = ros::Time::now();
    if (NextFrameIn(earliest) || now >= latest) break;
    RequestFrameOrTime(latest, requested_after);  // until the cycle's last moment or a frame
    arrived_.wait_for(lock, std::chrono::milliseconds(1));
  }
  cycle_start_ = ros::Time::now();
  elapsed_ = 0.0;
  cycle_waited_ = true;
}

Status RosRobot::WaitForData(double timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (!(latest_image_ && odometry_)) {
    if (!Going()) return Error::Runtime("the node is stopping");
    if (std::chrono::steady_clock::now() >= deadline) {
      std::string missing;
      if (!latest_image_) missing += " frames on " + options_.topics.image;
      if (!odometry_)
        missing +=
            std::string(missing.empty() ? "" : ",") + " odometry on " + options_.topics.odometry;
      return Error::Runtime("no" + missing + " within " + std::to_string(timeout) +
                            " s: is the robot (or omniguide_sim_ros) running?");
    }
    arrived_.wait_for(lock, std::chrono::milliseconds(10));
  }
  return Status::Ok();
}

double RosRobot::SinceLastCommand() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - last_command_wall_)
      .count();
}

void RosRobot::Interrupt() {
  {
    // Under the mutex, so a waiter between its check and its wait cannot miss the wake-up.
    std::lock_guard<std::mutex> lock(mutex_);
    interrupted_ = true;
  }
  arrived_.notify_all();
}

void RosRobot::PublishStop() {
  std::lock_guard<std::mutex> lock(mutex_);
  cmd_vel_pub_.publish(geometry_msgs::Twist());
  last_twist_ = {};
}

InputHealth RosRobot::health() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return health_;
}

double RosRobot::SinceLastFrameStamp() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (returned_stamp_.isZero()) return std::nan("");
  return (ros::Time::now() - returned_stamp_).toSec();
}

std::unique_ptr<RosRobotHandle> MakeRosRobot(const RosRobotOptions& options) {
  ros::NodeHandle node;
  return std::make_unique<RosRobot>(node, options);
}

}  // namespace omniguide::ros_adapter
