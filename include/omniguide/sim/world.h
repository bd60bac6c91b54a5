// A simulated sidewalk world (world.yaml; the commented example is config/worlds/campus_loop.yaml).
//
// World frame (the thesis's GCS, §5.2): origin at the robot's start pose, z up, the robot
// starting at (0, 0) heading +x along the first route segment, beside the curb at
// `route.start_curb_distance`. Colours are RGB 0–255 in the file and linear reflectance in
// [0, 1] here (BGR order, as OpenCV images).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "omniguide/core/curb_side.h"
#include "omniguide/core/expected.h"
#include "omniguide/core/pose.h"

namespace omniguide::sim {

/// Reflectance in BGR order, each in [0, 1].
using Colour = Eigen::Vector3f;

struct Surface {
  Colour colour{0.5f, 0.5f, 0.5f};
  float texture = 0.1f;  ///< relative amplitude of the procedural texture, [0, 1]
  float tile = 0.0f;     ///< paving joint spacing (m); 0 for none
};

struct Route {
  std::vector<Eigen::Vector2d> centerline;  ///< sidewalk centre polyline (m), ≥ 2 points
  double width = 3.0;                       ///< sidewalk width (m), 2.5–4
  double start_curb_distance = 1.0;         ///< robot start to the curb's sidewalk edge (m)
};

struct Curb {
  CurbSide side = CurbSide::kRight;  ///< relative to the direction of travel
  double height = 0.12;              ///< m
  double width = 0.15;               ///< m
  Surface surface;
  /// Arc-length stretches [s0, s1] (m, along the centreline) where the curb has the
  /// sidewalk's look (for hand-guided teaching).
  std::vector<std::pair<double, double>> disguised;
};

/// When something is on the sidewalk (what was not there when the route was taught).
/// With no key it is always there. A distance or time trigger makes it appear then; `duration`
/// makes it go again that long after it appeared.
struct Presence {
  bool guide_only = false;              ///< `phase: guide`: absent in the teach phase
  std::optional<double> from_time;      ///< s from the run's start
  std::optional<double> from_distance;  ///< m the robot has driven
  std::optional<double> duration;       ///< s after appearing, gone (a blocked sidewalk clears)
  bool Triggered() const { return from_time.has_value() || from_distance.has_value(); }
};

/// kOverhang: a sign board or a branch, a box of `size` whose underside is `bottom` m above
/// the sidewalk (1.2–2.0 m: under a person's head, over the robot).
enum class ObstacleType { kBox, kCylinder, kMat, kOverhang };
/// "box", "cylinder", "mat", "overhang" (the world file's `type`).
const char* ToString(ObstacleType type);

struct Obstacle {
  ObstacleType type = ObstacleType::kBox;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< centre on the ground (m)
  double yaw = 0.0;                                    ///< rad
  Eigen::Vector3d size{0.5, 0.5, 0.5};  ///< box/mat: length, width, height; cylinder: 2r, 2r, h
  double bottom = 0.0;                  ///< m, the underside's height (kOverhang; else 0)
  Colour colour{0.2f, 0.3f, 0.7f};
  Presence presence;
};

/// Someone else on the sidewalk: two legs and a body, standing at the first point of `path`
/// for `wait` s after appearing, then walking it at `speed` and standing at its end.
struct Pedestrian {
  std::vector<Eigen::Vector2d> path;  ///< m, world frame; one point: stands there
  double speed = 1.2;                 ///< m/s, 0.3–2.0 (reference: people walk 0.6–1.5)
  double wait = 0.0;                  ///< s
  double height = 1.7;                ///< m, top of the body
  double body_radius = 0.2;           ///< m, of the body above the legs
  Colour colour{0.35f, 0.2f, 0.45f};
  Presence presence;
};

struct Marker {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< sphere centre (m)
  double radius = 0.01;
  Colour colour{1.0f, 1.0f, 1.0f};
};

/// A planar checkerboard for calibration scenes (not read from world.yaml): `cols` × `rows`
/// squares of `square` m in the board frame's x–y plane from its origin, the first square
/// black, inside a white margin one square wide. Self-luminous, like the markers, so that its
/// corners do not depend on the lighting.
struct Checkerboard {
  Pose3 T_world_board = Pose3::Identity();
  int cols = 9, rows = 7;
  double square = 0.06;  ///< m
  /// The inner corners (where four squares meet) in the board frame, row by row.
  std::vector<Eigen::Vector3d> InnerCorners() const;
};

struct CloudEvent {
  double start = 0.0, end = 0.0;  ///< s
  double gain = 0.5;              ///< sunlight multiplier while the cloud passes
  double ramp = 1.0;              ///< s to fade in and out
};

struct Glare {
  bool enabled = false;
  double azimuth = 0.0;           ///< rad, CCS azimuth of the spot on the enclosure
  double elevation = -0.2;        ///< rad, from O₁
  double radius = 0.05;           ///< rad, angular radius of the spot
  double intensity = 1.0;         ///< added radiance at its centre
  double start = 0.0, end = 1e9;  ///< s
};

struct Lighting {
  double sun_azimuth = 0.6;    ///< rad, counter-clockwise from world +x
  double sun_elevation = 0.9;  ///< rad above the horizon
  double sun_intensity = 0.75;
  double ambient = 0.35;
  std::vector<CloudEvent> clouds;
  Glare glare;
  Colour sky{0.95f, 0.80f, 0.62f};
};

struct Follower {
  bool enabled = true;
  double start_gap = 1.2;                         ///< m behind the robot's start, along the route
  std::vector<std::pair<double, double>> speed;   ///< piecewise-linear (t s, v m/s)
  std::vector<std::pair<double, double>> pauses;  ///< [t0, t1] s, standing still
  double step_length = 0.65;                      ///< m
  double leg_separation = 0.15;                   ///< m between leg centres
  double shank_diameter = 0.11;                   ///< m
  double leg_height = 0.85;                       ///< m
  Colour colour{0.25f, 0.22f, 0.2f};
};

/// What the guided person does at a point of the walk (the guide phase's script).
enum class PersonEventType {
  kPause,      ///< stands still for `duration`
  kSlow,       ///< walks at `speed` for `duration`
  kStepAside,  ///< lets go, steps `offset` m sideways out of the rear sonars' view, stands
               ///< there for `duration`, then comes back to the track and walks on
};

struct PersonEvent {
  std::optional<double> at_time;    ///< s from the start; or
  std::optional<double> at_walked;  ///< m the person has walked
  PersonEventType type = PersonEventType::kPause;
  double duration = 3.0;  ///< s
  double speed = 0.6;     ///< m/s (kSlow)
  double offset = 1.2;    ///< m (kStepAside), away from the curb
};

/// The person the robot guides (guide phase): walks behind the robot along its track and
/// reacts to it — standing at the start until the robot sets off, then at their own preferred
/// speed, never closer than the comfort gap, stopping when the robot stops, falling behind when
/// it is faster than they walk. The legs (gait, shank size) are the follower's.
struct GuidedPerson {
  double speed = 0.9;  ///< preferred walking speed (m/s), 0.6–1.3 (docs/reference/pioneer3dx.md)
  /// m from the robot's rear edge to the person's body centre at the start, and the closest
  /// they come (a guided person's arm and a handle).
  double start_gap = 0.6, comfort_gap = 0.35;
  double acceleration = 0.8, deceleration = 1.5;  ///< m/s², a walker's
  double side_speed = 0.6;                        ///< m/s stepping aside and back
  std::vector<PersonEvent> events;
};

enum class HandRegion { kUp, kDown, kLeft, kRight, kLeftRight };

struct HandEvent {
  std::optional<double> start_time;      ///< s; or
  std::optional<double> start_distance;  ///< m driven; or
  /// s after the previous hand event ended (a user's sequence: stop, then turn, then go on).
  std::optional<double> after_previous;
  double duration = 1.0;  ///< s
  HandRegion region = HandRegion::kUp;
  /// LEFT and RIGHT, the end of the lesson, only: a teacher whose touch went unread (the robot
  /// still driving this many s after the hand left) touches again, for `duration`, as often
  /// as it takes (s; 0: never). A live robot can miss a 1 s hold (frames late under load:
  /// a ROS run once drove on for 400 s); in a lockstep run the first touch is read.
  double retry_after = 2.0;
};

struct Noise {
  double image_sigma = 2.0;            ///< 8-bit levels
  double sonar_sigma = 0.01;           ///< m
  double sonar_relative_sigma = 0.01;  ///< fraction of the range
  double sonar_dropout = 0.02;         ///< probability of no echo
  /// Odometer random error (reference: ≈ 0.75 % of distance and of heading): 1-σ after 1 m
  /// driven is odometry_distance m, after 1 rad turned odometry_heading rad (random walks).
  double odometry_distance = 0.0075;
  double odometry_heading = 0.0075;
};

/// A wheel slip: from `time` on, the odometer reads as if the robot had also moved by
/// (dx, dy, dyaw) in its own frame at that moment (forward, left, counter-clockwise).
struct OdometryJump {
  double time = 0.0;  ///< s
  Pose2 jump;         ///< m, m, rad
};

/// Sensor faults to inject (fault campaign, tests and demos). Intervals are
/// [start, end) s; rates are per frame or per sonar reading, drawn from the world's seed.
struct Faults {
  std::vector<std::pair<double, double>> frames_lost;   ///< the camera returns no frame
  std::vector<std::pair<double, double>> odometry_nan;  ///< odometry reads NaN (a burst)
  std::vector<std::pair<double, double>> sonar_silent;  ///< no transducer fires
  double frame_drop_rate = 0.0;  ///< [0, 1): probability any one frame is lost
  /// The camera sends its previous image again (a frozen driver), with a new stamp.
  std::vector<std::pair<double, double>> frames_frozen;
  /// The camera accepts exposure changes but keeps the exposure it has (a stuck iris).
  std::vector<std::pair<double, double>> exposure_stuck;
  double sonar_spike_rate = 0.0;  ///< [0, 1): probability a reading is a phantom near echo
  std::pair<double, double> sonar_spike_range{0.15, 0.6};  ///< m, where phantoms lie
  std::vector<int> sonar_dead;                             ///< transducers that never echo
  std::vector<OdometryJump> odometry_jumps;                ///< wheel slips
  /// Steps of the sunlight (a cloud edge, a building's shadow, a tunnel): each a cloud with no
  /// ramp, added to lighting.clouds when the world is read.
  std::vector<CloudEvent> lighting_jumps;
  static bool Active(const std::vector<std::pair<double, double>>& intervals, double time) {
    for (const auto& [t0, t1] : intervals) {
      if (time >= t0 && time < t1) return true;
    }
    return false;
  }
};

struct Drift {
  /// Lateral drift to the left on a straight move, y(x) = Σ c_i x^i with x and y in cm
  /// (thesis Table 4.1 / ERRATA 7).
  std::vector<double> coefficients_cm{-0.400, 9.589e-3, 4.090e-5};
};

struct World {
  std::string name;
  std::uint64_t seed = 1;
  Route route;
  Curb curb;
  Surface sidewalk{{0.62f, 0.64f, 0.66f}, 0.08f, 0.9f};
  Surface road{{0.28f, 0.28f, 0.30f}, 0.15f, 0.0f};
  Surface planting{{0.20f, 0.45f, 0.25f}, 0.35f, 0.0f};
  std::vector<Obstacle> obstacles;
  std::vector<Pedestrian> pedestrians;
  std::vector<Marker> markers;
  std::vector<Checkerboard> boards;
  Lighting lighting;
  Follower follower;
  GuidedPerson guided_person;
  std::vector<HandEvent> hands;
  Noise noise;
  Drift drift;
  Faults faults;
};

/// Parses world.yaml text; errors name `source`, the key path, the line and the reason.
Expected<World> ParseWorldYaml(const std::string& text, const std::string& source);
Expected<World> LoadWorldYaml(const std::filesystem::path& path);

}  // namespace omniguide::sim
