#include "omniguide/nav/curb_anchor.h"

#include <Eigen/LU>
#include <cmath>

namespace omniguide::nav {
namespace {

Eigen::Vector2d LeftOf(double direction) { return {-std::sin(direction), std::cos(direction)}; }

}  // namespace

bool CurbAnchorOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(gamma_sigma > 0.0 && distance_sigma > 0.0)) {
    return fail("curb anchor: guide-line noise (gamma_sigma, distance_sigma) must be > 0");
  }
  if (!(heading_walk >= 0.0 && heading_walk_per_metre >= 0.0 && lateral_walk_per_metre >= 0.0)) {
    return fail("curb anchor: odometry random walks must be >= 0");
  }
  if (!(settle_distance >= 0.0 && settle_readings >= 2 && settle_spread > 0.0)) {
    return fail("curb anchor: settle distance >= 0, >= 2 settle readings, spread > 0");
  }
  if (!(gate > 0.0 && bend_after >= 1)) {
    return fail("curb anchor: gate > 0 and bend_after >= 1");
  }
  return true;
}

void CurbAnchor::EndStretch() {
  state_ = State::kSettling;
  stretch_travelled_ = 0.0;
  settle_.clear();
  rejected_in_row_ = 0;
}

void CurbAnchor::AnchorTo(const CurbLine& line, double offset_sigma, double heading_sigma) {
  line_ = line;
  covariance_ =
      Eigen::Vector2d(offset_sigma * offset_sigma, heading_sigma * heading_sigma).asDiagonal();
  state_ = State::kAnchored;
  settle_.clear();
  rejected_in_row_ = 0;
}

void CurbAnchor::SwitchLine(const CurbLine& line) {
  if (state_ != State::kAnchored) return;
  line_ = line;
}

double CurbAnchor::heading_sigma() const { return std::sqrt(std::max(0.0, covariance_(1, 1))); }

void CurbAnchor::TryPlaceLine() {
  const std::size_t needed = static_cast<std::size_t>(options_.settle_readings);
  while (settle_.size() >= needed) {
    // Two estimates of the line's direction, combined by their variances: the mean of the
    // readings' θ + γ (each σ_γ), and the direction of the curb points they put down (each
    // reading's point σ_d off the line, spread along the distance driven).
    double sum = 0.0, sum_sq = 0.0;
    for (const SettleReading& r : settle_) {
      const double dev = WrapAngle(r.direction - settle_.front().direction);
      sum += dev;
      sum_sq += dev * dev;
    }
    const double n = static_cast<double>(settle_.size());
    const double mean = sum / n;
    const double spread = std::sqrt(std::max(0.0, sum_sq / n - mean * mean));
    if (spread > options_.settle_spread) {
      settle_.erase(settle_.begin());  // still near a bend: slide on
      continue;
    }
    const double from_gamma = WrapAngle(settle_.front().direction + mean);
    const double gamma_variance = options_.gamma_sigma * options_.gamma_sigma / n;
    const Eigen::Vector2d toward_sidewalk_guess = Side() * LeftOf(from_gamma);
    std::vector<Eigen::Vector2d> curb_points;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const SettleReading& r : settle_) {
      curb_points.push_back(r.position - r.distance * toward_sidewalk_guess);
      centroid += curb_points.back();
    }
    centroid /= n;
    // Least squares of the points' offsets against their positions along from_gamma.
    const Eigen::Vector2d along(std::cos(from_gamma), std::sin(from_gamma));
    double s_tt = 0.0, s_tn = 0.0;
    for (const Eigen::Vector2d& q : curb_points) {
      const double t = (q - centroid).dot(along);
      const double normal = (q - centroid).dot(LeftOf(from_gamma));
      s_tt += t * t;
      s_tn += t * normal;
    }
    double direction = from_gamma, direction_variance = gamma_variance;
    if (s_tt > 0.0) {
      const double fit_variance = options_.distance_sigma * options_.distance_sigma / s_tt;
      const double from_points = WrapAngle(from_gamma + std::atan(s_tn / s_tt));
      const double w = gamma_variance / (gamma_variance + fit_variance);  // weight of the fit
      direction = WrapAngle(from_gamma + w * WrapAngle(from_points - from_gamma));
      direction_variance = gamma_variance * fit_variance / (gamma_variance + fit_variance);
    }
    line_.direction = direction;
    // Each reading puts the line d beyond the axle, on the curb's side.
    const Eigen::Vector2d toward_sidewalk = Side() * LeftOf(line_.direction);
    Eigen::Vector2d point = Eigen::Vector2d::Zero();
    for (const SettleReading& r : settle_) point += r.position - r.distance * toward_sidewalk;
    line_.point = point / n;
    lines_.push_back(line_);
    // The line came from these readings: the robot's offset and heading relative to it are
    // known to the readings' noise over their count.
    covariance_ =
        Eigen::Vector2d(options_.distance_sigma * options_.distance_sigma / n, direction_variance)
            .asDiagonal();
    state_ = State::kAnchored;
    settle_.clear();
    return;
  }
}

