// The people around the robot: the follower walking behind it, and a hand on the enclosure.
#pragma once

#include <vector>

#include "omniguide/core/pose.h"
#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/sim/scene.h"

namespace omniguide::sim {

/// The follower's walk along the route: arc length as a function of time from the world's
/// speed profile and pauses, precomputed on a fine time grid.
class FollowerModel {
 public:
  /// `lateral` is the walking line's offset from the centreline (the robot's start line).
  FollowerModel(const Follower& follower, const RouteGeometry& route, double lateral,
                double horizon_s = 3600.0);

  /// Walking speed (m/s) at time t (0 while paused).
  double SpeedAt(double time) const;
  /// Arc length along the route at time t (starts start_gap behind the robot's start).
  double ArcLengthAt(double time) const;
  /// The two legs at sonar height and below, swinging with a gait of the world's step length.
  std::vector<VerticalCylinder> LegsAt(double time) const;
  /// Where the follower's body centre is (world frame).
  Eigen::Vector2d PositionAt(double time) const;
  bool enabled() const { return follower_.enabled; }

 private:
  Follower follower_;
  const RouteGeometry& route_;
  double lateral_ = 0.0;
  double start_s_ = 0.0;        // arc length of the robot's start (the world origin)
  double step_ = 0.01;          // s, integration grid
  std::vector<double> walked_;  // m walked at each grid time
};

/// A walker's two shanks at sonar height and below: centred on `centre`, facing `heading`,
/// swinging in opposite phase with one stride (two steps) per 2·step_length `walked`.
std::vector<VerticalCylinder> WalkerLegs(const Follower& gait, const Eigen::Vector2d& centre,
                                         double heading, double walked);

/// When something with `presence` appears, given the time and the robot's distance driven now:
/// a from_time trigger its time once reached, a from_distance trigger `time` once reached (the
/// caller keeps the first such time), no trigger 0. `guide_phase` false: guide-only things
/// never appear.
std::optional<double> AppearanceTime(const Presence& presence, double time, double distance,
                                     bool guide_phase);
/// Seconds since it appeared when it is there at `time` (not yet, or gone: nullopt).
std::optional<double> PresentFor(const Presence& presence, std::optional<double> appeared_at,
                                 double time);

/// Where a pedestrian (World::pedestrians) is `elapsed` s after appearing: at the path's first
/// point for `wait` s, then along it at `speed`, then at its end.
struct PedestrianState {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double heading = 0.0;  ///< rad, along the path (the first segment's while waiting)
  double walked = 0.0;   ///< m, for the gait
};
PedestrianState PedestrianAt(const Pedestrian& pedestrian, double elapsed);

/// A pedestrian's solids: two shanks (the follower's gait) and the body above them up to the
/// pedestrian's height, in the world frame.
std::vector<VerticalCylinder> PedestrianSolids(const Pedestrian& pedestrian, const Follower& gait,
                                               const PedestrianState& state);

/// What the guided person is doing (simulator truth).
enum class PersonActivity { kWalking, kPaused, kSteppingAside, kAside, kReturning };
const char* ToString(PersonActivity activity);

/// The person the robot guides (World::guided_person): walks the robot's own track behind it
/// and reacts to it, stepped with the simulation. The track is the robot's true path, so the
/// person follows wherever the robot really went.
class GuidedPersonModel {
 public:
  /// `start` is the robot's true start pose; `rear_offset` its rear edge behind the axle (m).
  GuidedPersonModel(const GuidedPerson& person, const Follower& gait, const Pose2& start,
                    double rear_offset);

  /// Advances by dt (s) with the robot now at `robot` (true pose), `time` the new time.
  void Step(double dt, double time, const Pose2& robot);

  std::vector<VerticalCylinder> Legs() const;
  Eigen::Vector2d position() const;
  double speed() const { return speed_; }  ///< m/s along the track
  double walked() const { return walked_; }
  /// m from the robot's rear edge to the body centre, along the track.
  double gap() const;
  /// m from the rear edge of the robot at `robot` (true pose) to the nearer shank's surface,
  /// along the robot's axis: what the straight-back sonars measure, and what the speed sync's
  /// region bounds (Table 6.1) are drawn on. A person who stopped mid-stride has one foot up to
  /// half a step nearer than their body.
  double LegGap(const Pose2& robot) const;
  PersonActivity activity() const { return activity_; }
  /// The script event running now (index into events), if any.
  std::optional<std::size_t> current_event() const { return event_; }

 private:
  Eigen::Vector2d TrackPoint(double s) const;
  double TrackHeading(double s) const;

  GuidedPerson person_;
  Follower gait_;
  double rear_offset_;
  std::vector<Eigen::Vector2d> track_;  // the robot's true path, from behind its start
  std::vector<double> track_s_;         // arc length at each point
  double s_ = 0.0;                      // the person's arc length on the track
  double speed_ = 0.0, walked_ = 0.0, aside_ = 0.0, time_ = 0.0;
  double side_ = 1.0;  // +1: steps to the left of the track
  PersonActivity activity_ = PersonActivity::kWalking;
  std::vector<bool> done_;
  std::optional<std::size_t> event_;
  double event_end_ = 0.0;
};

/// The spheres of a hand touching the camera enclosure at `region` (CCS): a palm and two
/// fingers at the enclosure's radius, at the height Mirror 1 sees. Image up is region UP.
std::vector<Sphere> HandSpheresCcs(const optics::TwoMirrorCamera& camera, HandRegion region);

/// The hand regions active at `time` after `distance` m driven. `distance_reached_at[i]`, when
/// given, is the time the robot first reached hand i's at_distance (a live simulation): the
/// hand then stays for its duration. Without it (a single frame), a distance-triggered hand
/// shows while the robot is within 0.5 m past its distance.
std::vector<HandRegion> ActiveHands(
    const World& world, double time, double distance,
    const std::vector<std::optional<double>>* distance_reached_at = nullptr);

}  // namespace omniguide::sim
