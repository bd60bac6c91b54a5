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
        max_reading_age > 0.0)) {
    return fail("speed sync: ranges, lane and reading age must be > 0 (min < detect)");
  }
  if (!(reading_sigma > 0.0 && person_acceleration_sigma > 0.0 && gate_sigmas > 0.0 &&
        max_jump > 0.0 && reseed_after >= 1)) {
    return fail("speed sync: filter sigmas, gate and jump must be > 0, reseed after >= 1");
  }
  if (!(near_below > 0.0 && near_below < far_above && far_above < too_far_above &&
        hysteresis >= 0.0 && hysteresis < far_above - near_below && dwell >= 0.0 &&
        confirm >= 0.0)) {
    return fail("speed sync: regions need 0 < near < far < too far, hysteresis below the middle");
  }
  if (!(default_speed > 0.0 && default_speed <= max_speed && standing_below >= 0.0 &&
        walking_above >= standing_below && walking_above < default_speed && min_speed >= 0.0 &&
        min_speed < default_speed && resume_walking_speed > standing_below)) {
    return fail(
        "speed sync: speeds need 0 <= standing <= walking above < default <= max, 0 <= min "
        "< default, resume walking > standing");
  }
  if (!(gap_target > near_below && gap_target < far_above && gap_gain >= 0.0 &&
        accelerate_by >= 0.0 && slow_fraction > 0.0 && slow_fraction < 1.0)) {
    return fail("speed sync: gap target inside the middle, gains >= 0, slow fraction in (0, 1)");
  }
  if (!(max_acceleration > 0.0 && max_deceleration > 0.0 && max_jerk > 0.0 && view_timeout > 0.0 &&
        lost_timeout >= view_timeout && resume_after >= 0.0 && start_grace >= 0.0 &&
        make_room_after >= 0.0)) {
    return fail("speed sync: acceleration, jerk and timeouts > 0, lost timeout >= view timeout");
  }
  return true;
}

SpeedSync::SpeedSync(const SpeedSyncOptions& options,
                     const std::array<robot::SonarMount, robot::kSonarCount>& ring,
                     double rear_offset)
    : options_(options), ring_(ring), rear_offset_(rear_offset) {
  used_stamp_.fill(-1.0);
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

void SpeedSync::StartOff(robot::Time now) {
  // The route stopped the robot, and a turn in place moves the person out of the lane behind
  // it: the next readings start a fresh track.
  tracking_ = false;
  state_.region = GapRegion::kMiddle;
  away_since_.reset();
  region_since_ = now;
  Resume(now);
}

void SpeedSync::Resume(robot::Time now) {
  if (tracking_ && x_.y() < options_.default_speed) x_.y() = options_.default_speed;
  started_off_at_ = now;
  state_.waiting = false;
  // Wherever the person stood while the robot stopped (beside it after a turn in place), they
  // follow once it moves: the lost timer starts again.
  last_seen_ = now;
}

void SpeedSync::Seed(double gap, double person_speed) {
  tracking_ = true;
  x_ = {gap, person_speed};
  P_ = Eigen::Vector2d(options_.reading_sigma * options_.reading_sigma, 0.5 * 0.5).asDiagonal();
}

void SpeedSync::Predict(robot::Time to, double robot_speed) {
  const double dt = to - filter_time_;
  if (dt <= 0.0) return;
  filter_time_ = to;
  // The gap grows by what the robot drives and shrinks by what the person walks; the person's
  // speed is a random walk (white acceleration of spectral density q²).
  x_.x() += (robot_speed - x_.y()) * dt;
  Eigen::Matrix2d F;
  F << 1.0, -dt, 0.0, 1.0;
  const double q2 = options_.person_acceleration_sigma * options_.person_acceleration_sigma;
  Eigen::Matrix2d Q;
  Q << q2 * dt * dt * dt / 3.0, -q2 * dt * dt / 2.0, -q2 * dt * dt / 2.0, q2 * dt;
  P_ = F * P_ * F.transpose() + Q;
}

const SpeedSyncState& SpeedSync::Update(const robot::SonarScan& scan, robot::Time now, double dt,
                                        double robot_speed) {
  dt = std::max(dt, 0.0);
  robot_speed = std::isfinite(robot_speed) ? std::max(0.0, robot_speed) : state_.speed;
  Track(ReadingsBehind(scan, now), now, robot_speed);
  // Just after starting off (after a turn in place the person steps in behind, possibly
  // through the beams' blind spots) the timers count from the end of the grace.
  const bool getting_going = started_off_at_ && now - *started_off_at_ < options_.start_grace;
  UpdatePerson(now);
  const GapRegion before = state_.region;
  const GapRegion region = UpdateRegion(now, getting_going);
  UpdateWaiting(now, robot_speed, before, region);
  RampTo(TargetSpeed(now, robot_speed, getting_going), dt);
  return state_;
}

std::vector<std::pair<robot::Time, double>> SpeedSync::ReadingsBehind(const robot::SonarScan& scan,
                                                                      robot::Time now) {
  // Alg. 6.1 Steps 1 (4): new readings of sonars 9–14 in the detectable range, in the lane
  // behind the robot, as gaps from the rear edge along the robot's axis; in firing order.
  std::vector<std::pair<robot::Time, double>> readings;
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
    if (std::abs(echo.y()) > options_.lane_half_width || echo.x() > -0.5 * rear_offset_) continue;
    readings.emplace_back(stamp, std::max(0.0, -echo.x() - rear_offset_));
  }
  std::sort(readings.begin(), readings.end());
  return readings;
}

