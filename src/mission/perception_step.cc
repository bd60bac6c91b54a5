#include "omniguide/mission/perception_step.h"

#include <cmath>
#include <cstring>

#include "omniguide/core/hash.h"
#include "omniguide/vision/pixel_reads.h"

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

bool RepeatedFrameDetector::Repeated(const cv::Mat& image, const cv::Mat* valid) {
  std::uint64_t hash = HashMix(static_cast<std::uint64_t>(image.rows) << 32 |
                               static_cast<std::uint64_t>(image.cols * image.channels()));
  // Every 8th row: a fresh frame's sensor noise changes every row, a frozen one none, and the
  // hash costs 0.35 ms instead of 2.8 ms a 1600 × 1200 frame.
  constexpr int kRowStride = 8;
  const std::size_t row_bytes = image.cols * image.elemSize();
  const bool masked = valid && !valid->empty() && valid->size() == image.size() &&
                      valid->type() == CV_8UC1 && image.type() == CV_8UC3;
  for (int r = 0; r < image.rows; r += kRowStride) {
    const uchar* row = image.ptr(r);
    if (masked) {  // the valid pixels only: the others are not the scene's
      const uchar* inside = valid->ptr<uchar>(r);
      for (int u = 0; u < image.cols; ++u) {
        if (!inside[u]) continue;
        const uchar* p = row + 3 * u;
        hash =
            HashMix(hash ^ (static_cast<std::uint64_t>(u) << 24 | p[0] << 16 | p[1] << 8 | p[2]));
      }
      continue;
    }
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
  if (frame && frame->valid && reads_ && frame->valid != holds_checked_) {
    if (!vision::FrameHolds(*frame->valid, *reads_)) {
      frame = Error::Runtime("the frame lacks pixels perception reads (its valid mask)");
    } else {
      holds_checked_ = frame->valid;
    }
  }
  if (frame && repeated_frames_.Repeated(frame->image, frame->valid.get())) {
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

void SenseStage::RequestPixels(const cv::Mat& also) {
  cv::Mat reads = vision::EmptyReads(
      cv::Size(perception_.camera().config().width, perception_.camera().config().height));
  perception_.MarkReads(reads, detect_hands_);
  if (!also.empty() && also.size() == reads.size() && also.type() == CV_8UC1) reads |= also;
  reads_ = std::make_shared<const cv::Mat>(std::move(reads));
  holds_checked_.reset();
  camera_.RequestPixels(reads_);
}

}  // namespace omniguide::mission
