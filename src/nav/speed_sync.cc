#include "omniguide/nav/speed_sync.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace omniguide::nav {

const char* ToString(GapRegion region) {
  switch (region) {
    case GapRegion::kNear:
      return "near";
    case GapRegion::kMiddle:
      return "middle";
    case GapRegion::kFar:
      return "far";
    case GapRegion::kTooFar:
      return "too far";
  }
  return "?";
}

const char* ToString(SyncCommand command) {
  switch (command) {
    case SyncCommand::kAccelerate:
      return "accelerate";
    case SyncCommand::kDefaultSpeed:
      return "default speed";
    case SyncCommand::kSlowDown:
      return "slow down";
    case SyncCommand::kStop:
      return "stop";
  }
  return "?";
}

SyncCommand CommandFor(GapRegion region) {
  switch (region) {
    case GapRegion::kNear:
      return SyncCommand::kAccelerate;
    case GapRegion::kMiddle:
      return SyncCommand::kDefaultSpeed;
    case GapRegion::kFar:
      return SyncCommand::kSlowDown;
    case GapRegion::kTooFar:
      return SyncCommand::kStop;
  }
  return SyncCommand::kStop;
}

bool SpeedSyncOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(first_transducer >= 0 && last_transducer < robot::kSonarCount &&
        first_transducer <= last_transducer)) {
    return fail("speed sync: transducers must be 0-15, first <= last");
  }
  if (!(min_range > 0.0 && detect_range > min_range && lane_half_width > 0.0 &&
        max_reading_age > 0.0 && window > 0.0)) {
    return fail("speed sync: ranges, lane, reading age and window must be > 0 (min < detect)");
  }
  if (!(near_below > 0.0 && near_below < far_above && far_above < too_far_above &&
        hysteresis >= 0.0 && hysteresis < far_above - near_below && dwell >= 0.0 &&
        confirm >= 0.0)) {
    return fail("speed sync: regions need 0 < near < far < too far, hysteresis below the middle");
  }
  if (!(min_speed > 0.0 && min_speed <= default_speed && default_speed <= max_speed)) {
    return fail("speed sync: speeds need 0 < min <= default <= max");
  }
  if (!(gap_target > near_below && gap_target < far_above && gap_gain >= 0.0 && adapt_rate >= 0.0 &&
        accelerate_by >= 0.0 && slow_fraction > 0.0 && slow_fraction < 1.0)) {
    return fail("speed sync: gap target inside the middle, gains >= 0, slow fraction in (0, 1)");
  }
  if (!(fast_window > 0.0 && fast_window < window && growing_rate > 0.0)) {
    return fail("speed sync: fast window in (0, window), growing rate > 0");
  }
  if (!(max_acceleration > 0.0 && max_deceleration > 0.0 && max_jerk > 0.0 && lost_timeout > 0.0 &&
        resume_after >= 0.0)) {
    return fail("speed sync: acceleration, jerk and timeouts must be > 0");
  }
  return true;
}

SpeedSync::SpeedSync(const SpeedSyncOptions& options,
                     const std::array<robot::SonarMount, robot::kSonarCount>& ring,
                     double rear_offset)
    : options_(options), ring_(ring), rear_offset_(rear_offset) {
  used_stamp_.fill(-1.0);
  state_.default_speed = options_.default_speed;
}

GapRegion SpeedSync::Classify(double gap) const {
  // Bound k lies between region k − 1 and region k. The current region keeps a bound's side
  // until the gap is hysteresis / 2 past it.
  const double bounds[3] = {options_.near_below, options_.far_above, options_.too_far_above};
  const int current = static_cast<int>(state_.region);
  const double half = 0.5 * options_.hysteresis;
  int region = 0;
  for (int k = 1; k <= 3; ++k) {
    const double bound = bounds[k - 1] + (current >= k ? -half : half);
    if (gap > bound) region = k;
  }
  return static_cast<GapRegion>(region);
}

void SpeedSync::HoldSpeed(double speed) {
  state_.speed = std::max(0.0, speed);
  state_.acceleration = 0.0;
}

