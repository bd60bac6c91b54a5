// omniguide_sim_ros: the built-in simulator as a ROS robot. It publishes what a
// Pioneer 3-DX with RosAria and a camera driver publishes, from a world file, in sim time:
//   /clock                 rosgraph_msgs/Clock, every simulator step (0.01 s)
//   ~image_topic           sensor_msgs/Image bgr8 at ~frame_rate (default /camera/image_raw)
//   ~odometry_topic        nav_msgs/Odometry at ~odometry_rate (default /RosAria/pose)
//   ~sonar_topic           sensor_msgs/PointCloud as RosAria's, with "transducer" and
//                          "stamp_offset" channels (default /RosAria/sonar), every 0.04 s
// and obeys ~cmd_vel_topic (geometry_msgs/Twist, default /RosAria/cmd_vel) with RosAria's
// 600 ms watchdog, and ~exposure_topic (std_msgs/Float64). Ground truth goes on separate
// topics for tests: /sim/true_pose (nav_msgs/Odometry, frame "world"), /sim/person
// (geometry_msgs/PointStamped, guide phase). On shutdown it writes ~truth (JSON): the true path,
// curb contacts and clearance, leaving the sidewalk, and the lateral error on straight curb
// stretches (against ~reference, an earlier run's truth file, when given).
//
// With ~lockstep (as Gazebo's lockstep), sim time runs only as far as the mission node asks on
// ~request_topic (default /omniguide/clock_request): before each wait on ROS time it names the
// time it waits for (or the frame), and the twist it last sent; time stands at that point
// until the node, its cycle done, asks again. What the node decides each cycle then does not
// depend on how loaded the machine is. ~rate caps the pace between holds. Without it, sim time runs
// at ~rate whatever the node does, as a real robot's would (what a latency measurement wants).
//
//   omniguide_sim_ros _world:=config/worlds/straight_short.yaml _phase:=teach _truth:=t.json
#include <fmt/format.h>

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "node_io.h"
#include "omniguide/app/mission_setup.h"
#include "omniguide/core/text_io.h"
#include "omniguide/sim/simulator.h"

