// The perception steps the teach and guide cycles share: the start's exposure calibration
// grabs (Alg. 5.1), one frame perceived with the exposure carried to the next, and the guide
// line as nav sees it.
#pragma once

#include <functional>
#include <opencv2/core.hpp>

#include "omniguide/core/expected.h"
#include "omniguide/nav/teach_control.h"
#include "omniguide/robot/interfaces.h"
#include "omniguide/vision/perception.h"

namespace omniguide::mission {

/// A frame at a given exposure, for TeachPerception::Calibrate; empty when `enabled` is false.
std::function<Expected<cv::Mat>(double)> ExposureGrabber(robot::OmniCamera& camera, bool enabled);

/// Perceives `frame` and sets the camera's exposure for the next one (Eq. 5.7).
vision::PerceptionResult PerceiveFrame(const vision::TeachPerception& perception,
                                       robot::OmniCamera& camera, const robot::OmniFrame& frame);

/// The guide line (γ, d, curb ahead) in nav's terms.
nav::GuideObservation ToObservation(const vision::GuideLineResult& line);

}  // namespace omniguide::mission
