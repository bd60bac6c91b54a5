#include "omniguide/sim/calibration_scene.h"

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

}  // namespace omniguide::sim