Pose2 CurbAnchor::Update(const Pose2& pose, double travelled, double turned,
                         const GuideObservation& observation, bool use_reading) {
  if (!options_.enabled) return pose;
  travelled = std::max(0.0, travelled);
  turned = std::abs(turned);
  // A frontal "curb ahead" means a corner is near, and near it the lateral line bends.
  const bool usable = use_reading && observation.found && !observation.ahead &&
                      std::isfinite(observation.gamma) && std::isfinite(observation.distance) &&
                      observation.distance > 0.0;
  if (state_ == State::kSettling) {
    stretch_travelled_ += travelled;
    if (usable && stretch_travelled_ >= options_.settle_distance) {
      settle_.push_back(
          {pose.translation(), WrapAngle(pose.yaw + observation.gamma), observation.distance});
      TryPlaceLine();
    }
    return pose;
  }

  // Prediction: the state is (y, ψ), y the offset from the line toward the sidewalk (what d
  // measures), ψ = θ − φ the heading relative to it (what −γ measures). Odometry already
  // moved the pose; only the covariance grows. dy/ds = sin ψ on the sidewalk side.
  const Eigen::Vector2d toward_sidewalk = Side() * LeftOf(line_.direction);
  const double offset = (pose.translation() - line_.point).dot(toward_sidewalk);
  const double relative_heading = WrapAngle(pose.yaw - line_.direction);
  Eigen::Matrix2d F;
  F << 1.0, Side() * travelled * std::cos(relative_heading), 0.0, 1.0;
  const Eigen::Matrix2d Q =
      Eigen::Vector2d(
          options_.lateral_walk_per_metre * options_.lateral_walk_per_metre * travelled,
          options_.heading_walk * options_.heading_walk * turned +
              options_.heading_walk_per_metre * options_.heading_walk_per_metre * travelled)
          .asDiagonal();
  covariance_ = F * covariance_ * F.transpose() + Q;
  if (!usable) return pose;

  // Measurement z = (d, −γ), H = I.
  const Eigen::Vector2d innovation(observation.distance - offset,
                                   WrapAngle(-observation.gamma - relative_heading));
  const Eigen::Matrix2d R = Eigen::Vector2d(options_.distance_sigma * options_.distance_sigma,
                                            options_.gamma_sigma * options_.gamma_sigma)
                                .asDiagonal();
  const Eigen::Matrix2d S = covariance_ + R;
  const Eigen::Matrix2d S_inverse = S.inverse();
  if (innovation.dot(S_inverse * innovation) > options_.gate) {
    ++readings_rejected_;
    if (++rejected_in_row_ >= options_.bend_after) EndStretch();  // the curb bends here
    return pose;
  }
  rejected_in_row_ = 0;
  ++readings_used_;
  const Eigen::Matrix2d K = covariance_ * S_inverse;
  const Eigen::Vector2d correction = K * innovation;
  covariance_ = (Eigen::Matrix2d::Identity() - K) * covariance_;
  const Eigen::Vector2d moved = pose.translation() + correction.x() * toward_sidewalk;
  return {moved.x(), moved.y(), WrapAngle(pose.yaw + correction.y())};
}

}  // namespace omniguide::nav
