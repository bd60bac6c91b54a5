#include "omniguide/sim/calibration_scene.h"

#include <Eigen/Geometry>
#include <cmath>

#include "omniguide/core/units.h"
#include "omniguide/sim/scene.h"

namespace omniguide::sim {

bool CalibrationSceneOptions::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(height > 0.0) || height > 10.0) return fail("stand height must be in (0, 10] m");
  if (!(marker_angular_radius > 0.0) || marker_angular_radius > 0.1)
    return fail("marker angular radius in (0, 0.1] rad");
  return render.IsValid(error);
}

Expected<cv::Mat> RenderCalibrationScene(const optics::TwoMirrorCamera& camera, World world,
                                         const std::vector<Eigen::Vector3d>& landmarks,
                                         const CalibrationSceneOptions& options,
                                         const std::vector<Checkerboard>& boards_in_camera) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  optics::TwoMirrorCameraConfig config = camera.config();
  config.mount.position_base = {0.0, 0.0, options.height};
  config.mount.tilt = kPi / 2.0;  // the axis straight up
  config.mount.yaw = 0.0;
  config.mount.roll = 0.0;
  Expected<optics::TwoMirrorCamera> stand = optics::TwoMirrorCamera::Create(config);
  if (!stand) return stand.error();
  const Pose3 T_world_cam = stand->T_base_cam();  // the stand at the world's origin
  world.follower.enabled = false;
  world.hands.clear();
  for (const Eigen::Vector3d& p : landmarks) {
    const Eigen::Vector3d p_world = T_world_cam * p;
    const double radius = options.marker_angular_radius * p.norm();
    if (p_world.z() < radius) continue;  // under the ground: not on the rig
    world.markers.push_back({p_world, radius, options.marker_colour});
  }
  for (Checkerboard board : boards_in_camera) {
    board.T_world_board = T_world_cam * board.T_world_board;
    world.boards.push_back(board);
  }
  const Scene scene(world);
  const Renderer renderer(*stand, scene);
  FrameState frame;
  frame.noise_key = options.noise_key;
  frame.dynamic.T_world_base = Pose2{0.0, 0.0, 0.0};
  // The robot is elsewhere while the camera stands on the rig.
  frame.dynamic.robot_body = Scene::RobotBody(Pose2{1e4, 1e4, 0.0});
  return renderer.Render(frame, options.render);
}

Checkerboard BoardFacingAxis(int squares_x, int squares_y, double square, double azimuth,
                             double range, double z, double yaw, double pitch, double roll) {
  Checkerboard board;
  board.cols = squares_x;
  board.rows = squares_y;
  board.square = square;
  Eigen::Matrix3d facing;
  facing.col(0) = Eigen::Vector3d(std::cos(azimuth), -std::sin(azimuth), 0.0);  // across
  facing.col(1) = Eigen::Vector3d(0.0, 0.0, -1.0);                              // down
  facing.col(2) = facing.col(0).cross(facing.col(1));  // away from the axis
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
                                   .toRotationMatrix();
  const Eigen::Matrix3d r = facing * turn;
  const Eigen::Vector3d centre(range * std::sin(azimuth), range * std::cos(azimuth), z);
  board.T_world_board.linear() = r;
  board.T_world_board.translation() =
      centre - r * Eigen::Vector3d(0.5 * squares_x * square, 0.5 * squares_y * square, 0.0);
  return board;
}

std::vector<std::vector<Checkerboard>> CheckerboardSession(int frames, int per_frame, int squares_x,
                                                           int squares_y, double square,
                                                           double range, double elevation,
                                                           double elevation_spread,
                                                           double range_share) {
  // The pattern's turns (rad): enough to make the poses differ, small enough that the board
  // stays whole in both mirrors' bands.
  constexpr double kYaw = 0.35, kPitch = 0.2, kRoll = 0.15;
  std::vector<std::vector<Checkerboard>> session;
  const double spacing = 2.0 * kPi / per_frame;
  for (int f = 0; f < frames; ++f) {
    std::vector<Checkerboard> frame;
    for (int b = 0; b < per_frame; ++b) {
      const int k = f * per_frame + b;
      const double azimuth = b * spacing + spacing * f / frames;
      const double e = elevation + elevation_spread * ((k % 3) - 1);
      const double r = range * (1.0 + range_share * (((k + 1) % 3) - 1));
      const double yaw = kYaw * (((k + f) % 3) - 1), pitch = kPitch * ((k % 2) ? 1.0 : -1.0);
      const double roll = kRoll * (((k / 2) % 3) - 1);
      frame.push_back(BoardFacingAxis(squares_x, squares_y, square, azimuth, r, r * std::tan(e),
                                      yaw, pitch, roll));
    }
    session.push_back(std::move(frame));
  }
  return session;
}

}  // namespace omniguide::sim