void SpeedSync::Track(std::vector<std::pair<robot::Time, double>> readings, robot::Time now,
                      double robot_speed) {
  // Step 2 (5): the filter instead of one round's average.
  state_.readings = 0;
  if (tracking_ && last_seen_ && now - *last_seen_ > options_.lost_timeout) tracking_ = false;
  if (!tracking_ && !readings.empty()) {
    // A new track (the person back, or after a turn in place) starts at the nearest echo: the
    // person is nearer than whatever else lies in the lane (a curb corner behind the robot),
    // at the speed the robot drives, as if keeping up.
    const auto nearest =
        std::min_element(readings.begin(), readings.end(),
                         [](const auto& a, const auto& b) { return a.second < b.second; });
    Seed(nearest->second, robot_speed);
    filter_time_ = nearest->first;
    readings.erase(readings.begin(), nearest + 1);
    last_seen_ = filter_time_;
    ++state_.readings;
  }
  for (const auto& [stamp, gap] : readings) {
    Predict(stamp, robot_speed);
    const double innovation = gap - x_.x();
    const double s = P_(0, 0) + options_.reading_sigma * options_.reading_sigma;
    // Not the person: too far off the track for the filter's spread, or a jump no walker
    // makes between two readings (the curb or a wall at a corner, a passer-by). Readings that
    // keep disagreeing mean the track is lost: they start a new one. A refused reading much
    // nearer than the track counts double: the person is the nearest thing in the lane, and a
    // track on something further (the curb corner behind the robot after a turn) must give way
    // to them quickly.
    if (innovation * innovation > options_.gate_sigmas * options_.gate_sigmas * s ||
        std::abs(innovation) > options_.max_jump) {
      rejected_in_row_ += innovation < -options_.max_jump ? 2 : 1;
      if (rejected_in_row_ >= options_.reseed_after) {
        Seed(gap, robot_speed);
        filter_time_ = stamp;
        rejected_in_row_ = 0;
        last_seen_ = stamp;
        ++state_.readings;
      }
      continue;
    }
    rejected_in_row_ = 0;
    const Eigen::Vector2d k = P_.col(0) / s;
    x_ += k * innovation;
    P_ -= k * P_.row(0);
    last_seen_ = stamp;
    ++state_.readings;
  }
  if (tracking_) Predict(now, robot_speed);
}

