// The thesis's Fig. 3.8 set for a camera design: a perspective view of a standard scene, the
// images Mirror 1 and Mirror 2 would take alone, and the composite the camera really takes.
#pragma once

#include <opencv2/core.hpp>

#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/sim/world.h"

namespace omniguide::sim {

/// The standard preview scene: a straight sidewalk with a red curb on the right, planting on
/// the left, and coloured boxes and posts around the robot at known places.
World StandardPreviewWorld();

struct PreviewImages {
  cv::Mat perspective;
  cv::Mat mirror1;
  cv::Mat mirror2;
  cv::Mat composite;
};

/// Renders the set for `camera` (its mount included) at the world's start pose, noise-free.
PreviewImages RenderDesignPreview(const optics::TwoMirrorCamera& camera, const World& world);

}  // namespace omniguide::sim
