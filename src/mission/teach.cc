#include "omniguide/mission/teach.h"

#include <fmt/format.h>
#include <cmath>

#include "omniguide/core/units.h"
#include "omniguide/mission/dead_reckoning.h"
#include "omniguide/mission/perception_step.h"

namespace omniguide::mission {
namespace {

// Records the route's nodes from the dead-reckoned estimate (odometer model + curb anchor).
class PathRecorder {
 public:
  PathRecorder(const calib::OdometerDriftModel& model, double spacing, double straight_threshold,
               CurbSide side, const nav::CurbAnchorOptions& anchor)
      : reckoner_(model, straight_threshold, anchor, side), spacing_(spacing), side_(side) {}

  Pose2 Correct(const robot::Odometry& odometry) { return reckoner_.Correct(odometry); }
  Pose2 Anchor(const nav::GuideObservation& observation, bool following) {
    return reckoner_.Anchor(observation, following);
  }
  const nav::CurbAnchor& anchor() const { return reckoner_.anchor(); }

  void Add(nav::NodeType type, const Pose2& pose, double travelled,
           std::optional<double> guide_distance) {
    nav::PathNode node;
    node.type = type;
    node.position = pose.translation();
    node.heading = pose.yaw;
    node.guide_distance = guide_distance;
    node.curb_side = side_;
    node.travelled = travelled;
    nodes_.push_back(node);
    last_travelled_ = travelled;
  }
  bool Due(double travelled) const { return travelled - last_travelled_ >= spacing_; }
  std::vector<nav::PathNode>& nodes() { return nodes_; }

 private:
  DeadReckoner reckoner_;
  double spacing_;
  CurbSide side_;
  std::vector<nav::PathNode> nodes_;
  double last_travelled_ = 0.0;
};

// One lesson's state once perception is calibrated, and the cycle over it: sense (frame, hand,
// guide line) → hand commands (Tables 5.1–5.2) → decide (curb following, Alg. 5.5, or the
// teacher's blind commands) → safety gate → drive → path nodes at the set spacing.
class TeachLoop {
 public:
  TeachLoop(robot::OmniCamera& camera, robot::DriveBase& drive, robot::Clock& clock,
            const calib::OdometerDriftModel& odometer, const TeachOptions& options,
            const vision::TeachPerception& perception, double start_curb_distance,
            TeachResult& result)
      : drive_(drive),
        clock_(clock),
        options_(options),
        result_(result),
        decoder_(options.hands),
        follower_(options.follower),
        blind_(options.blind),
        supervisor_(options.safety),
        recorder_(odometer, options.node_spacing, options.straight_threshold,
                  options.follower.curb_side, options.anchor),
        // The same dead reckoning without the curb anchor: what the odometer model alone gives.
        model_only_(odometer, options.node_spacing, options.straight_threshold,
                    options.follower.curb_side, WithoutAnchor(options.anchor)),
        sense_(camera, drive, clock, perception, /*detect_hands=*/true) {
    odometry_ = drive.ReadOdometry();
    corrected_ = recorder_.Correct(odometry_);
    model_only_pose_ = model_only_.Correct(odometry_);
    recorder_.Add(nav::NodeType::kStart, corrected_, odometry_.distance, start_curb_distance);
    heading_reference_ = odometry_.pose.yaw;
    start_time_ = clock.Now();
    sense_.RequestPixels();
  }

  robot::Time start_time() const { return start_time_; }
  /// One cycle; false once the teacher finished the lesson.
  bool Cycle(const std::function<void(double)>& advance,
             const std::function<void(const CycleRecord&)>& observer);
  /// The lesson's map and figures once the loop has ended.
  void Finish();

 private:
  static nav::CurbAnchorOptions WithoutAnchor(nav::CurbAnchorOptions anchor) {
    anchor.enabled = false;
    return anchor;
  }
  void Log(const std::string& line) {
    result_.log.push_back(fmt::format("{:8.2f} s  {}", clock_.Now(), line));
  }
  void ApplyCommand(const vision::CommandEvent& e);
  robot::VelocityCommand FollowCurb(const SensedCycle& sensed, CycleRecord& record);

