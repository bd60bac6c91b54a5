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
               nav::CurbSide side, const nav::CurbAnchorOptions& anchor)
      : reckoner_(model, straight_threshold, anchor, side == nav::CurbSide::kRight),
        spacing_(spacing),
        side_(side) {}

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
  nav::CurbSide side_;
  std::vector<nav::PathNode> nodes_;
  double last_travelled_ = 0.0;
};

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
  const auto log = [&](const std::string& line) {
    result.log.push_back(fmt::format("{:8.2f} s  {}", clock_.Now(), line));
  };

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
  log(fmt::format("calibrated: base intensity {:.1f}, exposure {:.3f}", perception.base_intensity(),
                  camera_.exposure()));

  vision::HandCommandDecoder decoder(options_.hands);
  nav::CurbFollower follower(options_.follower);
  nav::BlindNavigator blind(options_.blind);
  const nav::SafetySupervisor supervisor(options_.safety);
  const nav::CurbSide side =
      options_.follower.curb_on_right ? nav::CurbSide::kRight : nav::CurbSide::kLeft;
  PathRecorder recorder(odometer_, options_.node_spacing, options_.straight_threshold, side,
                        options_.anchor);
  // The same dead reckoning without the curb anchor: what the odometer model alone gives.
  nav::CurbAnchorOptions no_anchor = options_.anchor;
  no_anchor.enabled = false;
  PathRecorder model_only(odometer_, options_.node_spacing, options_.straight_threshold, side,
                          no_anchor);

  robot::Odometry odometry = drive_.ReadOdometry();
  // The last good estimates: a cycle with unusable odometry keeps them.
  Pose2 corrected = recorder.Correct(odometry);
  Pose2 model_only_pose = model_only.Correct(odometry);
  recorder.Add(nav::NodeType::kStart, corrected, odometry.distance, start_curb_distance);
  TeachMode mode = TeachMode::kGuideLine;
  std::optional<robot::Time> last_frame_stamp;
  RepeatedFrameDetector repeated_frames;
  bool lost_logged = false;
  // A corner also shows as the heading having turned by corner_heading_change since the last
  // turning point while following the curb (a rounded corner never shows the curb square
  // ahead).
  double heading_reference = odometry.pose.yaw;
  std::string last_stop;
  const double t0 = clock_.Now();
  while (clock_.Now() - t0 < options_.max_time) {
    CycleRecord record;
    record.time = clock_.Now();
    odometry = drive_.ReadOdometry();
    record.odometry = odometry;
    // 1–4: frame, exposure, hand, guide line.
    Expected<robot::OmniFrame> frame = camera_.Capture();
    if (frame && repeated_frames.Repeated(frame->image)) {
      frame = Error::Runtime("the frame repeats the previous one byte for byte: camera frozen");
    }
    std::optional<vision::PerceptionResult> seen;
    if (frame) {
      last_frame_stamp = frame->stamp;
      seen = PerceiveFrame(perception, camera_, *frame);
      record.hand = seen->hand.sighting;
      record.guide = ToObservation(seen->guide_line);
      record.command = decoder.Update(seen->hand.sighting);
    } else {
      log("no frame: " + frame.error().message);
      decoder.MissedFrame();
    }
    const bool odometry_ok = std::isfinite(odometry.pose.x) && std::isfinite(odometry.pose.y) &&
                             std::isfinite(odometry.pose.yaw) && std::isfinite(odometry.distance);
    if (odometry_ok) {
      corrected = recorder.Correct(odometry);
      model_only_pose = model_only.Correct(odometry);
    }
    record.corrected = corrected;
    record.model_only = model_only_pose;

    // Hand commands (Tables 5.1–5.2).
    if (record.command) {
      const vision::CommandEvent& e = *record.command;
      log(fmt::format("hand command: {}{}", vision::ToString(e.command),
                      e.confirmation ? " (C = 2: confirms the stop, ERRATA 17)" : ""));
      switch (e.command) {
        case vision::GuidanceCommand::kStopAndEndGuideLine:
          mode = TeachMode::kBlind;
          blind.Apply(nav::BlindCommand::kStop, corrected);
          recorder.Add(nav::NodeType::kBlind, corrected, odometry.distance, std::nullopt);
          break;
        case vision::GuidanceCommand::kStop:
          mode = TeachMode::kBlind;
          blind.Apply(nav::BlindCommand::kStop, corrected);
          break;
        case vision::GuidanceCommand::kGoForward:
          mode = TeachMode::kBlind;
          // On along the sidewalk: parallel to the curb line the anchor holds, if any (the
          // robot's own heading after following is off it by the follower's last correction).
          blind.Apply(nav::BlindCommand::kForward, corrected,
                      recorder.anchor().state() == nav::CurbAnchor::State::kAnchored
                          ? std::optional<double>(recorder.anchor().line().direction)
                          : std::nullopt);
          break;
        case vision::GuidanceCommand::kTurnLeft:
        case vision::GuidanceCommand::kTurnRight:
          mode = TeachMode::kBlind;
          blind.Apply(e.command == vision::GuidanceCommand::kTurnLeft
                          ? nav::BlindCommand::kTurnLeft
                          : nav::BlindCommand::kTurnRight,
                      corrected);
          recorder.Add(nav::NodeType::kBlind, corrected, odometry.distance, std::nullopt);
          break;
        case vision::GuidanceCommand::kResumeGuideLine:
          mode = TeachMode::kGuideLine;
          follower.Reset();
          heading_reference = odometry.pose.yaw;
          lost_logged = false;
          break;
        case vision::GuidanceCommand::kFinishLearning:
          mode = TeachMode::kFinished;
          break;
      }
    }
    record.mode = mode;
    if (mode == TeachMode::kFinished) {
      (void)drive_.Command({});
      recorder.Add(
          nav::NodeType::kEnd, corrected, odometry.distance,
          record.guide.found ? std::optional<double>(record.guide.distance) : std::nullopt);
      result.completed = true;
      if (observer) observer(record);
      ++result.cycles;
      break;
    }

    // Decide.
    robot::VelocityCommand wanted;
    if (mode == TeachMode::kGuideLine) {
      const nav::FollowerDecision d = follower.Update(record.guide, odometry.pose.yaw);
      record.follower = d.state;
      wanted = d.command;
      // Following a curb: the guide line anchors the estimate. Turning in place or lost: the
      // anchor only keeps its uncertainty up to date.
      if (odometry_ok) {
        const std::size_t lines_before = recorder.anchor().lines().size();
        corrected = recorder.Anchor(record.guide,
                                    d.state == nav::FollowerState::kFollowing && !d.turning_point);
        record.anchored = recorder.anchor().state() == nav::CurbAnchor::State::kAnchored;
        if (recorder.anchor().lines().size() > lines_before) {
          const nav::CurbLine& line = recorder.anchor().line();
          log(fmt::format("curb line {} placed through ({:.2f}, {:.2f}) m at {:.2f} deg",
                          recorder.anchor().lines().size(), line.point.x(), line.point.y(),
                          RadToDeg(line.direction)));
        }
      }
      const double turned = WrapAngle(odometry.pose.yaw - heading_reference);
      if (d.turning_point || (d.state == nav::FollowerState::kFollowing &&
                              std::abs(turned) >= options_.corner_heading_change)) {
        log(d.turning_point
                ? fmt::format("turning point: curb ahead at {:.2f} m", record.guide.ahead_distance)
                : fmt::format("turning point: heading turned {:.0f} deg along the curb",
                              RadToDeg(turned)));
        recorder.Add(nav::NodeType::kTurning, corrected, odometry.distance, record.guide.distance);
        // After a square corner the new heading is 90° on; after a rounded one, here.
        heading_reference =
            d.turning_point ? WrapAngle(odometry.pose.yaw +
                                        (options_.follower.curb_on_right ? 1.0 : -1.0) * kPi / 2.0)
                            : odometry.pose.yaw;
      }
      if (d.state == nav::FollowerState::kLost && !lost_logged) {
        log(seen ? "guide line lost (" + seen->guide_line.reason +
                       "): stopped, waiting for the user's hand"
                 : std::string("guide line lost: no frame"));
        lost_logged = true;
      } else if (d.state == nav::FollowerState::kFollowing) {
        lost_logged = false;
      }
      if (record.guide.found && d.state == nav::FollowerState::kFollowing) {
        result.map.guide_line.push_back(
            {corrected.translation(), corrected.yaw, record.guide.gamma, record.guide.distance});
      }
    } else {
      if (odometry_ok) corrected = recorder.Anchor(record.guide, false);
      wanted = blind.Update(corrected);
    }
    record.corrected = corrected;
    // Safety gate, then the drive.
    const nav::SafetySupervisor::Verdict verdict =
        supervisor.Gate(wanted, clock_.Now(), frame ? last_frame_stamp : std::nullopt, odometry);
    if (verdict.stopped) {
      record.stop_reason = verdict.reason;
      if (verdict.reason != last_stop) log("safety stop: " + verdict.reason);
    }
    last_stop = verdict.reason;
    record.sent = verdict.command;
    if (Status s = drive_.Command(verdict.command); !s) log("drive refused: " + s.error().message);

    // Path nodes at the set spacing.
    if (odometry_ok && recorder.Due(odometry.distance)) {
      if (mode == TeachMode::kGuideLine && record.guide.found) {
        recorder.Add(nav::NodeType::kGeneral, corrected, odometry.distance, record.guide.distance);
      } else if (mode == TeachMode::kBlind) {
        recorder.Add(nav::NodeType::kBlind, corrected, odometry.distance, std::nullopt);
      }
    }
    if (observer) observer(record);
    ++result.cycles;
    advance(options_.cycle_period);
  }
  (void)drive_.Command({});
  odometry = drive_.ReadOdometry();
  result.sim_time = clock_.Now() - t0;
  result.distance = odometry.distance;
  if (!result.completed) {
    result.reason = fmt::format("not finished after {:.0f} s (no LEFT + RIGHT from the user)",
                                options_.max_time);
    recorder.Add(nav::NodeType::kEnd, recorder.Correct(odometry), odometry.distance, std::nullopt);
  }
  result.curb_lines = static_cast<int>(recorder.anchor().lines().size());
  result.anchor_readings_used = recorder.anchor().readings_used();
  result.anchor_readings_rejected = recorder.anchor().readings_rejected();
  result.map.nodes = std::move(recorder.nodes());
  result.map.planned = nav::PlanPath(result.map.nodes, options_.planning);
  result.map.set_distance = options_.follower.set_distance;
  result.map.odometer_coefficients_m = odometer_.polynomial().coefficients;
  return result;
}

}  // namespace omniguide::mission
