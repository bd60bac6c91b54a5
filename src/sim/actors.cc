#include "omniguide/sim/actors.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "omniguide/core/units.h"

namespace omniguide::sim {
namespace {

constexpr double kDefaultWalkingSpeed = 1.0;  // m/s when the world gives no profile
constexpr double kEnclosureClearance = 0.02;  // m between Mirror 1's rim and the enclosure
constexpr double kHandHeight = -0.07;         // m: Z of the palm (CCS), inside Mirror 1's view
constexpr double kPalmRadius = 0.032, kFingerRadius = 0.02;  // m
constexpr double kFingerOffsets[] = {0.042, 0.072};          // m along the axis from the palm

}  // namespace

FollowerModel::FollowerModel(const Follower& follower, const RouteGeometry& route, double lateral,
                             double horizon_s)
    : follower_(follower),
      route_(route),
      lateral_(lateral),
      start_s_(route.Locate(Eigen::Vector2d::Zero()).s) {
  const std::size_t steps = static_cast<std::size_t>(horizon_s / step_) + 2;
  walked_.resize(steps);
  walked_[0] = 0.0;
  for (std::size_t i = 1; i < steps; ++i) {
    const double t = (i - 0.5) * step_;  // midpoint rule
    walked_[i] = walked_[i - 1] + SpeedAt(t) * step_;
  }
}

double FollowerModel::SpeedAt(double time) const {
  for (const auto& [t0, t1] : follower_.pauses) {
    if (time >= t0 && time < t1) return 0.0;
  }
  const auto& profile = follower_.speed;
  if (profile.empty()) return kDefaultWalkingSpeed;
  if (time <= profile.front().first) return profile.front().second;
  if (time >= profile.back().first) return profile.back().second;
  const auto it = std::upper_bound(profile.begin(), profile.end(), time,
                                   [](double t, const auto& sample) { return t < sample.first; });
  const auto& [t1, v1] = *it;
  const auto& [t0, v0] = *(it - 1);
  return v0 + (v1 - v0) * (time - t0) / (t1 - t0);
}

double FollowerModel::ArcLengthAt(double time) const {
  const double clamped = std::clamp(time, 0.0, step_ * (walked_.size() - 1));
  const std::size_t i = std::min(walked_.size() - 2, static_cast<std::size_t>(clamped / step_));
  const double f = clamped / step_ - i;
  return start_s_ - follower_.start_gap + walked_[i] + f * (walked_[i + 1] - walked_[i]);
}

Eigen::Vector2d FollowerModel::PositionAt(double time) const {
  return route_.PointAt(ArcLengthAt(time), lateral_);
}

std::vector<VerticalCylinder> WalkerLegs(const Follower& gait, const Eigen::Vector2d& centre,
                                         double heading, double walked) {
  const Eigen::Vector2d forward(std::cos(heading), std::sin(heading)),
      left(-forward.y(), forward.x());
  // One stride (two steps) per 2·step_length walked; the legs swing in opposite phase.
  const double phase = kPi * walked / gait.step_length;
  const double swing = 0.5 * gait.step_length * std::sin(phase);
  std::vector<VerticalCylinder> legs;
  for (const double side : {1.0, -1.0}) {
    const Eigen::Vector2d foot =
        centre + side * 0.5 * gait.leg_separation * left + side * swing * forward;
    legs.push_back({foot.cast<float>(), static_cast<float>(0.5 * gait.shank_diameter), 0.0f,
                    static_cast<float>(gait.leg_height)});
  }
  return legs;
}

std::optional<double> AppearanceTime(const Presence& presence, double time, double distance,
                                     bool guide_phase) {
  if (presence.guide_only && !guide_phase) return std::nullopt;
  if (presence.from_time) {
    return time >= *presence.from_time ? presence.from_time : std::nullopt;
  }
  if (presence.from_distance) {
    return distance >= *presence.from_distance ? std::optional<double>(time) : std::nullopt;
  }
  return 0.0;
}

std::optional<double> PresentFor(const Presence& presence, std::optional<double> appeared_at,
                                 double time) {
  if (!appeared_at || time < *appeared_at) return std::nullopt;
  const double elapsed = time - *appeared_at;
  if (presence.duration && elapsed >= *presence.duration) return std::nullopt;
  return elapsed;
}

PedestrianState PedestrianAt(const Pedestrian& pedestrian, double elapsed) {
  const std::vector<Eigen::Vector2d>& path = pedestrian.path;
  PedestrianState state;
  state.position = path.front();
  if (path.size() > 1) {
    const Eigen::Vector2d first = path[1] - path[0];
    state.heading = std::atan2(first.y(), first.x());
  }
  double left = std::max(0.0, elapsed - pedestrian.wait) * pedestrian.speed;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector2d step = path[i] - path[i - 1];
    const double length = step.norm();
    state.heading = std::atan2(step.y(), step.x());
    const double along = std::min(left, length);
    state.position = path[i - 1] + step * (along / length);
    state.walked += along;
    left -= along;
    if (left <= 0.0) break;
  }
  return state;
}

