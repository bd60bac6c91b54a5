// The teach cycle (thesis Alg. 5.5 with §5.4–5.5; docs/design.md "One cycle of the teach phase"):
// grab a frame → exposure → hand check → guide line → CurbFollower or BlindNavigator →
// SafetySupervisor → drive command, while the PathRecorder lays down the route's nodes from
// odometry corrected by the odometer model. Runs on the robot interfaces only; the caller
// advances time (the simulator's Step, or a real robot's wait for the next cycle).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "omniguide/calib/odometer_model.h"
#include "omniguide/core/expected.h"
#include "omniguide/nav/curb_anchor.h"
#include "omniguide/nav/path_map.h"
#include "omniguide/nav/path_planning.h"
#include "omniguide/nav/teach_control.h"
#include "omniguide/robot/interfaces.h"
#include "omniguide/vision/hand_commands.h"
#include "omniguide/vision/perception.h"

namespace omniguide::mission {

struct TeachOptions {
  vision::PerceptionOptions perception;
  vision::HandCommandOptions hands;
  nav::CurbFollowerOptions follower;
  nav::BlindNavigatorOptions blind;
  nav::SafetyOptions safety;
  nav::PathPlanningOptions planning;
  nav::CurbAnchorOptions anchor;  ///< the guide line corrects the recorded path on a curb
  double cycle_period = 0.2;      ///< s between perception cycles (5 Hz; the thesis's was slower)
  double node_spacing = 0.5;      ///< m between general points
  double max_time = 900.0;        ///< s: give up (not completed) after this long
  /// rad/s: below this measured turn rate the robot is on a straight run, the motion the
  /// odometer model (Table 4.1) describes; a faster turn starts a new run.
  double straight_threshold = 0.02;
  /// rad: following the curb round this much heading change since the last turning point is
  /// a corner (a turning node, Table 5.3), as is the frontal window's curb ahead.
  double corner_heading_change = 1.0;
  bool calibrate_exposure = true;
  /// Captures tried for each frame the start needs (the calibration's, Alg. 5.1's exposure
  /// grabs) before the mission gives up: a camera that loses a frame now and then must not
  /// fail the start (the fault campaign found a 20 % frame loss did, one run in two).
  int start_frame_attempts = 10;
  bool IsValid(std::string* error) const;
};

enum class TeachMode { kGuideLine, kBlind, kFinished };
const char* ToString(TeachMode mode);  ///< "curb", "blind", "finished"

/// One cycle, for logs, progress and ground-truth checks in simulation.
struct CycleRecord {
  robot::Time time = 0.0;
  TeachMode mode = TeachMode::kGuideLine;
  robot::Odometry odometry;
  Pose2 corrected;        ///< odometry corrected by the odometer model and anchored on the curb
  bool anchored = false;  ///< the curb anchor had a line this cycle
  Pose2 model_only;       ///< odometry corrected by the odometer model alone (for comparison)
  nav::GuideObservation guide;
  nav::FollowerState follower = nav::FollowerState::kFollowing;
  vision::HandSighting hand = vision::HandSighting::kNone;
  std::optional<vision::CommandEvent> command;
  robot::VelocityCommand sent;
  std::string stop_reason;  ///< the supervisor's, when it stopped the robot
};

struct TeachResult {
  bool completed = false;        ///< the user finished with LEFT + RIGHT
  std::string reason;            ///< why not completed
  nav::PathMap map;              ///< recorded nodes (S) and planned (T)
  std::vector<std::string> log;  ///< commands and safety stops, with times
  int cycles = 0;
  double sim_time = 0.0;
  double distance = 0.0;
  /// The curb anchor: straight-stretch lines placed, readings used and rejected by the gate.
  int curb_lines = 0, anchor_readings_used = 0, anchor_readings_rejected = 0;
};

class TeachMission {
 public:
  TeachMission(robot::OmniCamera& camera, robot::DriveBase& drive, robot::Clock& clock,
               const optics::TwoMirrorCamera& camera_model,
               const calib::OdometerDriftModel& odometer, const TeachOptions& options);

  /// Calibrates perception at the start (the robot `start_curb_distance` from the curb), then
  /// runs cycles until the user finishes or max_time. `advance(dt)` lets dt seconds pass.
  /// `observer`, when given, sees every cycle.
  Expected<TeachResult> Run(double start_curb_distance, const std::function<void(double)>& advance,
                            const std::function<void(const CycleRecord&)>& observer = {});

 private:
  robot::OmniCamera& camera_;
  robot::DriveBase& drive_;
  robot::Clock& clock_;
  const optics::TwoMirrorCamera& camera_model_;
  calib::OdometerDriftModel odometer_;
  TeachOptions options_;
};

}  // namespace omniguide::mission
