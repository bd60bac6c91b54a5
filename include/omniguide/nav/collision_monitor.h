// Close-range safety ahead of the robot (the thesis has none): a stop zone and a
// slow-down zone around the robot's footprint, fed by the front sonars (0–7) and by points the
// stereo obstacle measurement adds, overriding every other command. The design is Nav2's
// collision monitor: polygons in the base frame, a stop action and a slow-down action, the
// stop polygon stretched ahead by the braking distance at the current speed.
//
// Stereo starts ≈ 1.4 m out (docs/obstacles.md); nearer than that only the sonars see, so a
// pedestrian who steps in front of the robot is stopped for here.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "omniguide/core/units.h"
#include "omniguide/robot/interfaces.h"

namespace omniguide::nav {

struct CollisionMonitorOptions {
  int first_transducer = 0,
      last_transducer = 7;  ///< the front array (docs/reference/pioneer3dx.md)
  /// rad: half the beam's width (15° at −6 dB, echoes from a little beyond): an echo can come
  /// from anywhere on that arc, so each reading stands for the arc's ends and middle.
  double beam_half_width = DegToRad(7.5);
  /// s: a reading older than this is ignored (each transducer fires every 0.32 s).
  double max_reading_age = 0.5;
  /// The stop zone: the footprint's front edge + stop_margin + the braking distance at the
  /// present speed (at the emergency deceleration), side_margin either side (m).
  double stop_margin = 0.6, stop_side_margin = 0.05;
  /// The slow-down zone: slow_length ahead of the front edge, slow_side_margin either side (m);
  /// inside it the speed is capped at slow_speed (m/s).
  double slow_length = 1.2, slow_side_margin = 0.25, slow_speed = 0.3;
  /// s the stop zone must stay clear before the robot may go on (a reading can miss a leg).
  double clear_time = 0.6;
  bool IsValid(std::string* error) const;
};

enum class CollisionZone { kClear, kSlow, kStop };
const char* ToString(CollisionZone zone);  ///< "clear", "slow", "stop"

struct CollisionVerdict {
  CollisionZone zone = CollisionZone::kClear;
  robot::VelocityCommand command;  ///< the command after the monitor
  /// m from the front edge to the nearest point ahead inside the slow zone's width (∞: none).
  double nearest_ahead = 0.0;
  std::string source;  ///< what triggered it: "sonar 3" or "stereo obstacle"
};

class CollisionMonitor {
 public:
  /// `limits` gives the emergency deceleration the stop zone's stretch is computed with.
  CollisionMonitor(const CollisionMonitorOptions& options, const robot::DriveLimits& limits);

  /// Gates `wanted` with the front sonars' readings at `now`, the measured forward speed (m/s)
  /// and extra obstacle points in the base frame (m, from stereo). A stop is an emergency stop.
  CollisionVerdict Gate(const robot::VelocityCommand& wanted, const robot::SonarScan& scan,
                        robot::Time now, double speed,
                        const std::vector<Eigen::Vector2d>& obstacle_points_base = {});

  /// The points the sonar readings stand for (base frame), for figures and tests.
  std::vector<Eigen::Vector2d> SonarPoints(const robot::SonarScan& scan, robot::Time now) const;
  /// m ahead of the axle where the stop zone ends at `speed`.
  double StopReach(double speed) const;

 private:
  /// The readings' arc points (base frame) with the transducer each came from.
  std::vector<std::pair<Eigen::Vector2d, int>> ArcPoints(const robot::SonarScan& scan,
                                                         robot::Time now) const;
  CollisionMonitorOptions options_;
  robot::DriveLimits limits_;
  robot::Time last_stop_seen_ = -1e9;
};

}  // namespace omniguide::nav