const SpeedSyncState& SpeedSync::Update(const robot::SonarScan& scan, robot::Time now, double dt) {
  dt = std::max(dt, 0.0);
  // Alg. 6.1 Steps 1–2 (4–5): new readings of sonars 9–14 in the detectable range, in the lane
  // behind the robot, as gaps from the rear edge along the robot's axis.
  for (int i = options_.first_transducer; i <= options_.last_transducer; ++i) {
    const robot::Time stamp = scan.stamps[i];
    if (stamp <= used_stamp_[i] || now - stamp > options_.max_reading_age) continue;
    used_stamp_[i] = stamp;
    const std::optional<double>& range = scan.ranges[i];
    if (!range || !std::isfinite(*range) || *range < options_.min_range ||
        *range > options_.detect_range) {
      continue;  // un-detected
    }
    const robot::SonarMount& mount = ring_[i];
    const Eigen::Vector2d echo =
        mount.position_base +
        *range * Eigen::Vector2d(std::cos(mount.heading), std::sin(mount.heading));
    if (std::abs(echo.y()) > options_.lane_half_width || echo.x() > -rear_offset_ * 0.5) continue;
    window_.push_back({stamp, std::max(0.0, -echo.x() - rear_offset_)});
    last_seen_ = stamp;
  }
  while (!window_.empty() && now - window_.front().stamp > options_.window) window_.pop_front();

  state_.readings = static_cast<int>(window_.size());
  const GapRegion before = state_.region;
  state_.gap.reset();
  state_.gap_fast.reset();
  if (!window_.empty()) {
    std::vector<double> gaps;
    int fast_count = 0;
    double fast = 1e9;
    for (const Reading& r : window_) {
      gaps.push_back(r.gap);
      if (now - r.stamp <= options_.fast_window) {
        ++fast_count;
        fast = std::min(fast, r.gap);
      }
    }
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    state_.gap = gaps[gaps.size() / 2];
    if (fast_count >= 2) state_.gap_fast = fast;
  }
  // How fast the nearest recent echo moves away (m/s), over about the fast window.
  state_.gap_rate = 0.0;
  if (state_.gap_fast) {
    fast_history_.emplace_back(now, *state_.gap_fast);
    while (fast_history_.size() > 1 &&
           now - fast_history_[1].first >= options_.fast_window + 0.05) {
      fast_history_.pop_front();
    }
    const auto& [t_then, gap_then] = fast_history_.front();
    if (now - t_then > 1e-6) state_.gap_rate = (*state_.gap_fast - gap_then) / (now - t_then);
  } else {
    fast_history_.clear();
  }
  // Nobody seen yet is not "lost": the robot waits for its person to step up.
  state_.person_lost = last_seen_ && now - *last_seen_ > options_.lost_timeout;

  // Step 3 (6): the region, with hysteresis; a faster region only after `dwell` in this one.
  // Nobody in view (yet not lost) counts as far: slow down while waiting for an echo.
  GapRegion region = state_.region;
  if (state_.person_lost) {
    region = GapRegion::kTooFar;
  } else if (!state_.gap) {
    region = std::max(state_.region, GapRegion::kFar);
  } else {
    region = Classify(*state_.gap);
    if (state_.gap_fast) region = std::max(region, Classify(*state_.gap_fast));
  }
  // Farther than now, from the fast check: at once (it can only be the person moving away).
  const bool fast_farther =
      state_.gap_fast && region > state_.region && Classify(*state_.gap_fast) >= region;
  // A change must hold for `confirm` and come `dwell` after the last one (a swinging leg's
  // single short reading does not flip the command); only "too far" acts at once.
  if (region != candidate_) {
    candidate_ = region;
    candidate_since_ = now;
  }
  if (region != state_.region && region != GapRegion::kTooFar && !fast_farther &&
      (now - candidate_since_ < options_.confirm || now - region_since_ < options_.dwell)) {
    region = state_.region;
  }
  state_.region_changed = region != before;
  if (state_.region_changed) region_since_ = now;
  state_.region = region;

  // Stop and wait at too far (or lost); go again once the person is back within the middle
  // region's far bound (near counts: someone standing close behind a waiting robot is there).
  if (region == GapRegion::kTooFar) state_.waiting = true;
  const bool middle = region <= GapRegion::kMiddle && state_.gap;
  if (middle && !in_middle_) middle_since_ = now;
  in_middle_ = middle;
  if (state_.waiting && middle && now - middle_since_ >= options_.resume_after) {
    state_.waiting = false;
  }

  // Table 6.1.
  state_.command = state_.waiting ? SyncCommand::kStop : CommandFor(region);
  double target = 0.0;
  switch (state_.command) {
    case SyncCommand::kAccelerate:
      target = state_.default_speed + options_.accelerate_by;
      break;
    case SyncCommand::kDefaultSpeed: {
      // The default adapts to the person: a gap that stays long (short) lowers (raises) it.
      const double error = *state_.gap - options_.gap_target;
      state_.default_speed = std::clamp(state_.default_speed - options_.adapt_rate * error * dt,
                                        options_.min_speed, options_.max_speed);
      target = state_.default_speed - options_.gap_gain * error;
      break;
    }
    case SyncCommand::kSlowDown:
      // Still falling back (the person stopped): slow down to a stand; else ease off.
      target = state_.gap_rate > options_.growing_rate
                   ? 0.0
                   : options_.slow_fraction * state_.default_speed;
      break;
    case SyncCommand::kStop:
      target = 0.0;
      break;
  }
  target = std::clamp(target, 0.0, options_.max_speed);
  state_.target_speed = target;

  // Jerk-limited approach: the acceleration that can still fall to zero, under the jerk
  // limit, by the time the speed reaches the target (a = √(2·J·|e|)), capped by the comfort
  // limits, reached from the present acceleration at most J·dt away.
  if (dt > 0.0) {
    const double error = target - state_.speed;
    const double limit = error >= 0.0 ? options_.max_acceleration : options_.max_deceleration;
    const double wanted =
        std::copysign(std::min(limit, std::sqrt(2.0 * options_.max_jerk * std::abs(error))), error);
    double a = state_.acceleration + std::clamp(wanted - state_.acceleration,
                                                -options_.max_jerk * dt, options_.max_jerk * dt);
    a = std::clamp(a, -options_.max_deceleration, options_.max_acceleration);
    double speed = state_.speed + a * dt;
    if ((error >= 0.0 && speed > target) || (error < 0.0 && speed < target)) {
      // Arriving: land on the target if the jerk limit allows, else as near as it does.
      a = std::clamp(error / dt, state_.acceleration - options_.max_jerk * dt,
                     state_.acceleration + options_.max_jerk * dt);
      speed = state_.speed + a * dt;
    }
    state_.speed = std::max(0.0, speed);
    state_.acceleration = a;
  }
  return state_;
}

}  // namespace omniguide::nav
