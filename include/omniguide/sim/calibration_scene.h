// The calibration rig as the simulator shows it: the camera on a stand with
// its axis vertical, O₁ `height` above the ground at the world's origin, the robot away, and
// each landmark a self-luminous sphere at its CCS position, in the world's scenery.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/sim/renderer.h"
#include "omniguide/sim/world.h"

namespace omniguide::sim {

struct CalibrationSceneOptions {
  double height = 1.0;  ///< m, O₁ above the ground (the ring rig's lowest is 0.85 m down)
  /// A marker's radius over its distance from O₁ (rad): every marker images about the same
  /// size (≈ 3 px radius in Mirror 2, 6 in Mirror 1), big enough for a sub-pixel centroid and
  /// small enough that its image's asymmetry stays well under a pixel.
  double marker_angular_radius = 0.01;
  Colour marker_colour{1.0f, 0.0f, 1.0f};  ///< BGR: saturated magenta
  RenderOptions render;
  std::uint64_t noise_key = 1;
  bool IsValid(std::string* error) const;
};

/// Renders the landmarks (CCS, m) and checkerboards (their T_world_board read as T_cam_board:
/// posed in the CCS) through `camera` (as built) in `world`'s scenery.
Expected<cv::Mat> RenderCalibrationScene(const optics::TwoMirrorCamera& camera, World world,
                                         const std::vector<Eigen::Vector3d>& landmarks,
                                         const CalibrationSceneOptions& options = {},
                                         const std::vector<Checkerboard>& boards_in_camera = {});

/// A board facing the camera's axis: its centre `range` m from the axis at `azimuth` (rad,
/// atan2(X, Y)) and `z` m along it (CCS); its rows horizontal, then turned by `yaw` about its
/// vertical, `pitch` about its horizontal and `roll` in its own plane (rad).
Checkerboard BoardFacingAxis(int squares_x, int squares_y, double square, double azimuth,
                             double range, double z, double yaw = 0.0, double pitch = 0.0,
                             double roll = 0.0);

/// A checkerboard session for a camera on the stand: `frames` frames of `per_frame` boards
/// spread round the axis, `range` m out and `range_share` of it nearer and farther in turn,
/// centred at the elevation `elevation` (rad, from O₁) and `elevation_spread` above and below
/// it in turn, each frame turned a share of the spacing and the boards yawed, pitched and rolled
/// in a fixed pattern (what a person holding a board would do, without the randomness: the
/// same session every run). Boards at one distance leave the focal length trading against it.
std::vector<std::vector<Checkerboard>> CheckerboardSession(int frames, int per_frame, int squares_x,
                                                           int squares_y, double square,
                                                           double range, double elevation,
                                                           double elevation_spread,
                                                           double range_share = 0.0);

}  // namespace omniguide::sim