namespace omniguide::ros_adapter {
namespace {

using nlohmann::json;

// Faults through ROS: "START,DURATION" in sim s for each; the camera topic silent, the
// odometry topic silent, the sonar topic sending garbage (NaN points, points behind their
// transducer, stamps out of order, in turn).
struct Fault {
  std::string kind;
  double start = 0.0, end = 0.0;
  std::optional<double> stopped, moving;  // sim s: first zero twist after start, first
                                          // non-zero one after end
  // Sim time is a sum of steps: a fault starting on a frame's time must hold at that frame,
  // whatever the sum's rounding (as the frame schedule's own tolerance).
  bool Active(double t) const { return t >= start - 1e-9 && t < end - 1e-9; }
};

// The node's parameters, read and checked (a bad one is exit 2).
struct SimParameters {
  std::string world_path, phase, truth_path;
  double rate = 1.0;  // × real time; 0: as fast as it can
  double frame_rate = 5.0, odometry_rate = 20.0;
  double watchdog = 0.6;  // s, RosAria's
  double max_time = 900.0;
  // Wall-clock stamps and no /clock: for measuring latency in wall time.
  bool wall_stamps = false;
  // Sim time runs only as far as the mission node asks (its clock requests on request_topic):
  // to the time it waits for, or to the frame it waits for. lockstep_timeout: s of wall time
  // a hold may last before the simulator warns and runs on (until the node's next request).
  bool lockstep = false;
  std::string request_topic = "/omniguide/clock_request";
  // Below the node's ~clock_timeout (5 s), so the simulator warns before the node gives up.
  double lockstep_timeout = 2.0;
  // s of wall time sim time stands at 0 waiting for the node's first request (its start-up:
  // loading the map and the calibration, connecting), repeating t = 0's outputs for it.
  double lockstep_start_timeout = 120.0;
  std::vector<Fault> faults;
  std::vector<Eigen::Vector2d> reference;  // a truth file's true_path, the lateral reference
};

Status ReadFaults(NodeIo& io, std::vector<Fault>& faults) {
  for (const std::string kind : {"camera_stop", "odometry_stop", "sonar_garbage"}) {
    const std::string spec = io.Param("fault_" + kind, std::string());
    if (spec.empty()) continue;
    double start = 0.0, duration = 0.0;
    char comma = 0;
    std::istringstream in(spec);
    if (!(in >> start >> comma >> duration) || comma != ',' || !(start >= 0.0) ||
        !(duration > 0.0)) {
      return Error::InvalidInput("~fault_" + kind + " must be START,DURATION (s), not '" + spec +
                                 "'");
    }
    faults.push_back({kind, start, start + duration, std::nullopt, std::nullopt});
  }
  return Status::Ok();
}

Status ReadReference(const std::string& reference_path, std::vector<Eigen::Vector2d>& reference) {
  if (reference_path.empty()) return Status::Ok();
  OMNIGUIDE_ASSIGN_OR_RETURN(const std::string text, ReadFile(reference_path));
  try {
    const json file = json::parse(text);
    for (const json& p : file.at("true_path")) {
      reference.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
    }
    if (reference.size() < 2) throw std::runtime_error("fewer than two true_path points");
  } catch (const std::exception& e) {
    return Error::InvalidInput(reference_path + ": not a truth file of omniguide_sim_ros (" +
                               e.what() + ")");
  }
  return Status::Ok();
}

Expected<SimParameters> ReadSimParameters(NodeIo& io) {
  SimParameters p;
  p.world_path = io.Param("world", std::string());
  if (p.world_path.empty()) {
    return Error::InvalidInput(
        "~world is required (a world.yaml, e.g. config/worlds/straight_short.yaml)");
  }
  p.phase = io.Param("phase", std::string("teach"));
  if (p.phase != "teach" && p.phase != "guide") {
    return Error::InvalidInput("~phase must be teach or guide, not '" + p.phase + "'");
  }
  p.rate = io.Param("rate", p.rate);
  p.frame_rate = io.Param("frame_rate", p.frame_rate);
  p.odometry_rate = io.Param("odometry_rate", p.odometry_rate);
  p.watchdog = io.Param("watchdog", p.watchdog);
  p.max_time = io.Param("max_time", p.max_time);
  p.wall_stamps = io.Param("wall_stamps", false);
  p.lockstep = io.Param("lockstep", false);
  p.request_topic = io.Param("request_topic", p.request_topic);
  p.lockstep_timeout = io.Param("lockstep_timeout", p.lockstep_timeout);
  p.lockstep_start_timeout = io.Param("lockstep_start_timeout", p.lockstep_start_timeout);
  if (p.lockstep && p.wall_stamps) {
    return Error::InvalidInput("~lockstep holds sim time: it needs sim time, not ~wall_stamps");
  }
  if (p.lockstep && (p.request_topic.empty() || !(p.lockstep_timeout > 0.0) ||
                     !(p.lockstep_start_timeout > 0.0))) {
    return Error::InvalidInput(
        "~lockstep needs a ~request_topic, ~lockstep_timeout > 0 s and ~lockstep_start_timeout "
        "> 0 s");
  }
  p.truth_path = io.Param("truth", std::string());
  if (!(p.rate >= 0.0) || !(p.frame_rate > 0.0) || !(p.odometry_rate > 0.0) ||
      !(p.watchdog > 0.0)) {
    return Error::InvalidInput("~rate >= 0, ~frame_rate, ~odometry_rate and ~watchdog > 0");
  }
  if (Status s = ReadFaults(io, p.faults); !s) return s.error();
  if (Status s = ReadReference(io.Param("reference", std::string()), p.reference); !s) {
    return s.error();
  }
  return p;
}

// `seconds` of wall time as a steady_clock span, for deadlines and pacing.
std::chrono::steady_clock::duration WallSpan(double seconds) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(seconds));
}

// Lockstep with the mission node, from its clock requests (RosRobot's ~clock_request): sim time
// runs until the time the node waits for, or until the frame it waits for is published, then
// stands until the node asks for more (after its cycle's command: the request names the last
// twist, which must have arrived too). Sim time stands at 0 until the first request (the node
// starting; see AwaitFirstRequest); after a hold that timed out it runs free until the next
// request, and for good once the node says it waits no more.
class Lockstep {
 public:
  Lockstep(NodeIo& io, SimOutputs& out, double timeout) : io_(io), out_(out), timeout_(timeout) {}