void SpeedSync::UpdatePerson(robot::Time now) {
  // Nobody seen yet is not "lost": the robot waits for its person to step up. Just after
  // starting off the timers count from the end of the grace.
  std::optional<robot::Time> seen = last_seen_;
  if (seen && started_off_at_) seen = std::max(*seen, *started_off_at_ + options_.start_grace);
  state_.person_lost = seen && now - *seen > options_.lost_timeout;
  state_.in_view = seen && now - *seen <= options_.view_timeout;
  if (tracking_) {
    state_.gap = std::max(0.0, x_.x());
    state_.person_speed = std::max(0.0, x_.y());
  } else {
    state_.gap.reset();
    state_.person_speed = 0.0;
  }
}

GapRegion SpeedSync::UpdateRegion(robot::Time now, bool getting_going) {
  // Step 3 (6): the region, with hysteresis; a change must hold for `confirm` and come
  // `dwell` after the last one; "too far" acts without the dwell (and losing the person
  // without the confirmation) while the robot is still asked to move.
  const GapRegion before = state_.region;
  GapRegion region = state_.region;
  if (state_.person_lost) {
    region = GapRegion::kTooFar;
  } else if (!state_.gap) {
    region = std::max(state_.region, GapRegion::kFar);
  } else {
    region = Classify(*state_.gap);
  }
  // (In the grace the robot goes on: only losing the person stops it.)
  if (getting_going && region > GapRegion::kMiddle && !state_.person_lost) {
    region = state_.region;
  }
  // The confirmation counts from when the gap first left the present region, whichever
  // region it is in now: a walker closing in on a robot still in its far region reads near
  // and middle by turns (the legs' swing about the near bound), and restarting the count at
  // each flip would keep the robot in "far" for seconds after they had caught up.
  if (region == state_.region) {
    away_since_.reset();
  } else if (!away_since_) {
    away_since_ = now;
  }
  // ("Too far" skips the dwell only while the robot is still asked to move: once the command
  // is already a stand, stopping sooner changes nothing and would be chatter.)
  const bool urgent = region == GapRegion::kTooFar && state_.target_speed > 0.0;
  if (region != state_.region && ((!state_.person_lost && now - *away_since_ < options_.confirm) ||
                                  (!urgent && now - region_since_ < options_.dwell))) {
    region = state_.region;
  }
  state_.region_changed = region != before;
  if (state_.region_changed) {
    region_since_ = now;
    away_since_.reset();  // a new region: the next departure from it counts afresh
  }
  state_.region = region;
  return region;
}

void SpeedSync::UpdateWaiting(robot::Time now, double robot_speed, GapRegion before,
                              GapRegion region) {
  // Stop and wait at too far (or lost); go again once the person is back within the middle
  // region's far bound (near counts: someone standing close behind a waiting robot is there).
  if (region == GapRegion::kTooFar) state_.waiting = true;
  // A person walking up to a waiting robot counts as back before they reach the middle: the
  // robot takes 3 s to reach a walker's pace at the drive's 0.3 m/s², so it sets off while
  // they are still closing the gap instead of making them stop behind it first.
  const bool walking_up = state_.person_speed - robot_speed >= options_.resume_walking_speed;
  const bool within = (region <= GapRegion::kMiddle || walking_up) && state_.gap && state_.in_view;
  if (within && !in_middle_) middle_since_ = now;
  in_middle_ = within;
  if (state_.waiting && within && now - middle_since_ >= options_.resume_after) {
    state_.waiting = false;
    if (region == GapRegion::kTooFar) {  // walking up from beyond the far region
      state_.region = GapRegion::kFar;
      state_.region_changed = GapRegion::kFar != before;
      region_since_ = now;
      away_since_.reset();
    }
    Resume(now);  // they stood because the robot did: off at the default speed
  }
}

