#include "omniguide/nav/curb_anchor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "omniguide/core/units.h"

namespace omniguide::nav {
namespace {

// A robot beside a straight curb in the plane, its odometer with a random heading walk, and
// guide-line readings from the truth with Gaussian noise: an independent model of what the
// anchor assumes, to check it removes the walk and nothing else.
class CurbWorld {
 public:
  // Curb on the robot's right along the line through `curb_point` in direction `curb_direction`.
  CurbWorld(unsigned seed, double heading_walk)
      : rng_(seed), heading_walk_(heading_walk), estimate_(truth_) {}

  void SetCurb(const Eigen::Vector2d& point, double direction) {
    curb_point_ = point;
    curb_direction_ = direction;
  }
  // Drives ds ahead while turning by dtheta; odometry sees the turn with a random error.
  void Drive(double ds, double dtheta) {
    const double mid = truth_.yaw + 0.5 * dtheta;
    truth_ = {truth_.x + ds * std::cos(mid), truth_.y + ds * std::sin(mid),
              WrapAngle(truth_.yaw + dtheta)};
    const double error = heading_walk_ * std::sqrt(std::abs(dtheta)) * unit_(rng_);
    const double odo_dtheta = dtheta - error;
    const Pose2 motion{ds * std::cos(0.5 * odo_dtheta), ds * std::sin(0.5 * odo_dtheta),
                       odo_dtheta};
    estimate_ = estimate_ * motion;
    odometry_ = odometry_ * motion;
    travelled_ = ds;
    turned_ = std::abs(odo_dtheta);
  }
  // The truth turns by `angle` and the odometer does not notice.
  void Skew(double angle) { truth_.yaw = WrapAngle(truth_.yaw + angle); }
  GuideObservation Read(double gamma_noise, double distance_noise) {
    GuideObservation o;
    o.found = true;
    o.gamma = WrapAngle(curb_direction_ - truth_.yaw) + gamma_noise * unit_(rng_);
    const Eigen::Vector2d left(-std::sin(curb_direction_), std::cos(curb_direction_));
    o.distance = (truth_.translation() - curb_point_).dot(left) + distance_noise * unit_(rng_);
    return o;
  }
  void Anchor(CurbAnchor& anchor, const GuideObservation& o, bool use = true) {
    estimate_ = anchor.Update(estimate_, travelled_, turned_, o, use);
  }
  // A weaving curb follower: small steering either way, as the real one does.
  void Weave(double ds, int k) { Drive(ds, 0.01 * std::sin(0.7 * k)); }

  const Pose2& truth() const { return truth_; }
  const Pose2& estimate() const { return estimate_; }
  const Pose2& odometry() const { return odometry_; }
  double EstimateError() const { return (estimate_.translation() - truth_.translation()).norm(); }
  double OdometryError() const { return (odometry_.translation() - truth_.translation()).norm(); }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  double heading_walk_;
  Pose2 truth_{0.0, 0.0, 0.0};
  Pose2 estimate_, odometry_;
  double travelled_ = 0.0, turned_ = 0.0;
  Eigen::Vector2d curb_point_{0.0, -1.0};
  double curb_direction_ = 0.0;
};

constexpr double kStep = 0.09;  // m per cycle (0.45 m/s at 5 Hz)

TEST(CurbAnchorTest, DefaultsAreValidAndBadOptionsNamed) {
  std::string error;
  EXPECT_TRUE(CurbAnchorOptions{}.IsValid(&error)) << error;
  CurbAnchorOptions bad;
  bad.gamma_sigma = 0.0;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("gamma_sigma"), std::string::npos) << error;
  bad = {};
  bad.settle_readings = 1;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("settle"), std::string::npos) << error;
  bad = {};
  bad.heading_walk = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bad.IsValid(&error));
}