  // Called once a step, after what is due at t was published (`frame_ns`: the stamp of a
  // frame published in this step). Returns true if it held sim time.
  bool Hold(double t, std::optional<std::uint64_t> frame_ns) {
    if (frame_ns) last_frame_ns_ = *frame_ns;
    Observe();
    if (!engaged_ || !Satisfied(t)) return false;
    const auto start = std::chrono::steady_clock::now();
    const auto limit = start + WallSpan(timeout_);
    ++holds_;
    std::uint64_t answered = seen_;
    while (io_.ok()) {
      Observe();
      if (!engaged_) break;
      // A new request the node made, whose twist is here, and which asks past this step.
      if (seen_ > answered && TwistArrived()) {
        if (!Satisfied(t)) break;
        answered = seen_;  // satisfied already (its frame is out): the node asks again
      }
      if (std::chrono::steady_clock::now() >= limit) {
        timed_out_at_ = t;
        io_.Warn(fmt::format(
            "lockstep: no clock request from the mission node at t = {:.2f} s within {:.0f} s "
            "of wall time: time runs free until its next request",
            t, timeout_));
        engaged_ = false;
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    held_wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return true;
  }

  // Holds t = 0 until the node's first request, calling `repeat` every `period` s of wall time
  // meanwhile. Without it a node slow to start (a loaded machine) began its mission at a sim
  // time its load chose, and a fault timed from the start fell into its start-up. `repeat`
  // publishes t = 0's outputs again: ROS keeps no message for a subscriber that connects
  // later, and the node starts only once it has odometry, sonar and a frame. Returns false
  // (time then runs free) if no request came within `timeout` s.
  bool AwaitFirstRequest(double timeout, double period, const std::function<void()>& repeat) {
    const auto start = std::chrono::steady_clock::now();
    auto next_repeat = start + WallSpan(period);
    while (io_.ok() && out_.LatestRequest().count == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= start + WallSpan(timeout)) {
        io_.Warn(fmt::format(
            "lockstep: no clock request from the mission node within {:.0f} s of wall time "
            "after the start: time runs free until its first request",
            timeout));
        return false;
      }
      if (now >= next_repeat) {
        repeat();
        next_repeat = now + WallSpan(period);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    start_wait_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    start_held_ = true;
    return true;
  }

  json Figures() const {
    return {{"start_held", start_held_},   {"start_wait_s", start_wait_s_}, {"holds", holds_},
            {"held_wall_s", held_wall_s_}, {"timeouts", timeouts_},         {"requests", seen_}};
  }

 private:
  struct Request {
    std::uint64_t until_ns = 0;
    std::optional<std::uint64_t> after_frame_ns;
    double twist_linear = 0.0, twist_angular = 0.0;
  };

  // The node's wait is over at t: its time reached, or its frame published.
  bool Satisfied(double t) const {
    return out_.StampNs(t) >= request_.until_ns ||
           (request_.after_frame_ns && last_frame_ns_ > *request_.after_frame_ns);
  }

  // The twist the request names is the newest received (cmd_vel and the requests are
  // separate connections: either may come first). An equal older one does as well: it
  // drives alike.
  bool TwistArrived() const {
    const SimOutputs::Twist twist = out_.LatestTwist();
    return twist.command.linear == request_.twist_linear &&
           twist.command.angular == request_.twist_angular;
  }

  // Takes the newest request, if a new one came.
  void Observe() {
    const SimOutputs::ClockRequests received = out_.LatestRequest();
    if (received.count == seen_) return;
    seen_ = received.count;
    // A hold that timed out, and the node went on asking: it lost a step.
    if (timed_out_at_) {
      ++timeouts_;
      timed_out_at_.reset();
    }
    try {
      const json request = json::parse(received.json);
      if (request.value("free", false)) {
        engaged_ = false;
        return;
      }
      const json& after = request.at("after_frame_ns");
      request_ = {
          request.at("until_ns").get<std::uint64_t>(),
          after.is_null() ? std::nullopt : std::optional<std::uint64_t>(after.get<std::uint64_t>()),
          request.at("twist").at(0).get<double>(), request.at("twist").at(1).get<double>()};
    } catch (const std::exception& e) {
      if (!malformed_warned_) {
        io_.Warn(std::string("lockstep: a clock request that is not one (") + e.what() +
                 "): time runs free");
        malformed_warned_ = true;
      }
      engaged_ = false;
      return;
    }
    engaged_ = true;
  }

  NodeIo& io_;
  SimOutputs& out_;
  const double timeout_;
  Request request_;
  std::uint64_t seen_ = 0;           // requests received
  std::uint64_t last_frame_ns_ = 0;  // stamp of the newest frame published
  std::optional<double> timed_out_at_;
  bool engaged_ = false, malformed_warned_ = false;
  bool start_held_ = false;  // t = 0 stood until the node's first request
  int holds_ = 0, timeouts_ = 0;
  double held_wall_s_ = 0.0, start_wait_s_ = 0.0;
};

// The simulator as a ROS robot: each step publishes what is due (clock, frames, odometry,
// sonar), drives by the newest cmd_vel under RosAria's watchdog, and keeps the truth.
class SimRobotNode {
 public:
  SimRobotNode(NodeIo& io, SimParameters& p, const app::MissionInputs& inputs, sim::Simulator& sim,
               const sim::SimulatorOptions& options)
      : io_(io),
        p_(p),
        inputs_(inputs),
        sim_(sim),
        options_(options),
        topics_(io.Topics()),
        out_(io, topics_, p.wall_stamps, p.lockstep ? p.request_topic : std::string()),
        lockstep_(io, out_, p.lockstep_timeout),
        route_truth_(sim.scene(), inputs.world),
        true_path_{sim.true_pose().translation()} {}

  int Run() {
    const auto wall_start = std::chrono::steady_clock::now();
    io_.Info(fmt::format("omniguide_sim_ros: {} ({} phase) at {:.1f}x real time{}, frames on {}",
                         p_.world_path, p_.phase, p_.rate,
                         p_.lockstep ? " in lockstep with " + p_.request_topic : "",
                         topics_.image));
    // The pace's origin: sim time and wall time when time last ran free.
    auto pace_wall = wall_start;
    double pace_sim = sim_.time();
    while (io_.ok() && sim_.time() < p_.max_time) {
      const double t = sim_.time();
      out_.Clock(t);
      if (const std::optional<double> exposure = out_.TakeExposure()) {
        if (Status s = sim_.camera().SetExposure(*exposure); !s) {
          io_.Warn("exposure refused: " + s.error().message);
        }
      }
      Drive(t);
      const std::optional<std::uint64_t> frame_ns = Publish(t);
      if (p_.lockstep && frames_ == 1 && frame_ns) {
        lockstep_.AwaitFirstRequest(p_.lockstep_start_timeout, kRepeatPeriod,
                                    [&] { Republish(t); });
      }
      if (p_.lockstep && lockstep_.Hold(t, frame_ns)) {
        // The node's command came while time stood: it drives from t.
        Drive(t);
        pace_wall = std::chrono::steady_clock::now();
        pace_sim = t;
      }
      if (t >= next_truth_ - 1e-9) {
        next_truth_ += 0.1;
        ObserveTruth();
      }
      sim_.Step();
      if (p_.rate > 0.0) {
        std::this_thread::sleep_until(pace_wall + WallSpan((sim_.time() - pace_sim) / p_.rate));
      }
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    if (Status s = WriteTruth(wall); !s) {
      io_.Error(s.error().message);
      return 1;
    }
    io_.Info(fmt::format("omniguide_sim_ros: stopped at t = {:.1f} s after {} frames", sim_.time(),
                         frames_));
    return 0;
  }

 private:
  bool Active(const std::string& kind, double t) const {
    for (const Fault& f : p_.faults) {
      if (f.kind == kind && f.Active(t)) return true;
    }
    return false;
  }

  // RosAria's watchdog: no command for 600 ms stops the robot. Records how the node answered
  // each fault: the first zero twist it sent after the fault began, and the first moving one
  // after it ended.
  void Drive(double t) {
    const SimOutputs::Twist twist = out_.LatestTwist();
    robot::VelocityCommand command;
    if (t - twist.received <= p_.watchdog) {
      command = twist.command;
      watchdog_stopped_ = false;
    } else if (!watchdog_stopped_ && twist.count > 0) {
      watchdog_stopped_ = true;
      ++watchdog_stops_;
      io_.Warn(fmt::format("no cmd_vel for {:.1f} s at t = {:.2f} s: stopped (watchdog)",
                           p_.watchdog, t));
    }
    if (Status s = sim_.drive().Command(command); !s) {
      io_.Warn("command refused: " + s.error().message);
    }
    if (twist.count == 0) return;
    const bool zero = twist.command.linear == 0.0 && twist.command.angular == 0.0;
    for (Fault& f : p_.faults) {
      if (!f.stopped && t >= f.start && zero && twist.received >= f.start) f.stopped = t;
      if (f.stopped && !f.moving && t >= f.end && !zero && twist.received >= f.end) {
        f.moving = t;
      }
    }
  }

  // What is due at t: odometry (and the truth topic), a sonar round, a frame. The frame goes
  // last, so what a cycle reads with it is usually there when the frame is (separate topics
  // keep no order between them). Returns the stamp of the frame published, if one was.
  std::optional<std::uint64_t> Publish(double t) {
    std::optional<std::uint64_t> published;
    if (t >= next_odometry_ - 1e-9) {
      next_odometry_ += 1.0 / p_.odometry_rate;
      const robot::Odometry o = sim_.drive().ReadOdometry();
      last_odometry_ = o;
      if (!Active("odometry_stop", t)) out_.Odometry(o.pose, o.velocity, t);
      const sim::GuidedPersonModel* person = sim_.guided_person();
      out_.Truth(sim_.true_pose(),
                 person ? std::optional<Eigen::Vector2d>(person->position()) : std::nullopt, t);
    }
    if (t >= next_sonar_ - 1e-9) {
      next_sonar_ += 0.04;
      if (Active("sonar_garbage", t)) {
        out_.SonarGarbage(sim_.sonar().Read(), t, options_.sonar.max_range, garbage_sent_++);
      } else {
        last_scan_ = sim_.sonar().Read();
        out_.Sonar(last_scan_, t, options_.sonar.max_range);
      }
    }
    if (t >= next_frame_ - 1e-9) {
      next_frame_ += 1.0 / p_.frame_rate;
      if (!Active("camera_stop", t)) {
        Expected<robot::OmniFrame> frame = sim_.camera().Capture();
        if (frame) {
          last_image_ = frame->image;
          out_.Image(frame->image, t, frames_++);
          published = out_.StampNs(t);
        }
      }
    }
    return published;
  }

  // What Publish sent at t, again with the same stamps (the node refuses none of them: it
  // refuses only stamps older than the last), for a node that connected since.
  void Republish(double t) {
    out_.Clock(t);
    out_.Odometry(last_odometry_.pose, last_odometry_.velocity, t);
    out_.Sonar(last_scan_, t, options_.sonar.max_range);
    out_.Image(last_image_, t, frames_ - 1);
  }

  // Every 0.1 s: the body against the curb, the true path, the lateral error on straight
  // curb stretches while moving (against the reference path, or the set curb distance).
  void ObserveTruth() {
    const Pose2& pose = sim_.true_pose();
    route_truth_.ObserveBody(pose);
    if ((pose.translation() - true_path_.back()).norm() >= 0.1) {
      true_path_.push_back(pose.translation());
    }
    const sim::RouteLocation at = sim_.scene().route().Locate(pose.translation());
    const bool moving = std::abs(sim_.drive().ReadOdometry().velocity.linear) > 0.1;
    if (moving && route_truth_.StraightCurbAt(at.s)) {
      const double set_distance = inputs_.world.route.start_curb_distance;
      lateral_.push_back(
          p_.reference.empty()
              ? std::abs(route_truth_.CurbDistance(pose.translation()) - set_distance)
              : app::DistanceToPath(p_.reference, pose.translation(), hint_));
    }
  }

  Status WriteTruth(double wall) {
    if (p_.truth_path.empty()) return Status::Ok();
    json truth = {{"world", p_.world_path},
                  {"phase", p_.phase},
                  {"sim_s", sim_.time()},
                  {"wall_s", wall},
                  {"frames", frames_},
                  {"watchdog_stops", watchdog_stops_},
                  {"hand_retries", sim_.hand_retries()},
                  {"curb_contacts", route_truth_.curb_contacts()},
                  {"min_curb_clearance_m", route_truth_.min_curb_clearance()},
                  {"left_sidewalk", route_truth_.left_sidewalk()},
                  {"end", {sim_.true_pose().x, sim_.true_pose().y}}};
    if (p_.lockstep) truth["lockstep"] = lockstep_.Figures();
    truth["faults"] = json::array();
    for (const Fault& f : p_.faults) {
      truth["faults"].push_back(
          {{"kind", f.kind},
           {"start_s", f.start},
           {"end_s", f.end},
           {"stopped_after_s", f.stopped ? json(*f.stopped - f.start) : json(nullptr)},
           {"moving_again_after_s", f.moving ? json(*f.moving - f.end) : json(nullptr)}});
    }
    truth["true_path"] = json::array();
    for (const Eigen::Vector2d& p : true_path_) truth["true_path"].push_back({p.x(), p.y()});
    if (!lateral_.empty()) {
      double sum = 0.0;
      for (double v : lateral_) sum += v * v;
      truth["lateral_rms_m"] = std::sqrt(sum / lateral_.size());
      truth["lateral_p95_m"] = Percentile(lateral_, 0.95, PercentileRule::kNearestRank, 0.0);
    }
    if (!p_.reference.empty()) {
      truth["arrival_error_m"] = (sim_.true_pose().translation() - p_.reference.back()).norm();
    }
    return WriteFileAtomically(p_.truth_path, truth.dump(1) + "\n");
  }

  NodeIo& io_;
  SimParameters& p_;
  const app::MissionInputs& inputs_;
  sim::Simulator& sim_;
  const sim::SimulatorOptions& options_;
  const RobotTopics topics_;
  SimOutputs out_;
  Lockstep lockstep_;
  app::RouteTruth route_truth_;
  std::vector<Eigen::Vector2d> true_path_;
  std::vector<double> lateral_;  // on straight curb stretches, moving
  std::size_t hint_ = 0;         // the reference's segment nearest the robot
  double next_frame_ = 0.0, next_odometry_ = 0.0, next_sonar_ = 0.0, next_truth_ = 0.0;
  bool watchdog_stopped_ = false;
  int frames_ = 0, watchdog_stops_ = 0, garbage_sent_ = 0;
  // The last published, for Republish.
  robot::Odometry last_odometry_;
  robot::SonarScan last_scan_;
  cv::Mat last_image_;
  static constexpr double kRepeatPeriod = 0.1;  // s of wall time between repeats at the start
};

int Run(int argc, char** argv) {
  NodeIo io(argc, argv, "omniguide_sim", 1);
  Expected<SimParameters> parameters = ReadSimParameters(io);
  if (!parameters) {
    io.Error(parameters.error().message);
    return 2;
  }
  Expected<app::MissionInputs> inputs =
      app::LoadMissionInputs(parameters->world_path, io.Param("camera", std::string()), "");
  if (!inputs) {
    io.Error(inputs.error().message);
    return 2;
  }
  sim::SimulatorOptions options;
  options.render.threads = io.Param("threads", 2);
  if (parameters->phase == "guide") {
    options.guided_person = true;
    options.sonar.front_polling = robot::GuideFrontPolling();
  }
  const int seed = io.Param("seed", -1);
  Expected<std::unique_ptr<sim::Simulator>> created =
      sim::Simulator::Create(inputs->world, inputs->camera, options,
                             seed >= 0 ? std::optional<std::uint64_t>(seed) : std::nullopt);
  if (!created) {
    io.Error(created.error().message);
    return 2;
  }
  SimRobotNode node(io, *parameters, *inputs, **created, options);
  return node.Run();
}

}  // namespace
}  // namespace omniguide::ros_adapter

int main(int argc, char** argv) { return omniguide::ros_adapter::Run(argc, argv); }
