// The built-in robot: a world, the two-mirror camera, the sonar ring, the drive base and the
// people around it, advanced in fixed time steps (OpenVINS-style: one seeded generator per
// sensor, so the same world, seed and commands give the same bytes).
#pragma once

#include <memory>

#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/robot/interfaces.h"
#include "omniguide/sim/actors.h"
#include "omniguide/sim/drive_model.h"
#include "omniguide/sim/renderer.h"
#include "omniguide/sim/scene.h"
#include "omniguide/sim/sonar_model.h"

namespace omniguide::sim {

struct SimulatorOptions {
  double time_step = 0.01;  ///< s per Step()
  std::pair<double, double> exposure_range{0.05, 8.0};
  RenderOptions render;
  SonarOptions sonar;
  DriveModelOptions drive;
  /// The guide phase: the world's guided_person walks behind the robot and reacts to it,
  /// instead of the teach phase's scripted follower.
  bool guided_person = false;
  /// Where the robot truly starts (the world's start pose is the origin); its odometer starts
  /// at the origin regardless.
  Pose2 start_pose;
  /// m/s: the robot counts as still driving (the teacher's end-of-lesson touch went unread,
  /// HandEvent::retry_after) above this speed. The follower's slowest walk is far above it; a
  /// stopped robot's creep (the drive's deceleration ramp is over in 0.3 s) is below.
  double still_driving_speed = 0.05;
  /// Render only the pixels the mission asks for (robot::OmniCamera::RequestPixels): the
  /// simulator runs in step with the mission, which reads nothing else. Off: whole frames,
  /// as a person or ROS would look at them.
  bool render_requested_pixels = true;
  bool IsValid(std::string* error) const;
};

class Simulator {
 public:
  /// `seed` overrides the world's seed when set.
  static Expected<std::unique_ptr<Simulator>> Create(const World& world,
                                                     const optics::TwoMirrorCamera& camera,
                                                     const SimulatorOptions& options = {},
                                                     std::optional<std::uint64_t> seed = {});

  /// Advances the world by options.time_step.
  void Step();
  double time() const { return time_; }

  // The robot's sensors and actuators, as mission code sees them.
  robot::OmniCamera& camera();
  robot::DriveBase& drive();
  robot::SonarRing& sonar();
  robot::Clock& clock();
  ~Simulator();

  // Ground truth: only through this API.
  const Pose2& true_pose() const { return drive_model_.true_pose(); }
  Eigen::Vector2d follower_position() const { return follower_.PositionAt(time_); }
  /// The guided person (guide phase; nullptr in the teach phase).
  const GuidedPersonModel* guided_person() const { return person_.get(); }
  const Scene& scene() const { return scene_; }
  const optics::TwoMirrorCamera& camera_model() const { return camera_model_; }
  /// How often the teacher touched again because the end of the lesson went unread
  /// (HandEvent::retry_after); 0 when every touch was read.
  int hand_retries() const { return hand_retries_; }

  /// The scene's moving parts for the robot at `pose` at `time` (follower, hands). `live`:
  /// the simulation's own present, where distance-triggered hands use their history.
  DynamicState DynamicAt(const Pose2& pose, double time, double distance_driven,
                         bool live = false) const;
  /// A frame for the robot at `pose` at `time` (no simulated history needed). With `only`,
  /// just those pixels (Renderer::Render).
  cv::Mat RenderAt(const Pose2& pose, double time, const RenderOptions& options,
                   const Renderer::Selection* only = nullptr) const;
  /// The rays of the pixels `mask` marks, for RenderAt (Renderer::Select).
  Renderer::Selection Select(const cv::Mat& mask) const { return renderer_.Select(mask); }
  /// The sonar ring for the robot standing at `pose` at `time`.
  robot::SonarScan SonarAt(const Pose2& pose, double time) const;

 private:
  Simulator(const World& world, const optics::TwoMirrorCamera& camera,
            const SimulatorOptions& options, std::uint64_t seed);
  class Camera;
  class Drive;
  class Sonar;
  class SimClock;

  World world_;
  optics::TwoMirrorCamera camera_model_;
  SimulatorOptions options_;
  std::uint64_t seed_;
  Scene scene_;
  Renderer renderer_;
  SonarModel sonar_model_;
  DriveModel drive_model_;
  FollowerModel follower_;
  std::unique_ptr<GuidedPersonModel> person_;
  double time_ = 0.0;
  double exposure_ = 1.0;
  std::uint64_t frame_count_ = 0;
  robot::SonarScan latest_scan_;
  std::unique_ptr<Camera> camera_;
  std::unique_ptr<Drive> drive_;
  std::unique_ptr<Sonar> sonar_;
  std::unique_ptr<SimClock> clock_;
  // Per hand event: when it (last) started: its time, when its distance was reached, or when
  // the teacher touched again (HandEvent::retry_after).
  std::vector<std::optional<double>> hand_reached_at_;
  int hand_retries_ = 0;
  // When each obstacle and pedestrian appeared (AppearanceTime, kept from its first time).
  std::vector<std::optional<double>> obstacle_appeared_at_, pedestrian_appeared_at_;
  void UpdateAppearances();
  // Faults (world.faults): frames captured (the frame-drop draw), the last image sent (what a
  // frozen camera repeats), and per odometry jump the odometry pose it began at.
  std::uint64_t captures_ = 0;
  cv::Mat last_image_;
  std::shared_ptr<const cv::Mat> last_valid_;  // which pixels of last_image_ hold the scene
  std::vector<std::optional<Pose2>> jump_started_at_;
  // The pixels the mission asked for and their rays (null: whole frames).
  std::shared_ptr<const cv::Mat> requested_pixels_;
  std::unique_ptr<Renderer::Selection> requested_rays_;
  /// The odometry as reported, with the wheel slips that have happened (Faults::odometry_jumps).
  Pose2 ReportedOdometryPose() const;
  double ReportedDistance() const;
};

/// The lateral offset of the robot's start line from the centreline (left positive).
double StartLateral(const World& world);

}  // namespace omniguide::sim