TEST(CurbAnchorTest, StopsTheHeadingWalkAlongAStraightCurb) {
  // 40 m of weaving beside the curb with a heading walk twice the reference's (the anchor told
  // so), so that odometry alone ends well off; the readings carry the measured guide-line
  // noise. The heading error must stay what it was when the line was placed.
  constexpr double kWalk = 0.015;
  CurbWorld world(7, kWalk);
  CurbAnchorOptions options;
  options.heading_walk = kWalk;
  CurbAnchor anchor(options, CurbSide::kRight);
  double worst_heading_drift = 0.0, worst_offset_error = 0.0, drift_sq = 0.0, sigma_sum = 0.0;
  double late_drift_sum = 0.0;
  int anchored_cycles = 0, late_cycles = 0;
  for (int k = 0; k < 450; ++k) {
    world.Weave(kStep, k);
    const GuideObservation reading = world.Read(0.005, 0.007);
    world.Anchor(anchor, reading);
    if (anchor.state() != CurbAnchor::State::kAnchored) continue;
    // The line's direction error (the true curb runs along +x) is the heading error it fixes.
    const double heading_error = WrapAngle(world.estimate().yaw - world.truth().yaw);
    const double drift = heading_error - anchor.line().direction;
    worst_heading_drift = std::max(worst_heading_drift, std::abs(drift));
    drift_sq += drift * drift;
    sigma_sum += anchor.heading_sigma();
    ++anchored_cycles;
    if (k >= 300) {
      late_drift_sum += drift;
      ++late_cycles;
    }
    // The estimate's offset from its line is the true offset from the curb.
    const Eigen::Vector2d left(-std::sin(anchor.line().direction),
                               std::cos(anchor.line().direction));
    const double offset = (world.estimate().translation() - anchor.line().point).dot(left);
    worst_offset_error = std::max(worst_offset_error, std::abs(offset - (world.truth().y + 1.0)));
  }
  EXPECT_EQ(anchor.lines().size(), 1u);
  EXPECT_EQ(anchor.readings_rejected(), 0);
  // The drift stays at the filter's own 1-σ and has no trend (the last third averages out).
  ASSERT_GT(anchored_cycles, 400);
  const double mean_sigma = sigma_sum / anchored_cycles;
  EXPECT_LT(mean_sigma, 0.005);
  EXPECT_LT(std::sqrt(drift_sq / anchored_cycles), 1.5 * mean_sigma);
  EXPECT_LT(worst_heading_drift, 5.0 * mean_sigma);
  EXPECT_LT(std::abs(late_drift_sum / late_cycles), 0.003);
  EXPECT_LT(worst_offset_error, 0.015);
  // The line sits where the curb is, its direction as good as the odometer over the first
  // readings; odometry alone is decimetres off sideways by the end, the anchored estimate a
  // fraction of that (what is left is the line's direction error times the distance). Along track
  // nothing changes (the curb says nothing about it).
  EXPECT_NEAR(anchor.lines().front().point.y(), -1.0, 0.01);
  EXPECT_LT(std::abs(anchor.line().direction), 0.01);
  const double odometry_cross = std::abs(world.odometry().y - world.truth().y);
  const double anchored_cross = std::abs(world.estimate().y - world.truth().y);
  EXPECT_GT(odometry_cross, 0.4);
  EXPECT_LT(anchored_cross, 0.5 * odometry_cross);
  EXPECT_NEAR(world.estimate().x, world.odometry().x, 0.06);
}

TEST(CurbAnchorTest, MirrorImageForACurbOnTheLeft) {
  CurbWorld world(8, 0.0075);
  // Curb 1 m to the left: the reading's distance is measured toward the right of the line.
  world.SetCurb({0.0, 1.0}, 0.0);
  CurbAnchor anchor(CurbAnchorOptions{}, CurbSide::kLeft);
  for (int k = 0; k < 300; ++k) {
    world.Weave(kStep, k);
    GuideObservation o = world.Read(0.005, 0.007);
    o.distance = -o.distance;  // Read() measures toward the line's left
    world.Anchor(anchor, o);
  }
  EXPECT_EQ(anchor.readings_rejected(), 0);
  EXPECT_NEAR(anchor.line().point.y(), 1.0, 0.01);
  EXPECT_LT(std::abs(WrapAngle(world.estimate().yaw - world.truth().yaw) - anchor.line().direction),
            0.004);
}

TEST(CurbAnchorTest, ACornerEndsTheStretchAndANewLineIsPlacedPastIt) {
  CurbWorld world(9, 0.0075);
  CurbAnchorOptions options;
  CurbAnchor anchor(options, CurbSide::kRight);
  for (int k = 0; k < 100; ++k) {
    world.Weave(kStep, k);
    world.Anchor(anchor, world.Read(0.005, 0.007));
  }
  ASSERT_EQ(anchor.state(), CurbAnchor::State::kAnchored);
  // Turn 90° left in place (readings unused while turning), then follow the new curb, 1 m
  // to the right of the new heading.
  for (int k = 0; k < 30; ++k) {
    world.Drive(0.0, (kPi / 2.0) / 30.0);
    world.Anchor(anchor, {}, /*use=*/false);
  }
  world.SetCurb(world.truth().translation() + Eigen::Vector2d(1.0, 0.0), kPi / 2.0);
  int cycles_to_new_line = -1;
  for (int k = 0; k < 200; ++k) {
    world.Weave(kStep, k);
    world.Anchor(anchor, world.Read(0.005, 0.007));
    if (cycles_to_new_line < 0 && anchor.lines().size() == 2) cycles_to_new_line = k;
  }
  ASSERT_EQ(anchor.lines().size(), 2u);
  EXPECT_EQ(anchor.state(), CurbAnchor::State::kAnchored);
  // bend_after readings rejected against the old line, then settle_distance driven and
  // settle_readings averaged.
  EXPECT_GE(anchor.readings_rejected(), options.bend_after);
  EXPECT_GE(cycles_to_new_line * kStep, options.settle_distance);
  EXPECT_NEAR(anchor.lines().back().direction, kPi / 2.0, 0.03);  // the turn's error stays
}

