#include "omniguide/nav/collision_monitor.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace omniguide::nav {

bool CollisionMonitorOptions::IsValid(std::string* error) const {
  const bool transducers = first_transducer >= 0 && last_transducer < robot::kSonarCount &&
                           first_transducer <= last_transducer;
  if (!transducers || !(beam_half_width >= 0.0 && beam_half_width < kPi / 4) ||
      !(max_reading_age > 0.0) || !(stop_margin >= 0.0) || !(stop_side_margin >= 0.0) ||
      !(slow_length > stop_margin) || !(slow_side_margin >= stop_side_margin) ||
      !(slow_speed > 0.0) || !(clear_time >= 0.0)) {
    if (error) {
      *error =
          "collision monitor: transducers in 0-15, beam half-width in [0, 45) deg, a reading age "
          "> 0, margins >= 0, the slow zone longer and at least as wide as the stop zone, a slow "
          "speed > 0";
    }
    return false;
  }
  return true;
}

const char* ToString(CollisionZone zone) {
  switch (zone) {
    case CollisionZone::kClear:
      return "clear";
    case CollisionZone::kSlow:
      return "slow";
    case CollisionZone::kStop:
      return "stop";
  }
  return "?";
}

CollisionMonitor::CollisionMonitor(const CollisionMonitorOptions& options,
                                   const robot::DriveLimits& limits)
    : options_(options), limits_(limits) {}

std::vector<std::pair<Eigen::Vector2d, int>> CollisionMonitor::ArcPoints(
    const robot::SonarScan& scan, robot::Time now) const {
  std::vector<std::pair<Eigen::Vector2d, int>> points;
  const auto& ring = robot::PioneerSonarRing();
  for (int i = options_.first_transducer; i <= options_.last_transducer; ++i) {
    const std::optional<double>& range = scan.ranges[i];
    if (!range || !std::isfinite(*range) || *range <= 0.0) continue;
    if (now - scan.stamps[i] > options_.max_reading_age) continue;
    for (const double offset : {-options_.beam_half_width, 0.0, options_.beam_half_width}) {
      const double heading = ring[i].heading + offset;
      points.emplace_back(
          ring[i].position_base + *range * Eigen::Vector2d(std::cos(heading), std::sin(heading)),
          i);
    }
  }
  return points;
}

std::vector<Eigen::Vector2d> CollisionMonitor::SonarPoints(const robot::SonarScan& scan,
                                                           robot::Time now) const {
  std::vector<Eigen::Vector2d> points;
  for (const auto& [point, transducer] : ArcPoints(scan, now)) points.push_back(point);
  return points;
}

double CollisionMonitor::StopReach(double speed) const {
  const double v = std::max(0.0, speed);
  return robot::kPioneerFootprint.front + options_.stop_margin +
         v * v / (2.0 * limits_.emergency_deceleration);
}

CollisionVerdict CollisionMonitor::Gate(const robot::VelocityCommand& wanted,
                                        const robot::SonarScan& scan, robot::Time now, double speed,
                                        const std::vector<Eigen::Vector2d>& obstacle_points_base) {
  CollisionVerdict verdict;
  verdict.command = wanted;
  verdict.nearest_ahead = std::numeric_limits<double>::infinity();
  const double front = robot::kPioneerFootprint.front;
  const double stop_reach = StopReach(speed);
  const double slow_reach = front + options_.slow_length;
  const double stop_half = robot::kPioneerFootprint.half_width + options_.stop_side_margin;
  const double slow_half = robot::kPioneerFootprint.half_width + options_.slow_side_margin;
  bool stop = false, slow = false;
  // `transducer` < 0: a stereo point. The source is named only for the zone's first point.
  const auto source_of = [&scan](int transducer) {
    return transducer < 0
               ? std::string("stereo obstacle")
               : fmt::format("sonar {} ({:.2f} m)", transducer,
                             scan.ranges[static_cast<std::size_t>(transducer)].value_or(0.0));
  };
  // A turn in place sweeps the circle through the footprint's rear corners (about the axle):
  // only what is inside it (plus the side margin) stops a turn. What stands beside the robot
  // (the person after a turn, who walks the robot's track) does not.
  const bool turning_in_place = wanted.linear == 0.0 && wanted.angular != 0.0;
  const double sweep_radius =
      std::hypot(robot::kPioneerFootprint.rear, robot::kPioneerFootprint.half_width) +
      options_.stop_side_margin;
  bool spin_blocked = false;
  const auto consider = [&](const Eigen::Vector2d& p, int transducer) {
    if (turning_in_place && p.norm() <= sweep_radius) {
      if (!spin_blocked) verdict.source = source_of(transducer);
      spin_blocked = true;
    }
    // Only what lies ahead of the axle: the front array's side transducers (0, 7) also see
    // the planting beside the robot, which is not in its way.
    if (p.x() <= 0.0) return;
    if (std::abs(p.y()) <= slow_half) {
      verdict.nearest_ahead = std::min(verdict.nearest_ahead, p.x() - front);
    }
    // The stop zone starts at the front edge (less the side margin, the bumper's corners):
    // what is beside the body is not in the way of driving forward, and a short reading's arc
    // reaches in beside the front corners.
    if (std::abs(p.y()) <= stop_half && p.x() >= front - options_.stop_side_margin &&
        p.x() <= stop_reach) {
      if (!stop) verdict.source = source_of(transducer);
      stop = true;
    } else if (std::abs(p.y()) <= slow_half && p.x() <= slow_reach) {
      if (!stop && !slow) verdict.source = source_of(transducer);
      slow = true;
    }
  };
  for (const auto& [point, transducer] : ArcPoints(scan, now)) consider(point, transducer);
  for (const Eigen::Vector2d& p : obstacle_points_base) consider(p, -1);

  if (turning_in_place) {
    // Not driving forward: the forward zones do not apply (nor start a hold).
    if (spin_blocked) {
      verdict.zone = CollisionZone::kStop;
      verdict.command = {};
    } else {
      verdict.source.clear();
    }
    return verdict;
  }
  if (stop) last_stop_seen_ = now;
  // Hold the stop until the zone has been clear for clear_time (a missed echo is no clearance).
  const bool holding = !stop && now - last_stop_seen_ < options_.clear_time;
  if (stop || holding) {
    verdict.zone = CollisionZone::kStop;
    if (holding) verdict.source = "holding";
    verdict.command = {};
    // Braking hard until it stands, holding or not: a zone that cleared for one reading is no
    // reason to brake more gently.
    verdict.command.emergency_stop = speed > 0.0;
    return verdict;
  }
  if (slow) {
    verdict.zone = CollisionZone::kSlow;
    verdict.command.linear = std::min(verdict.command.linear, options_.slow_speed);
  }
  return verdict;
}

}  // namespace omniguide::nav