std::vector<VerticalCylinder> PedestrianSolids(const Pedestrian& pedestrian, const Follower& gait,
                                               const PedestrianState& state) {
  std::vector<VerticalCylinder> solids =
      WalkerLegs(gait, state.position, state.heading, state.walked);
  solids.push_back({state.position.cast<float>(), static_cast<float>(pedestrian.body_radius),
                    static_cast<float>(gait.leg_height), static_cast<float>(pedestrian.height)});
  return solids;
}

std::vector<VerticalCylinder> FollowerModel::LegsAt(double time) const {
  if (!follower_.enabled) return {};
  const double s = ArcLengthAt(time);
  const double walked = s - start_s_ + follower_.start_gap;
  return WalkerLegs(follower_, route_.PointAt(s, lateral_), route_.HeadingAt(std::max(0.0, s)),
                    walked);
}

const char* ToString(PersonActivity activity) {
  switch (activity) {
    case PersonActivity::kWalking:
      return "walking";
    case PersonActivity::kPaused:
      return "paused";
    case PersonActivity::kSteppingAside:
      return "stepping aside";
    case PersonActivity::kAside:
      return "aside";
    case PersonActivity::kReturning:
      return "returning";
  }
  return "?";
}

namespace {
constexpr double kTrackSpacing = 0.02;  // m between recorded points of the robot's track
// s: the time headway a guided walker keeps beyond the comfort gap behind a slower robot (they
// hold a handle or walk at arm's length: about a step).
constexpr double kGapTimeConstant = 0.4;
constexpr double kStandingSlack = 0.03;  // m
}  // namespace

GuidedPersonModel::GuidedPersonModel(const GuidedPerson& person, const Follower& gait,
                                     const Pose2& start, double rear_offset)
    : person_(person), gait_(gait), rear_offset_(rear_offset), done_(person.events.size()) {
  // The track starts behind the robot along its start heading, where the person stands.
  const Eigen::Vector2d forward(std::cos(start.yaw), std::sin(start.yaw));
  const double behind = rear_offset + person.start_gap + 1.0;
  track_ = {start.translation() - behind * forward, start.translation()};
  track_s_ = {0.0, behind};
  s_ = 1.0;
}

Eigen::Vector2d GuidedPersonModel::TrackPoint(double s) const {
  s = std::clamp(s, 0.0, track_s_.back());
  const auto it = std::upper_bound(track_s_.begin(), track_s_.end(), s);
  const std::size_t i = std::min<std::size_t>(
      track_s_.size() - 2, it == track_s_.begin() ? 0 : (it - track_s_.begin()) - 1);
  const double length = track_s_[i + 1] - track_s_[i];
  const double f = length > 0.0 ? (s - track_s_[i]) / length : 0.0;
  return track_[i] + f * (track_[i + 1] - track_[i]);
}

