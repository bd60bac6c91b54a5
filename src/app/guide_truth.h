// The guide run judged against the simulator's truth, which the robot never sees: lateral error
// against the taught run's true path, clearances to the curb, obstacles and pedestrians (the
// robot's footprint and the guided person's body), detection against what is really ahead,
// the speed-sync figures, and the per-cycle trace. `omniguide guide` feeds it every cycle and
// every simulator step and reads one GuideTruth at the end; the control code knows nothing of
// it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "app/guide_metrics.h"
#include "omniguide/app/mission_setup.h"
#include "omniguide/mission/guide.h"
#include "omniguide/nav/path_map.h"
#include "omniguide/sim/simulator.h"

namespace omniguide::app {

/// Everything the guide verb reports from the truth.
struct GuideTruth {
  std::vector<GuideSample> samples;  ///< one a cycle
  std::vector<double> curb_lateral;  ///< m, on straight curb stretches followed on the curb
  double blind_lateral_max = 0.0;    ///< m, on blind stretches
  double lateral_rms = 0.0, lateral_p95 = 0.0;  ///< m, of curb_lateral (0 when none)
  double arrival_error = 0.0;  ///< m from the taught run's true end (NaN: no true path)
  SpeedSyncFigures sync;
  double start_settle_distance = 0.0;  ///< m, StartSettleDistance
  /// Detection against the truth: frames with nothing standing 0.5–4.5 m ahead on the
  /// sidewalk, those with only mats, and how many of each showed a blocking obstacle.
  int empty_frames = 0, empty_frames_blocking = 0, mat_frames = 0, mat_frames_blocking = 0;
  /// m, the least clearances (∞: nothing to clear): the robot's footprint to what stands on
  /// the sidewalk and to pedestrians, the person's body to all but mats.
  double min_obstacle_clearance = 0.0, min_person_obstacle_clearance = 0.0;
  /// The same per obstacle and pedestrian, in the world file's order.
  std::vector<double> robot_clearance_of, person_clearance_of;
  std::vector<double> robot_clearance_of_pedestrian, person_clearance_of_pedestrian;
  /// m driven, once the axle passed an obstacle's far side, until the robot was back within
  /// 5 cm of the taught path (NaN: never).
  std::vector<double> back_after;
  bool person_left_sidewalk = false;
  /// The robot's and the person's true tracks (every 0.1 s), for the avoidance figures.
  std::vector<Eigen::Vector2d> robot_track, person_track;
  std::string trace;  ///< the per-cycle CSV (header only unless tracing)
};

class GuideRecorder {
 public:
  /// `map`: the taught map (its truth_path is the taught run's true path). `trace`: keep the
  /// per-cycle CSV.
  GuideRecorder(sim::Simulator& sim, const sim::World& world, const nav::PathMap& map, bool trace);

  /// One mission cycle, at the simulator's state then.
  void ObserveCycle(const mission::GuideCycle& r);
  /// One simulator step: clearances, the person on the sidewalk, the tracks.
  void ObserveStep();
  /// The figures over the whole run.
  GuideTruth Finish();

  const RouteTruth& route() const { return route_truth_; }

 private:
  void ObserveDetection(const mission::GuideCycle& r, const Pose2& pose);
  void AppendTrace(const mission::GuideCycle& r, const Pose2& pose, double lateral);
  void ObserveClearances(const Pose2& pose, const Eigen::Vector2d& person);
  std::vector<double> BackWithinAfter() const;

  sim::Simulator& sim_;
  const sim::World& world_;
  const std::vector<Eigen::Vector2d>& taught_;
  bool tracing_;
  RouteTruth route_truth_;
  std::size_t hint_ = 0;
  int track_step_ = 0;
  GuideTruth truth_;
};

/// m from an obstacle's centre to its farthest point on the ground (a box's half diagonal, a
/// cylinder's radius and a little): what the truth checks treat as its extent.
double HorizontalReach(const sim::Obstacle& o);

}  // namespace omniguide::app
