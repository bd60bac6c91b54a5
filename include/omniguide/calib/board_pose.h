// The pose of a planar target (a checkerboard, a landmark grid) from the rays a central camera
// sees its points along: the starting point for every calibration fit,
// where each view's pose must be guessed before the intrinsics are refined.
//
// A point p = (X, Y, 0) of the board images along d ∝ R p + t = H (X, Y, 1)ᵀ with
// H = [r1 r2 t]: a homography from the board plane to the rays. Unlike a pinhole homography it
// holds for rays in any direction (an omni camera sees its board beside or behind it), so it is
// solved on the rays themselves: d × (H p) = 0, linear in H (DLT), then H is split into a
// rotation and a translation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

namespace omniguide::calib {

/// T_camera_board from board points (m, board frame, z = 0) and the camera-frame rays (any
/// length, not necessarily unit) they are seen along; nothing for fewer than 4 points, points
/// on one line, a board plane through the camera centre, or non-finite input.
std::optional<Eigen::Isometry3d> BoardPoseFromRays(const std::vector<Eigen::Vector3d>& board,
                                                   const std::vector<Eigen::Vector3d>& rays);

}  // namespace omniguide::calib
