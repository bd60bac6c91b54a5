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
