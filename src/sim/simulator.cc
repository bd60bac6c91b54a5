#include "omniguide/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "omniguide/core/hash.h"

namespace omniguide::sim {
namespace {

// One independent stream per sensor, derived from the world seed.
constexpr std::uint64_t kCameraStream = 0xCA3E8Aull, kSonarStream = 0x50A4ull,
                        kDriveStream = 0xD817Eull, kFaultStream = 0xFA017ull;

/// A uniform draw in [0, 1) from a hash: faults draw statelessly, so injecting one never
/// shifts the noise of the sensors.
double Unit(std::uint64_t hash) { return static_cast<double>(hash >> 11) * 0x1.0p-53; }

}  // namespace

double StartLateral(const World& world) {
  const double half = 0.5 * world.route.width;
  return world.curb.side == CurbSide::kRight ? -half + world.route.start_curb_distance
                                             : half - world.route.start_curb_distance;
}

bool SimulatorOptions::IsValid(std::string* error) const {
  if (!(time_step > 0.0 && time_step <= 0.1)) {
    if (error) *error = "time_step must be in (0, 0.1] s";
    return false;
  }
  if (!std::isfinite(start_pose.x) || !std::isfinite(start_pose.y) ||
      !std::isfinite(start_pose.yaw)) {
    if (error) *error = "start_pose must be finite";
    return false;
  }
  if (!(exposure_range.first > 0.0 && exposure_range.second > exposure_range.first)) {
    if (error) *error = "exposure_range must be 0 < min < max";
    return false;
  }
  if (!(still_driving_speed > 0.0)) {
    if (error) *error = "still_driving_speed must be > 0 m/s";
    return false;
  }
  return render.IsValid(error) && sonar.IsValid(error) && drive.IsValid(error);
}

class Simulator::SimClock : public robot::Clock {
 public:
  explicit SimClock(const Simulator& sim) : sim_(sim) {}
  robot::Time Now() const override { return sim_.time_; }

