// Dead reckoning the teach and guide phases share: odometry corrected cycle by cycle by the
// odometer model (thesis §4.2, Table 4.1, ERRATA 7) and anchored on the curb's guide line
// (nav::CurbAnchor) where the robot follows one.
#pragma once

#include "omniguide/calib/odometer_model.h"
#include "omniguide/core/pose.h"
#include "omniguide/nav/curb_anchor.h"
#include "omniguide/robot/interfaces.h"

namespace omniguide::mission {

class DeadReckoner {
 public:
  /// `straight_threshold` (rad/s): below this measured turn rate the robot is on a straight
  /// run, the motion the odometer model describes; a faster turn (or a stop) ends the run.
  DeadReckoner(const calib::OdometerDriftModel& model, double straight_threshold,
               const nav::CurbAnchorOptions& anchor, CurbSide curb_side,
               const Pose2& start = Pose2{});

  /// One reading's motion since the last one added to the estimate, with the model's drift: on
  /// a straight run the path runs at the crab angle atan y'(0) to the body and the body turns
  /// by HeadingDriftAt(s) as the run goes on. The first reading only sets the reference.
  /// Returns the estimate T_map_base.
  Pose2 Correct(const robot::Odometry& odometry);
  /// The guide line corrects the estimate for the motion since the last call, when
  /// `following` the curb; otherwise only the anchor's uncertainty grows.
  Pose2 Anchor(const nav::GuideObservation& observation, bool following);
  /// Moves the estimate (a fix from elsewhere: a corner seen ahead).
  void SetEstimate(const Pose2& estimate) { estimate_ = estimate; }

  const Pose2& estimate() const { return estimate_; }
  nav::CurbAnchor& anchor() { return anchor_; }
  const nav::CurbAnchor& anchor() const { return anchor_; }

 private:
  calib::OdometerDriftModel model_;
  double straight_threshold_;
  bool started_ = false;
  Pose2 estimate_, previous_;
  double previous_distance_ = 0.0;
  double run_distance_ = 0.0;  // m into the current straight run
  nav::CurbAnchor anchor_;
  double pending_travelled_ = 0.0, pending_turned_ = 0.0;  // since the last Anchor()
};

}  // namespace omniguide::mission
