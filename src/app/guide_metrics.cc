#include "app/guide_metrics.h"

#include <algorithm>

namespace omniguide::app {

SpeedSyncFigures MeasureSpeedSync(const std::vector<GuideSample>& samples) {
  SpeedSyncFigures f;
  std::vector<double> change_times;
  // s; < 0: the person is not standing with the robot still moving. (Not an optional: GCC 12
  // warns it may be read uninitialised.)
  double person_stood_at = -1.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const GuideSample& s = samples[i];
    if (s.person_walking && s.person_speed > kWalkingSpeed) {
      ++f.walking_cycles;
      if (s.region == nav::GapRegion::kMiddle) ++f.walking_middle;
    }
    // The gap while the person is behind the robot (not stepping aside): the truth (body
    // centre to the rear edge, along the track) and the speed sync's estimate d. (d rides on
    // the legs' mean, ≈ the body's gap less a shank's radius: each reading is either shank.)
    if (s.person_walking || s.person_paused) {
      f.gap_max = std::max(f.gap_max, s.gap_true);
      if (std::isfinite(s.gap_measured)) {
        f.gap_max_estimated = std::max(f.gap_max_estimated, s.gap_measured);
      }
    }
    if (s.region_changed) change_times.push_back(s.time);
    if (i > 0) {
      const GuideSample& before = samples[i - 1];
      const double dt = s.time - before.time;
      if (dt > 0.0) {
        const double a = (s.robot_speed - before.robot_speed) / dt;
        f.acceleration_max = std::max(f.acceleration_max, a);
        f.deceleration_max = std::max(f.deceleration_max, -a);
      }
      // The person came to a stand (a scripted pause): how long until the robot stood too.
      if (s.person_paused && before.person_speed > kStandingSpeed &&
          s.person_speed <= kStandingSpeed && person_stood_at < 0.0 &&
          s.robot_speed > kRobotStandingSpeed) {
        person_stood_at = s.time;
      }
    }
    if (person_stood_at >= 0.0 && s.robot_speed <= kRobotStandingSpeed) {
      f.stop_reaction_max = std::max(f.stop_reaction_max, s.time - person_stood_at);
      person_stood_at = -1.0;
    }
  }
  f.region_changes = static_cast<int>(change_times.size());
  // The most changes in any 1 s window that starts at a change (times are in order).
  for (std::size_t i = 0, j = 0; i < change_times.size(); ++i) {
    j = std::max(j, i);
    while (j < change_times.size() && change_times[j] < change_times[i] + 1.0) ++j;
    f.region_changes_max_per_s = std::max(f.region_changes_max_per_s, static_cast<int>(j - i));
  }
  return f;
}

double StartSettleDistance(const std::vector<GuideSample>& samples, double tolerance,
                           double window) {
  double driven = 0.0, settle = 0.0;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    driven += (samples[i].position - samples[i - 1].position).norm();
    if (driven >= window) break;
    if (samples[i].lateral >= tolerance && samples[i].mode == mission::GuideMode::kCurb) {
      settle = driven;
    }
  }
  return settle;
}

}  // namespace omniguide::app
