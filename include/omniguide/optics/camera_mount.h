// Where the omni-camera sits on the vehicle: the rigid transform T_base_cam (ERRATA 6: a full
// rigid transform, not only the (Y, Z) rotation of Eq. 3.16).
//
// Base frame: REP-103 (x forward, y left, z up, origin on the ground at the axle centre).
// CCS: origin at Mirror 1's focus O₁, +Z from the lens toward the mirrors, +X image right,
// +Y image down. At tilt = yaw = roll = 0 the camera *looks forward*: the lens is in front of
// the mirrors and +Z points backward (−x), +Y points down (−z), +X points left (+y). The
// angles then apply in this order:
//   roll  about the optical axis (turns the image),
//   tilt  raises +Z above the horizontal by that angle (thesis γ, Eq. 3.16; 45° in the thesis),
//   yaw   turns the whole camera about the base z axis.
// The mirrors see the half-space on the lens side of their focal planes, so raising +Z toward
// vertical turns the view from "ahead" toward "all around and down".
#pragma once

#include <Eigen/Core>
#include <string>

#include "omniguide/core/pose.h"
#include "omniguide/core/units.h"

namespace omniguide::optics {

struct CameraMount {
  /// Position of O₁ (Mirror 1's focus) in the base frame (m). The default puts the lens about
  /// 0.26 m above the ground, above the Pioneer's 0.22 m top plate (see docs/camera.md).
  Eigen::Vector3d position_base{0.08, 0.0, 0.55};
  /// Elevation of the optical axis (+Z) above the horizontal (rad), in [−π/2, π/2]. The thesis
  /// used 45°; our default raises it to 78° so that the ground ahead has stereo too.
  double tilt = DegToRad(78.0);
  double yaw = 0.0;   ///< rad, about base z
  double roll = 0.0;  ///< rad, about the optical axis

  bool IsValid(std::string* error) const;
  /// T_base_cam: maps CCS coordinates to base coordinates.
  Pose3 T_base_cam() const;
};

}  // namespace omniguide::optics