double GuidedPersonModel::TrackHeading(double s) const {
  // The direction over the next 0.3 m of track (smooths the robot's small wiggles).
  const Eigen::Vector2d a = TrackPoint(s - 0.15), b = TrackPoint(s + 0.15);
  const Eigen::Vector2d d = b - a;
  if (d.norm() < 1e-6) {
    const Eigen::Vector2d e = track_.back() - track_[track_.size() - 2];
    return std::atan2(e.y(), e.x());
  }
  return std::atan2(d.y(), d.x());
}

double GuidedPersonModel::gap() const { return track_s_.back() - s_ - rear_offset_; }

double GuidedPersonModel::LegGap(const Pose2& robot) const {
  const Eigen::Vector2d forward(std::cos(robot.yaw), std::sin(robot.yaw));
  double nearest = std::numeric_limits<double>::infinity();
  for (const VerticalCylinder& leg : Legs()) {
    const double behind = -(leg.centre.cast<double>() - robot.translation()).dot(forward);
    nearest = std::min(nearest, behind - rear_offset_ - leg.radius);
  }
  return nearest;
}

Eigen::Vector2d GuidedPersonModel::position() const {
  const double heading = TrackHeading(s_);
  return TrackPoint(s_) + side_ * aside_ * Eigen::Vector2d(-std::sin(heading), std::cos(heading));
}

std::vector<VerticalCylinder> GuidedPersonModel::Legs() const {
  return WalkerLegs(gait_, position(), TrackHeading(s_), walked_);
}

void GuidedPersonModel::Step(double dt, double time, const Pose2& robot) {
  time_ = time;
  if ((robot.translation() - track_.back()).norm() >= kTrackSpacing) {
    track_s_.push_back(track_s_.back() + (robot.translation() - track_.back()).norm());
    track_.push_back(robot.translation());
  }
  // The script: start the next event that is due (one at a time, in order of the file).
  if (!event_) {
    for (std::size_t i = 0; i < person_.events.size(); ++i) {
      const PersonEvent& e = person_.events[i];
      if (done_[i]) continue;
      if ((e.at_time && time >= *e.at_time) || (e.at_walked && walked_ >= *e.at_walked)) {
        event_ = i;
        done_[i] = true;
        event_end_ = time + e.duration;
        if (e.type == PersonEventType::kStepAside) activity_ = PersonActivity::kSteppingAside;
        break;
      }
    }
  }
  // At the start the person stands holding the handle until the robot sets off (they feel it
  // pull): a guided walker does not walk up to a robot that has not yet moved.
  const bool robot_set_off = track_s_.size() > 2;
  double preferred = robot_set_off ? person_.speed : 0.0;
  if (event_) {
    const PersonEvent& e = person_.events[*event_];
    switch (e.type) {
      case PersonEventType::kPause:
        preferred = 0.0;
        if (time >= event_end_) event_.reset();
        break;
      case PersonEventType::kSlow:
        preferred = e.speed;
        if (time >= event_end_) event_.reset();
        break;
      case PersonEventType::kStepAside:
        preferred = 0.0;
        if (activity_ == PersonActivity::kSteppingAside) {
          aside_ = std::min(e.offset, aside_ + person_.side_speed * dt);
          if (aside_ >= e.offset) {
            activity_ = PersonActivity::kAside;
            event_end_ = time + e.duration;  // stands there this long
          }
        } else if (activity_ == PersonActivity::kAside) {
          if (time >= event_end_) activity_ = PersonActivity::kReturning;
        } else {
          aside_ = std::max(0.0, aside_ - person_.side_speed * dt);
          if (aside_ <= 0.0) event_.reset();
        }
        break;
    }
  }
  if (!event_) activity_ = PersonActivity::kWalking;
  // Never closer than the comfort gap: behind a slower robot the walker keeps a time headway
  // (kGapTimeConstant) beyond it, and stops at it behind a stopped robot.
  const double room = gap() - person_.comfort_gap;
  // A walker does not creep up the last few centimetres: within kStandingSlack of the comfort
  // gap they stand.
  const double allowed = room > kStandingSlack ? room / kGapTimeConstant : 0.0;
  const double wanted = std::min(preferred, allowed);
  if (wanted > speed_) {
    speed_ = std::min(wanted, speed_ + person_.acceleration * dt);
  } else {
    speed_ = std::max(wanted, speed_ - person_.deceleration * dt);
  }
  if (event_ && person_.events[*event_].type == PersonEventType::kPause) {
    activity_ = PersonActivity::kPaused;
  }
  s_ += speed_ * dt;
  walked_ += speed_ * dt;
}