// Follows 13.5 m, drives 10 m blind (no readings) after a 0.2° heading error the odometer
// does not see, then follows the curb beyond the gap, which lies `beyond_offset` m off the
// first one's line. Returns the cross-track errors at the gap's end and at the end.
struct GapRun {
  double blind_offset_error, final_offset_error;  // m: |offset from the line − true offset|
  std::size_t lines;
};
GapRun DriveAcrossAGap(double beyond_offset) {
  CurbWorld world(10, 0.0075);
  CurbAnchor anchor(CurbAnchorOptions{}, CurbSide::kRight);
  const auto offset_error = [&](double curb_y) {
    const Eigen::Vector2d left(-std::sin(anchor.line().direction),
                               std::cos(anchor.line().direction));
    const double offset = (world.estimate().translation() - anchor.line().point).dot(left);
    return std::abs(offset - (world.truth().y - curb_y));
  };
  for (int k = 0; k < 150; ++k) {
    world.Weave(kStep, k);
    world.Anchor(anchor, world.Read(0.005, 0.007));
  }
  world.Skew(DegToRad(0.2));
  for (int k = 0; k < 110; ++k) {
    world.Drive(kStep, 0.0);
    world.Anchor(anchor, {}, /*use=*/false);
  }
  GapRun run{offset_error(-1.0), 0.0, 0};
  world.SetCurb({0.0, -1.0 - beyond_offset}, 0.0);
  for (int k = 0; k < 150; ++k) {
    world.Weave(kStep, k);
    world.Anchor(anchor, world.Read(0.005, 0.007));
  }
  run.final_offset_error = offset_error(-1.0 - beyond_offset);
  run.lines = anchor.lines().size();
  return run;
}

TEST(CurbAnchorTest, TheSameCurbAfterAGapCorrectsTheBlindDrive) {
  // 0.2° over 10 m: 3.5 cm off the line at the gap's end; the readings beyond it correct that.
  const GapRun same = DriveAcrossAGap(0.0);
  EXPECT_EQ(same.lines, 1u) << "the curb beyond the gap is the same line";
  EXPECT_GT(same.blind_offset_error, 0.02);
  EXPECT_LT(same.final_offset_error, 0.3 * same.blind_offset_error);
  // A curb 0.5 m further out is another line: rejected, then a new one placed.
  const GapRun other = DriveAcrossAGap(0.5);
  EXPECT_EQ(other.lines, 2u);
  EXPECT_LT(other.final_offset_error, 0.02);
}

TEST(CurbAnchorTest, IgnoresUnusableReadingsAndCanBeSwitchedOff) {
  CurbWorld world(11, 0.0075);
  CurbAnchor anchor(CurbAnchorOptions{}, CurbSide::kRight);
  for (int k = 0; k < 50; ++k) {
    world.Weave(kStep, k);
    world.Anchor(anchor, world.Read(0.005, 0.007));
  }
  const int used = anchor.readings_used();
  GuideObservation nan_reading = world.Read(0.0, 0.0);
  nan_reading.gamma = std::numeric_limits<double>::quiet_NaN();
  GuideObservation ahead = world.Read(0.0, 0.0);
  ahead.ahead = true;
  ahead.distance += 0.5;  // near a corner the lateral reading bends
  GuideObservation lost;
  for (const GuideObservation& o : {nan_reading, ahead, lost}) {
    world.Weave(kStep, 0);
    world.Anchor(anchor, o);
    EXPECT_TRUE(std::isfinite(world.estimate().x) && std::isfinite(world.estimate().yaw));
  }
  EXPECT_EQ(anchor.readings_used(), used);
  EXPECT_EQ(anchor.readings_rejected(), 0);

  CurbAnchorOptions off;
  off.enabled = false;
  CurbAnchor disabled(off, CurbSide::kRight);
  const Pose2 pose{1.0, 2.0, 0.3};
  const Pose2 same = disabled.Update(pose, kStep, 0.0, world.Read(0.0, 0.0));
  EXPECT_EQ(same.x, pose.x);
  EXPECT_EQ(same.y, pose.y);
  EXPECT_EQ(same.yaw, pose.yaw);
  EXPECT_TRUE(disabled.lines().empty());
}

}  // namespace
}  // namespace omniguide::nav
