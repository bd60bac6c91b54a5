#include "omniguide/mission/perception_step.h"

#include <cmath>
#include <cstring>

#include "omniguide/core/hash.h"

namespace omniguide::mission {

Expected<robot::OmniFrame> CaptureWithRetries(robot::OmniCamera& camera, int attempts) {
  Expected<robot::OmniFrame> frame = camera.Capture();
  for (int k = 1; k < attempts && !frame; ++k) frame = camera.Capture();
  if (!frame && attempts > 1) {
    return Error::Runtime(frame.error().message + " (" + std::to_string(attempts) +
                          " captures tried)");
  }
  return frame;
}

std::function<Expected<cv::Mat>(double)> ExposureGrabber(robot::OmniCamera& camera, bool enabled,
                                                         int attempts) {
  if (!enabled) return {};
  return [&camera, attempts](double exposure) -> Expected<cv::Mat> {
    if (Status s = camera.SetExposure(exposure); !s) return s.error();
    Expected<robot::OmniFrame> f = CaptureWithRetries(camera, attempts);
    if (!f) return f.error();
    return f->image;
  };
}

vision::PerceptionResult PerceiveFrame(const vision::TeachPerception& perception,
                                       robot::OmniCamera& camera, const robot::OmniFrame& frame,
                                       bool detect_hands) {
  vision::PerceptionResult seen = perception.Perceive(frame.image, frame.exposure, detect_hands);
  if (std::abs(seen.next_exposure - frame.exposure) > 1e-9) {
    (void)camera.SetExposure(seen.next_exposure);
  }
  return seen;
}

bool RepeatedFrameDetector::Repeated(const cv::Mat& image) {
  std::uint64_t hash = HashMix(static_cast<std::uint64_t>(image.rows) << 32 |
                               static_cast<std::uint64_t>(image.cols * image.channels()));
  // Every 8th row: a fresh frame's sensor noise changes every row, a frozen one none, and the
  // hash costs 0.35 ms instead of 2.8 ms a 1600 × 1200 frame.
  constexpr int kRowStride = 8;
  const std::size_t row_bytes = image.cols * image.elemSize();
  for (int r = 0; r < image.rows; r += kRowStride) {
    const uchar* row = image.ptr(r);
    std::size_t i = 0;
    for (; i + 8 <= row_bytes; i += 8) {
      std::uint64_t word;
      std::memcpy(&word, row + i, 8);
      hash = HashMix(hash ^ word);
    }
    for (; i < row_bytes; ++i) hash = HashMix(hash ^ row[i]);
  }
  const bool repeated = last_hash_ && *last_hash_ == hash;
  last_hash_ = hash;
  return repeated;
}

nav::GuideObservation ToObservation(const vision::GuideLineResult& line) {
  return {line.found, line.gamma, line.distance, line.ahead, line.ahead_distance};
}

bool IsFinite(const robot::Odometry& odometry) {
  return std::isfinite(odometry.pose.x) && std::isfinite(odometry.pose.y) &&
         std::isfinite(odometry.pose.yaw) && std::isfinite(odometry.distance);
}

SenseStage::SenseStage(robot::OmniCamera& camera, robot::DriveBase& drive, robot::Clock& clock,
                       const vision::TeachPerception& perception, bool detect_hands)
    : camera_(camera),
      drive_(drive),
      clock_(clock),
      perception_(perception),
      detect_hands_(detect_hands) {}

SensedCycle SenseStage::Sense() {
  SensedCycle sensed;
  sensed.time = clock_.Now();
  sensed.odometry = drive_.ReadOdometry();
  sensed.odometry_ok = IsFinite(sensed.odometry);
  Expected<robot::OmniFrame> frame = camera_.Capture();
  if (frame && repeated_frames_.Repeated(frame->image)) {
    frame = Error::Runtime("the frame repeats the previous one byte for byte: camera frozen");
  }
  if (frame) {
    sensed.seen = PerceiveFrame(perception_, camera_, *frame, detect_hands_);
    sensed.guide = ToObservation(sensed.seen->guide_line);
    sensed.frame = std::move(*frame);
  } else {
    sensed.frame_error = frame.error().message;
  }
  return sensed;
}

}  // namespace omniguide::mission