  robot::DriveBase& drive_;
  robot::Clock& clock_;
  const TeachOptions& options_;
  TeachResult& result_;
  vision::HandCommandDecoder decoder_;
  nav::CurbFollower follower_;
  nav::BlindNavigator blind_;
  const nav::SafetySupervisor supervisor_;
  PathRecorder recorder_, model_only_;
  SenseStage sense_;
  TeachMode mode_ = TeachMode::kGuideLine;
  robot::Odometry odometry_;
  // The last good estimates: a cycle with unusable odometry keeps them.
  Pose2 corrected_, model_only_pose_;
  bool lost_logged_ = false;
  // A corner also shows as the heading having turned by corner_heading_change since the last
  // turning point while following the curb (a rounded corner never shows the curb square
  // ahead).
  double heading_reference_ = 0.0;
  std::string last_stop_;
  robot::Time start_time_ = 0.0;
};

void TeachLoop::ApplyCommand(const vision::CommandEvent& e) {
  Log(fmt::format("hand command: {}{}", vision::ToString(e.command),
                  e.confirmation ? " (C = 2: confirms the stop, ERRATA 17)" : ""));
  switch (e.command) {
    case vision::GuidanceCommand::kStopAndEndGuideLine:
      mode_ = TeachMode::kBlind;
      blind_.Apply(nav::BlindCommand::kStop, corrected_);
      recorder_.Add(nav::NodeType::kBlind, corrected_, odometry_.distance, std::nullopt);
      break;
    case vision::GuidanceCommand::kStop:
      mode_ = TeachMode::kBlind;
      blind_.Apply(nav::BlindCommand::kStop, corrected_);
      break;
    case vision::GuidanceCommand::kGoForward:
      mode_ = TeachMode::kBlind;
      // On along the sidewalk: parallel to the curb line the anchor holds, if any (the robot's
      // own heading after following is off it by the follower's last correction).
      blind_.Apply(nav::BlindCommand::kForward, corrected_,
                   recorder_.anchor().state() == nav::CurbAnchor::State::kAnchored
                       ? std::optional<double>(recorder_.anchor().line().direction)
                       : std::nullopt);
      break;
    case vision::GuidanceCommand::kTurnLeft:
    case vision::GuidanceCommand::kTurnRight:
      mode_ = TeachMode::kBlind;
      blind_.Apply(e.command == vision::GuidanceCommand::kTurnLeft ? nav::BlindCommand::kTurnLeft
                                                                   : nav::BlindCommand::kTurnRight,
                   corrected_);
      recorder_.Add(nav::NodeType::kBlind, corrected_, odometry_.distance, std::nullopt);
      break;
    case vision::GuidanceCommand::kResumeGuideLine:
      mode_ = TeachMode::kGuideLine;
      follower_.Reset();
      heading_reference_ = odometry_.pose.yaw;
      lost_logged_ = false;
      break;
    case vision::GuidanceCommand::kFinishLearning:
      mode_ = TeachMode::kFinished;
      break;
  }
}

robot::VelocityCommand TeachLoop::FollowCurb(const SensedCycle& sensed, CycleRecord& record) {
  const nav::FollowerDecision d = follower_.Update(record.guide, odometry_.pose.yaw);
  record.follower = d.state;
  // Following a curb: the guide line anchors the estimate. Turning in place or lost: the anchor
  // only keeps its uncertainty up to date.
  if (sensed.odometry_ok) {
    const std::size_t lines_before = recorder_.anchor().lines().size();
    corrected_ = recorder_.Anchor(record.guide,
                                  d.state == nav::FollowerState::kFollowing && !d.turning_point);
    record.anchored = recorder_.anchor().state() == nav::CurbAnchor::State::kAnchored;
    if (recorder_.anchor().lines().size() > lines_before) {
      const nav::CurbLine& line = recorder_.anchor().line();
      Log(fmt::format("curb line {} placed through ({:.2f}, {:.2f}) m at {:.2f} deg",
                      recorder_.anchor().lines().size(), line.point.x(), line.point.y(),
                      RadToDeg(line.direction)));
    }
  }
  const double turned = WrapAngle(odometry_.pose.yaw - heading_reference_);
  if (d.turning_point || (d.state == nav::FollowerState::kFollowing &&
                          std::abs(turned) >= options_.corner_heading_change)) {
    Log(d.turning_point
            ? fmt::format("turning point: curb ahead at {:.2f} m", record.guide.ahead_distance)
            : fmt::format("turning point: heading turned {:.0f} deg along the curb",
                          RadToDeg(turned)));
    recorder_.Add(nav::NodeType::kTurning, corrected_, odometry_.distance, record.guide.distance);
    // After a square corner the new heading is 90° on; after a rounded one, here.
    heading_reference_ =
        d.turning_point
            ? WrapAngle(odometry_.pose.yaw + SideSign(options_.follower.curb_side) * kPi / 2.0)
            : odometry_.pose.yaw;
  }
  if (d.state == nav::FollowerState::kLost && !lost_logged_) {
    Log(sensed.seen ? "guide line lost (" + sensed.seen->guide_line.reason +
                          "): stopped, waiting for the user's hand"
                    : std::string("guide line lost: no frame"));
    lost_logged_ = true;
  } else if (d.state == nav::FollowerState::kFollowing) {
    lost_logged_ = false;
  }
  if (record.guide.found && d.state == nav::FollowerState::kFollowing) {
    result_.map.guide_line.push_back(
        {corrected_.translation(), corrected_.yaw, record.guide.gamma, record.guide.distance});
  }
  return d.command;
}

bool TeachLoop::Cycle(const std::function<void(double)>& advance,
                      const std::function<void(const CycleRecord&)>& observer) {
  CycleRecord record;
  // 1–4: odometry, frame, exposure, hand, guide line.
  const SensedCycle sensed = sense_.Sense();
  record.time = sensed.time;
  odometry_ = sensed.odometry;
  record.odometry = odometry_;
  if (sensed.frame) {
    record.hand = sensed.seen->hand.sighting;
    record.guide = sensed.guide;
    record.command = decoder_.Update(sensed.seen->hand.sighting);
  } else {
    Log("no frame: " + sensed.frame_error);
    decoder_.MissedFrame();
  }
  if (sensed.odometry_ok) {
    corrected_ = recorder_.Correct(odometry_);
    model_only_pose_ = model_only_.Correct(odometry_);
  }
  record.corrected = corrected_;
  record.model_only = model_only_pose_;
  if (record.command) ApplyCommand(*record.command);
  record.mode = mode_;
  if (mode_ == TeachMode::kFinished) {
    (void)drive_.Command({});
    recorder_.Add(nav::NodeType::kEnd, corrected_, odometry_.distance,
                  record.guide.found ? std::optional<double>(record.guide.distance) : std::nullopt);
    result_.completed = true;
    if (observer) observer(record);
    ++result_.cycles;
    return false;
  }
  robot::VelocityCommand wanted;
  if (mode_ == TeachMode::kGuideLine) {
    wanted = FollowCurb(sensed, record);
  } else {
    if (sensed.odometry_ok) corrected_ = recorder_.Anchor(record.guide, false);
    wanted = blind_.Update(corrected_);
  }
  record.corrected = corrected_;
  // Safety gate, then the drive.
  const nav::SafetySupervisor::Verdict verdict =
      supervisor_.Gate(wanted, clock_.Now(), sensed.frame_stamp(), odometry_);
  if (verdict.stopped) {
    record.stop_reason = verdict.reason;
    if (verdict.reason != last_stop_) Log("safety stop: " + verdict.reason);
  }
  last_stop_ = verdict.reason;
  record.sent = verdict.command;
  if (Status s = drive_.Command(verdict.command); !s) Log("drive refused: " + s.error().message);
  // Path nodes at the set spacing.
  if (sensed.odometry_ok && recorder_.Due(odometry_.distance)) {
    if (mode_ == TeachMode::kGuideLine && record.guide.found) {
      recorder_.Add(nav::NodeType::kGeneral, corrected_, odometry_.distance, record.guide.distance);
    } else if (mode_ == TeachMode::kBlind) {
      recorder_.Add(nav::NodeType::kBlind, corrected_, odometry_.distance, std::nullopt);
    }
  }
  if (observer) observer(record);
  ++result_.cycles;
  advance(options_.cycle_period);
  return true;
}

void TeachLoop::Finish() {
  (void)drive_.Command({});
  const robot::Odometry odometry = drive_.ReadOdometry();
  result_.sim_time = clock_.Now() - start_time_;
  result_.distance = odometry.distance;
  if (!result_.completed) {
    result_.reason = fmt::format("not finished after {:.0f} s (no LEFT + RIGHT from the user)",
                                 options_.max_time);
    recorder_.Add(nav::NodeType::kEnd, recorder_.Correct(odometry), odometry.distance,
                  std::nullopt);
  }
  result_.curb_lines = static_cast<int>(recorder_.anchor().lines().size());
  result_.anchor_readings_used = recorder_.anchor().readings_used();
  result_.anchor_readings_rejected = recorder_.anchor().readings_rejected();
  result_.map.nodes = std::move(recorder_.nodes());
  result_.map.planned = nav::PlanPath(result_.map.nodes, options_.planning);
  result_.map.set_distance = options_.follower.set_distance;
}

}  // namespace

const char* ToString(TeachMode mode) {
  switch (mode) {
    case TeachMode::kGuideLine:
      return "curb";
    case TeachMode::kBlind:
      return "blind";
    case TeachMode::kFinished:
      return "finished";
  }
  return "?";
}

bool TeachOptions::IsValid(std::string* error) const {
  if (!perception.IsValid(error) || !hands.IsValid() || !follower.IsValid(error) ||
      !blind.IsValid(error) || !safety.IsValid(error) || !planning.IsValid(error) ||
      !anchor.IsValid(error)) {
    if (error && error->empty()) *error = "hand command options out of range";
    return false;
  }
  if (start_frame_attempts < 1) {
    if (error) *error = "teach: start_frame_attempts must be >= 1";
    return false;
  }
  if (!(cycle_period > 0.0 && cycle_period <= 1.0 && node_spacing > 0.0 && max_time > 0.0 &&
        straight_threshold > 0.0 && corner_heading_change > 0.0)) {
    if (error) *error = "teach: cycle period in (0, 1] s, node spacing, max time > 0";
    return false;
  }
  return true;
}

TeachMission::TeachMission(robot::OmniCamera& camera, robot::DriveBase& drive, robot::Clock& clock,
                           const optics::TwoMirrorCamera& camera_model,
                           const calib::OdometerDriftModel& odometer, const TeachOptions& options)
    : camera_(camera),
      drive_(drive),
      clock_(clock),
      camera_model_(camera_model),
      odometer_(odometer),
      options_(options) {}

Expected<TeachResult> TeachMission::Run(double start_curb_distance,
                                        const std::function<void(double)>& advance,
                                        const std::function<void(const CycleRecord&)>& observer) {
  std::string reason;
  if (!options_.IsValid(&reason)) return Error::InvalidInput(reason);
  TeachResult result;
  // Calibration at the start (§5.3.2–5.3.3): colours, base intensity, Alg. 5.1.
  Expected<robot::OmniFrame> first = CaptureWithRetries(camera_, options_.start_frame_attempts);
  if (!first) return Error::Runtime("no camera frame at the start: " + first.error().message);
  const std::function<Expected<cv::Mat>(double)> grab =
      ExposureGrabber(camera_, options_.calibrate_exposure, options_.start_frame_attempts);
  Expected<vision::TeachPerception> calibrated = vision::TeachPerception::Calibrate(
      first->image, camera_model_, start_curb_distance, options_.perception, grab);
  if (!calibrated) return calibrated.error();
  const vision::TeachPerception& perception = *calibrated;
  if (perception.exposure()) {
    (void)camera_.SetExposure(perception.exposure()->calibration().exposure);
  }
  result.log.push_back(fmt::format("{:8.2f} s  {}", clock_.Now(),
                                   fmt::format("calibrated: base intensity {:.1f}, exposure {:.3f}",
                                               perception.base_intensity(), camera_.exposure())));
  TeachLoop loop(camera_, drive_, clock_, odometer_, options_, perception, start_curb_distance,
                 result);
  while (clock_.Now() - loop.start_time() < options_.max_time) {
    if (!loop.Cycle(advance, observer)) break;
  }
  loop.Finish();
  result.map.odometer_coefficients_m = odometer_.polynomial().coefficients;
  return result;
}

}  // namespace omniguide::mission