double SpeedSync::TargetSpeed(robot::Time now, double robot_speed, bool getting_going) {
  // Table 6.1, with the person's own speed as the middle region's default.
  const GapRegion region = state_.region;
  state_.command = state_.waiting ? SyncCommand::kStop : CommandFor(region);
  const double walking = tracking_ ? std::max(0.0, x_.y()) : 0.0;
  // The middle's pull toward the target gap. (Without it, inside the middle the robot would
  // keep the person's pace and the person, who keeps more room at a faster pace, theirs to
  // the robot's: the two would slow each other down.) No track, no pull: the middle or far
  // region can still hold for its confirmation after the track is gone (just after a start-
  // off, before the first reading), and then there is no gap to pull on.
  const double pull = state_.gap ? options_.gap_gain * (*state_.gap - options_.gap_target) : 0.0;
  double target = 0.0;
  switch (state_.command) {
    case SyncCommand::kAccelerate:
      // Faster than the person, and than the robot is going: they are pressing on.
      target = std::max(walking, robot_speed) + options_.accelerate_by;
      break;
    case SyncCommand::kDefaultSpeed:
      target = walking - pull;
      break;
    case SyncCommand::kSlowDown:
      // Slower than the person, and never faster than the middle's pull would have it.
      target = std::min(options_.slow_fraction * walking, walking - pull);
      break;
    case SyncCommand::kStop:
      target = 0.0;
      break;
  }
  // A person standing, or out of the sonars' view, is not followed at any speed.
  // (Someone close behind — near, or short of the target gap — is not standing back.)
  if (walking < options_.standing_below) state_.person_standing = true;
  if (walking > options_.walking_above) state_.person_standing = false;
  const bool close =
      region == GapRegion::kNear || (state_.gap && *state_.gap < options_.gap_target);
  if ((state_.person_standing && !close) || !state_.in_view) target = 0.0;
  // Someone standing close behind, whom the middle's pull would make room for: after
  // make_room_after the robot moves off at the slowest guiding speed instead of standing
  // (a person who stopped because the robot did would otherwise wait on it for ever). A
  // person who walks on with it is then followed as usual; one who stands gets the target
  // gap, and the pull ends there.
  const bool crowded = state_.command == SyncCommand::kDefaultSpeed && state_.person_standing &&
                       state_.in_view && pull < 0.0;
  if (!crowded) {
    crowded_since_.reset();
  } else if (!crowded_since_) {
    crowded_since_ = now;
  }
  state_.making_room = crowded && now - *crowded_since_ >= options_.make_room_after &&
                       target > 0.0 && target < options_.min_speed;
  if (state_.making_room) target = options_.min_speed;
  if (target < options_.min_speed) target = 0.0;
  // Just after starting off the person is still getting going (or stepping in behind after a
  // turn): the default speed, unless they are too far or lost; the filter learns their pace.
  if (getting_going && !state_.waiting) target = std::max(target, options_.default_speed);
  target = std::clamp(target, 0.0, options_.max_speed);
  state_.target_speed = target;
  return target;
}

void SpeedSync::RampTo(double target, double dt) {
  // Jerk-limited approach: the acceleration that can still fall to zero, under the jerk
  // limit, by the time the speed reaches the target (a = √(2·J·|e|)), capped by the comfort
  // limits, reached from the present acceleration at most J·dt away.
  if (!(dt > 0.0)) return;
  const double error = target - state_.speed;
  const double limit = error >= 0.0 ? options_.max_acceleration : options_.max_deceleration;
  const double wanted =
      std::copysign(std::min(limit, std::sqrt(2.0 * options_.max_jerk * std::abs(error))), error);
  double a = state_.acceleration + std::clamp(wanted - state_.acceleration, -options_.max_jerk * dt,
                                              options_.max_jerk * dt);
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

}  // namespace omniguide::nav
