#include "omniguide/mission/perception_step.h"

#include <cmath>

namespace omniguide::mission {

std::function<Expected<cv::Mat>(double)> ExposureGrabber(robot::OmniCamera& camera, bool enabled) {
  if (!enabled) return {};
  return [&camera](double exposure) -> Expected<cv::Mat> {
    if (Status s = camera.SetExposure(exposure); !s) return s.error();
    Expected<robot::OmniFrame> f = camera.Capture();
    if (!f) return f.error();
    return f->image;
  };
}

vision::PerceptionResult PerceiveFrame(const vision::TeachPerception& perception,
                                       robot::OmniCamera& camera, const robot::OmniFrame& frame) {
  vision::PerceptionResult seen = perception.Perceive(frame.image, frame.exposure);
  if (std::abs(seen.next_exposure - frame.exposure) > 1e-9) {
    (void)camera.SetExposure(seen.next_exposure);
  }
  return seen;
}

nav::GuideObservation ToObservation(const vision::GuideLineResult& line) {
  return {line.found, line.gamma, line.distance, line.ahead, line.ahead_distance};
}

}  // namespace omniguide::mission