std::vector<Sphere> HandSpheresCcs(const optics::TwoMirrorCamera& camera, HandRegion region) {
  std::vector<double> azimuths;  // CCS azimuth θ = atan2(X, Y); image up is −Y (θ = π)
  switch (region) {
    case HandRegion::kUp:
      azimuths = {kPi};
      break;
    case HandRegion::kDown:
      azimuths = {0.0};
      break;
    case HandRegion::kLeft:
      azimuths = {-kPi / 2.0};
      break;
    case HandRegion::kRight:
      azimuths = {kPi / 2.0};
      break;
    case HandRegion::kLeftRight:
      azimuths = {-kPi / 2.0, kPi / 2.0};
      break;
  }
  const double enclosure =
      camera.mirror(optics::MirrorId::kMirror1).rim_radius() + kEnclosureClearance;
  std::vector<Sphere> spheres;
  for (const double theta : azimuths) {
    const Eigen::Vector3d radial(std::sin(theta), std::cos(theta), 0.0);
    const Eigen::Vector3d tangent(std::cos(theta), -std::sin(theta), 0.0);
    // The thesis's one allowed pose (§5.4.3): the five fingers gathered, pointing along the
    // enclosure, so the hand is longer along the camera axis than across it.
    const Eigen::Vector3d palm =
        (enclosure + kPalmRadius) * radial + Eigen::Vector3d(0, 0, kHandHeight);
    spheres.push_back({palm.cast<float>(), static_cast<float>(kPalmRadius)});
    for (const double along : kFingerOffsets) {
      const Eigen::Vector3d finger =
          (enclosure + kFingerRadius) * radial + Eigen::Vector3d(0, 0, kHandHeight + along);
      spheres.push_back({finger.cast<float>(), static_cast<float>(kFingerRadius)});
    }
  }
  return spheres;
}

std::vector<HandRegion> ActiveHands(const World& world, double time, double distance,
                                    const std::vector<std::optional<double>>* distance_reached_at) {
  constexpr double kSingleFrameWindow = 0.5;  // m past at_distance, without a time history
  std::vector<HandRegion> active;
  std::optional<double> previous_start;  // start time of the previous event, when known
  for (std::size_t i = 0; i < world.hands.size(); ++i) {
    const HandEvent& event = world.hands[i];
    std::optional<double> start;
    bool on = false;
    if (event.start_time) {
      start = event.start_time;
    } else if (distance_reached_at && i < distance_reached_at->size()) {
      start = (*distance_reached_at)[i];  // live: distance or chain resolved by the simulator
    } else if (event.after_previous) {
      if (previous_start) {
        start = *previous_start + world.hands[i - 1].duration + *event.after_previous;
      }
    } else {
      on = distance >= *event.start_distance &&
           distance < *event.start_distance + kSingleFrameWindow;
    }
    if (start) on = time >= *start && time < *start + event.duration;
    if (on) active.push_back(event.region);
    previous_start = start;
  }
  return active;
}

}  // namespace omniguide::sim