 private:
  const Simulator& sim_;
};

class Simulator::Camera : public robot::OmniCamera {
 public:
  explicit Camera(Simulator& sim) : sim_(sim) {}
  Expected<robot::OmniFrame> Capture() override {
    const Faults& faults = sim_.world_.faults;
    if (Faults::Active(faults.frames_lost, sim_.time_)) {
      return Error::Runtime("camera timed out (world fault frames_lost)");
    }
    ++sim_.captures_;
    if (faults.frame_drop_rate > 0.0 &&
        Unit(HashMix(sim_.seed_ ^ kFaultStream ^ HashMix(sim_.captures_))) <
            faults.frame_drop_rate) {
      return Error::Runtime("camera timed out (world fault frame_drop_rate)");
    }
    if (Faults::Active(faults.frames_frozen, sim_.time_) && !sim_.last_image_.empty()) {
      return robot::OmniFrame{sim_.time_, sim_.last_image_.clone(), sim_.exposure_,
                              sim_.last_valid_};
    }
    RenderOptions options = sim_.options_.render;
    options.exposure = sim_.exposure_;
    FrameState frame;
    frame.time = sim_.time_;
    frame.noise_key = HashMix(sim_.seed_ ^ kCameraStream ^ HashMix(++sim_.frame_count_));
    frame.dynamic =
        sim_.DynamicAt(sim_.true_pose(), sim_.time_, sim_.drive_model_.distance(), /*live=*/true);
    cv::Mat image = sim_.renderer_.Render(frame, options, sim_.requested_rays_.get());
    // Only a world with frozen frames needs the image again (a copy: the caller owns its
    // frame); the others hand the one rendering over (a 1600x1200 copy is ≈ 1 ms a frame).
    robot::OmniFrame out{sim_.time_, std::move(image), sim_.exposure_, nullptr};
    if (sim_.requested_rays_) out.valid = sim_.requested_pixels_;
    if (!faults.frames_frozen.empty()) {
      sim_.last_image_ = out.image.clone();
      sim_.last_valid_ = out.valid;
    }
    return out;
  }
  void RequestPixels(std::shared_ptr<const cv::Mat> mask) override {
    sim_.requested_rays_.reset();
    sim_.requested_pixels_.reset();
    if (!mask || !sim_.options_.render_requested_pixels) return;
    const int width = sim_.camera_model_.config().width,
              height = sim_.camera_model_.config().height;
    if (mask->rows != height || mask->cols != width || mask->type() != CV_8UC1) return;
    sim_.requested_rays_ = std::make_unique<Renderer::Selection>(sim_.renderer_.Select(*mask));
    sim_.requested_pixels_ = std::move(mask);
  }
  double exposure() const override { return sim_.exposure_; }
  Status SetExposure(double exposure) override {
    const auto [lo, hi] = exposure_range();
    if (!(exposure >= lo && exposure <= hi)) {
      return Error::InvalidInput("exposure " + std::to_string(exposure) + " outside [" +
                                 std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    // A stuck iris: the driver accepts the value and nothing changes.
    if (!Faults::Active(sim_.world_.faults.exposure_stuck, sim_.time_)) sim_.exposure_ = exposure;
    return Status::Ok();
  }
  std::pair<double, double> exposure_range() const override { return sim_.options_.exposure_range; }

 private:
  Simulator& sim_;
};

class Simulator::Drive : public robot::DriveBase {
 public:
  explicit Drive(Simulator& sim) : sim_(sim) {}
  Status Command(const robot::VelocityCommand& command) override {
    if (!std::isfinite(command.linear) || !std::isfinite(command.angular)) {
      return Error::InvalidInput("velocity command must be finite");
    }
    sim_.drive_model_.SetTarget(command);
    return Status::Ok();
  }
  robot::Odometry ReadOdometry() const override {
    robot::Odometry odometry{sim_.time_, sim_.ReportedOdometryPose(), sim_.ReportedDistance(),
                             sim_.drive_model_.velocity()};
    if (Faults::Active(sim_.world_.faults.odometry_nan, sim_.time_)) {
      odometry.pose.x = odometry.pose.y = std::numeric_limits<double>::quiet_NaN();
    }
    return odometry;
  }
  const robot::DriveLimits& limits() const override { return sim_.drive_model_.limits(); }

 private:
  Simulator& sim_;
};

class Simulator::Sonar : public robot::SonarRing {
 public:
  explicit Sonar(Simulator& sim) : sim_(sim) {}
  robot::SonarScan Read() override { return sim_.latest_scan_; }

 private:
  Simulator& sim_;
};

Expected<std::unique_ptr<Simulator>> Simulator::Create(const World& world,
                                                       const optics::TwoMirrorCamera& camera,
                                                       const SimulatorOptions& options,
                                                       std::optional<std::uint64_t> seed) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  return std::unique_ptr<Simulator>(
      new Simulator(world, camera, options, seed.value_or(world.seed)));
}

Simulator::Simulator(const World& world, const optics::TwoMirrorCamera& camera,
                     const SimulatorOptions& options, std::uint64_t seed)
    : world_(world),
      camera_model_(camera),
      options_(options),
      seed_(seed),
      scene_(world_),
      renderer_(camera_model_, scene_),
      sonar_model_(scene_, world_.noise, HashMix(seed ^ kSonarStream), options.sonar),
      drive_model_(world_.drift, world_.noise, HashMix(seed ^ kDriveStream), options.drive),
      follower_(world_.follower, scene_.route(), StartLateral(world_)),
      camera_(std::make_unique<Camera>(*this)),
      drive_(std::make_unique<Drive>(*this)),
      sonar_(std::make_unique<Sonar>(*this)),
      clock_(std::make_unique<SimClock>(*this)),
      hand_reached_at_(world_.hands.size()),
      obstacle_appeared_at_(world_.obstacles.size()),
      pedestrian_appeared_at_(world_.pedestrians.size()) {
  drive_model_.PlaceTruth(options_.start_pose);
  if (options_.guided_person) {
    person_ = std::make_unique<GuidedPersonModel>(
        world_.guided_person, world_.follower, options_.start_pose, robot::kPioneerFootprint.rear);
  }
  UpdateAppearances();
}

void Simulator::UpdateAppearances() {
  const bool guide_phase = person_ != nullptr;
  const double distance = drive_model_.distance();
  for (std::size_t i = 0; i < world_.obstacles.size(); ++i) {
    if (!obstacle_appeared_at_[i]) {
      obstacle_appeared_at_[i] =
          AppearanceTime(world_.obstacles[i].presence, time_, distance, guide_phase);
    }
  }
  for (std::size_t i = 0; i < world_.pedestrians.size(); ++i) {
    if (!pedestrian_appeared_at_[i]) {
      pedestrian_appeared_at_[i] =
          AppearanceTime(world_.pedestrians[i].presence, time_, distance, guide_phase);
    }
  }
}

Simulator::~Simulator() = default;
robot::OmniCamera& Simulator::camera() { return *camera_; }
robot::DriveBase& Simulator::drive() { return *drive_; }
robot::SonarRing& Simulator::sonar() { return *sonar_; }
robot::Clock& Simulator::clock() { return *clock_; }

DynamicState Simulator::DynamicAt(const Pose2& pose, double time, double distance_driven,
                                  bool live) const {
  DynamicState dynamic;
  dynamic.T_world_base = pose;
  dynamic.robot_body = Scene::RobotBody(pose);
  if (person_) {
    dynamic.legs = person_->Legs();  // the present only: the person reacts, no replay
  } else if (follower_.enabled()) {
    dynamic.legs = follower_.LegsAt(time);
  }
  // Guide-time things: the simulation's own record of when each appeared, or (a single frame)
  // when it would have at this time and distance.
  const bool guide_phase = person_ != nullptr;
  const auto appeared = [&](const Presence& presence, const std::optional<double>& record) {
    return live ? record : AppearanceTime(presence, time, distance_driven, guide_phase);
  };
  if (!world_.obstacles.empty()) {
    dynamic.obstacle_present.assign(world_.obstacles.size(), 0);
    for (std::size_t i = 0; i < world_.obstacles.size(); ++i) {
      const Presence& presence = world_.obstacles[i].presence;
      dynamic.obstacle_present[i] =
          PresentFor(presence, appeared(presence, obstacle_appeared_at_[i]), time).has_value();
    }
  }
  for (std::size_t i = 0; i < world_.pedestrians.size(); ++i) {
    const Pedestrian& pedestrian = world_.pedestrians[i];
    const std::optional<double> elapsed = PresentFor(
        pedestrian.presence, appeared(pedestrian.presence, pedestrian_appeared_at_[i]), time);
    if (!elapsed) continue;
    for (const VerticalCylinder& solid :
         PedestrianSolids(pedestrian, world_.follower, PedestrianAt(pedestrian, *elapsed))) {
      dynamic.pedestrians.push_back(solid);
      dynamic.pedestrian_of.push_back(static_cast<int>(i));
    }
  }
  // The world's hand script is the teacher's (teach phase); nobody touches the enclosure
  // while a person is being guided.
  if (person_) return dynamic;
  const Pose3 T_world_cam = ToPose3(pose) * camera_model_.T_base_cam();
  for (const HandRegion region :
       ActiveHands(world_, time, distance_driven, live ? &hand_reached_at_ : nullptr)) {
    for (Sphere sphere : HandSpheresCcs(camera_model_, region)) {
      sphere.centre = (T_world_cam * sphere.centre.cast<double>()).cast<float>();
      dynamic.hand.push_back(sphere);
    }
  }
  return dynamic;
}

void Simulator::Step() {
  const double t0 = time_;
  drive_model_.Step(options_.time_step);
  time_ += options_.time_step;
  if (person_) person_->Step(options_.time_step, time_, true_pose());
  UpdateAppearances();
  // When each hand event starts: a fixed time, the time its distance was reached, or the
  // previous event's end plus its delay.
  for (std::size_t i = 0; i < world_.hands.size(); ++i) {
    const HandEvent& hand = world_.hands[i];
    if (hand_reached_at_[i]) {
      // The end of the lesson unread: the robot still drives retry_after s after the hand
      // left. (Other poses have no such sign of being missed: a stop, a turn, going on.)
      const bool unread = hand.region == HandRegion::kLeftRight && hand.retry_after > 0.0 &&
                          time_ >= *hand_reached_at_[i] + hand.duration + hand.retry_after &&
                          std::abs(drive_model_.velocity().linear) > options_.still_driving_speed;
      if (unread) {
        hand_reached_at_[i] = time_;
        ++hand_retries_;
      }
      continue;
    }
    if (hand.start_time) {
      hand_reached_at_[i] = hand.start_time;
    } else if (hand.start_distance && drive_model_.distance() >= *hand.start_distance) {
      hand_reached_at_[i] = time_;
    } else if (hand.after_previous && i > 0 && hand_reached_at_[i - 1]) {
      hand_reached_at_[i] =
          *hand_reached_at_[i - 1] + world_.hands[i - 1].duration + *hand.after_previous;
    }
  }
  // Wheel slips that happen in this step start from the odometry as reported now.
  const Faults& faults = world_.faults;
  if (jump_started_at_.size() != faults.odometry_jumps.size()) {
    jump_started_at_.assign(faults.odometry_jumps.size(), std::nullopt);
  }
  for (std::size_t k = 0; k < faults.odometry_jumps.size(); ++k) {
    if (!jump_started_at_[k] && time_ >= faults.odometry_jumps[k].time) {
      jump_started_at_[k] = ReportedOdometryPose();
    }
  }
  // Fire the transducers whose slot falls in (t0, time_] (none while the sonar is silent).
  const bool sonar_silent = Faults::Active(faults.sonar_silent, time_);
  for (int i = 0; i < robot::kSonarCount && !sonar_silent; ++i) {
    const std::optional<double> fired = sonar_model_.LastFiring(i, time_);
    if (!fired || *fired <= t0 - 1e-12) continue;
    latest_scan_.stamps[i] = *fired;
    latest_scan_.ranges[i] =
        sonar_model_.Fire(i, *fired, DynamicAt(true_pose(), *fired, drive_model_.distance(), true));
    if (std::find(faults.sonar_dead.begin(), faults.sonar_dead.end(), i) !=
        faults.sonar_dead.end()) {
      latest_scan_.ranges[i] = std::nullopt;  // a dead transducer: never an echo
    } else if (faults.sonar_spike_rate > 0.0) {
      const std::uint64_t key = HashMix(
          seed_ ^ kFaultStream ^ HashMix(static_cast<std::uint64_t>(std::llround(*fired * 1e6))) ^
          static_cast<std::uint64_t>(i));
      if (Unit(key) < faults.sonar_spike_rate) {
        const auto [near, far] = faults.sonar_spike_range;
        latest_scan_.ranges[i] = near + (far - near) * Unit(HashMix(key));  // a phantom echo
      }
    }
  }
}

Pose2 Simulator::ReportedOdometryPose() const {
  // Each slip J at pose P_j moves everything after it by P_j J P_j⁻¹ (world frame of the
  // odometer): the odometer's reading jumps by J in the robot's frame, then carries on.
  Pose2 pose = drive_model_.odometry_pose();
  for (std::size_t k = 0; k < jump_started_at_.size(); ++k) {
    if (!jump_started_at_[k]) continue;
    const Pose2& at = *jump_started_at_[k];
    pose = at * world_.faults.odometry_jumps[k].jump * at.inverse() * pose;
  }
  return pose;
}

double Simulator::ReportedDistance() const {
  double distance = drive_model_.distance();
  for (std::size_t k = 0; k < jump_started_at_.size(); ++k) {
    if (jump_started_at_[k]) distance += world_.faults.odometry_jumps[k].jump.translation().norm();
  }
  return distance;
}

cv::Mat Simulator::RenderAt(const Pose2& pose, double time, const RenderOptions& options,
                            const Renderer::Selection* only) const {
  FrameState frame;
  frame.time = time;
  frame.noise_key = HashMix(seed_ ^ kCameraStream ^
                            HashMix(static_cast<std::uint64_t>(std::llround(time * 1e3))));
  const double distance = std::max(0.0, scene_.route().Locate(pose.translation()).s);
  frame.dynamic = DynamicAt(pose, time, distance);
  return renderer_.Render(frame, options, only);
}

robot::SonarScan Simulator::SonarAt(const Pose2& pose, double time) const {
  const double distance = std::max(0.0, scene_.route().Locate(pose.translation()).s);
  return sonar_model_.ScanAt(time, [&](double t) { return DynamicAt(pose, t, distance); });
}

}  // namespace omniguide::sim
