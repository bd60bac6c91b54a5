// Curb-anchored dead reckoning for the teach phase's path recording (§5.3.6, §5.5).
//
// The odometer model (Table 4.1) removes the vehicle's systematic drift, but not its random
// heading error, which grows with every radian turned (≈ 0.75 %/√rad, docs/reference/pioneer3dx.md)
// — and a curb follower steers all the time. Along a straight curb the guide line measures
// what odometry cannot: the heading relative to the curb (γ, Eq. 5.11) and the offset from it
// (d, Eq. 5.12), every cycle. So each straight stretch gets a line in the map frame, placed
// from the first guide-line readings once the robot has left the last corner behind, and from
// then on a two-state Kalman filter on (offset from that line, heading relative to it) fuses
// odometry (prediction) with γ and d (measurement). The heading error then stays at what it was
// when the line was placed instead of walking on. What it cannot fix: the along-track error
// (distance noise) and the error a corner's in-place turn adds before the next line is placed.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "omniguide/core/curb_side.h"
#include "omniguide/core/pose.h"
#include "omniguide/nav/teach_control.h"

namespace omniguide::nav {

struct CurbAnchorOptions {
  bool enabled = true;
  /// 1-σ noise of one guide-line reading. docs/perception.md measured d p95 1.3 cm on
  /// straight stretches (σ ≈ p95 / 1.96). γ's p95 is 0.54°, but most of that is a bias that
  /// changes slowly along the curb (up to ≈ 0.3° against the simulator's truth on campus_loop),
  /// which white noise of that size would let steer the heading: γ gets 0.02 rad, and the
  /// heading comes mostly from the trend of d along the curb.
  double gamma_sigma = 0.02;      ///< rad
  double distance_sigma = 0.007;  ///< m
  /// The odometer's random heading walk: 1-σ after 1 rad turned (docs/reference/pioneer3dx.md).
  double heading_walk = 0.0075;  ///< rad/√rad
  /// What the odometer model leaves per metre driven straight (its Table 4.1 fit leaves a
  /// 2.8 cm RMS residual over 15.6 m): heading and sideways random walks.
  double heading_walk_per_metre = 0.001;  ///< rad/√m
  double lateral_walk_per_metre = 0.002;  ///< m/√m
  /// m driven along a new stretch before its line is placed: the lateral window reaches
  /// behind the axle and a corner bends the guide line near it. (Not for the first stretch,
  /// which starts beside a straight curb.)
  double settle_distance = 2.0;
  /// Readings that place the line (≈ 2.7 m of curb at the follower's 0.45 m/s and 5 Hz): its
  /// direction combines their mean θ + γ and the line through the curb points they put down,
  /// by variance. Their θ + γ must agree within settle_spread (standard deviation), or the
  /// oldest is dropped and the next one awaited.
  int settle_readings = 30;
  double settle_spread = 0.015;  ///< rad
  /// Mahalanobis gate (χ², 2 degrees of freedom; 13.8 ≈ 99.9 %) on a reading's innovation;
  /// bend_after readings rejected in a row mean the curb bends: a new stretch starts.
  double gate = 13.8;
  int bend_after = 3;
  bool IsValid(std::string* error) const;
};

/// A straight stretch's curb line in the map frame.
struct CurbLine {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  ///< a point on the guide line (m)
  double direction = 0.0;                           ///< rad, along the direction of travel
};

class CurbAnchor {
 public:
  enum class State { kSettling, kAnchored };

  /// `curb_side`: the curb's side of the direction of travel (the follower's).
  CurbAnchor(const CurbAnchorOptions& options, CurbSide curb_side)
      : options_(options), side_(SideSign(curb_side)) {}

  /// One cycle. `pose` is the odometry-propagated estimate T_map_base (odometer model applied),
  /// `travelled` the path length (m) and `turned` the absolute heading change (rad) since the
  /// last call, `observation` this cycle's guide line, `use_reading` false while the robot is
  /// not following the curb (turning at a corner, driven blind by hand, line lost): then only
  /// the uncertainty grows. Returns the corrected estimate; the caller carries on dead
  /// reckoning from it.
  ///
  /// The line is kept across a gap (a stretch without curb colour driven blind): if the curb
  /// beyond it lies on the same line, its readings pass the gate and correct what the blind
  /// driving added. Readings that fail the gate bend_after times in a row (a corner turned, a
  /// new curb) end the stretch; a frontal "curb ahead" reading is not used (the corner bends
  /// the lateral line near it).
  Pose2 Update(const Pose2& pose, double travelled, double turned,
               const GuideObservation& observation, bool use_reading = true);
  /// Drops the line; the next readings place a new one after settle_distance.
  void EndStretch();
  /// Anchors on a line known beforehand (the guide phase's taught curb, from the map), with
  /// the 1-σ uncertainty (m, rad) of the estimate's offset from it and heading relative to it.
  void AnchorTo(const CurbLine& line, double offset_sigma, double heading_sigma);
  /// Swaps to the next known line and keeps the present uncertainty (consecutive segments of
  /// one taught curb).
  void SwitchLine(const CurbLine& line);

  State state() const { return state_; }
  /// The current stretch's line (meaningful when anchored).
  const CurbLine& line() const { return line_; }
  /// Lines placed so far, in order (for figures and tests).
  const std::vector<CurbLine>& lines() const { return lines_; }
  int readings_used() const { return readings_used_; }
  int readings_rejected() const { return readings_rejected_; }
  /// 1-σ of the heading relative to the current line (rad).
  double heading_sigma() const;

 private:
  struct SettleReading {
    Eigen::Vector2d position;
    double direction;  // θ + γ: the line's direction as this reading sees it
    double distance;
  };
  void TryPlaceLine();
  double Side() const { return side_; }

  CurbAnchorOptions options_;
  double side_;  // +1: curb on the right
  State state_ = State::kSettling;
  // The first stretch starts beside a straight curb (the start pose lies beside the route's
  // first segment), so its line is placed from the first readings.
  double stretch_travelled_ = std::numeric_limits<double>::infinity();
  std::vector<SettleReading> settle_;
  CurbLine line_;
  std::vector<CurbLine> lines_;
  Eigen::Matrix2d covariance_ = Eigen::Matrix2d::Zero();  // of (offset y, heading ψ)
  int rejected_in_row_ = 0;
  int readings_used_ = 0, readings_rejected_ = 0;
};

}  // namespace omniguide::nav
