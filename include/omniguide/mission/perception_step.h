// The perception steps the teach and guide cycles share: the start's exposure calibration
// grabs (Alg. 5.1), one frame perceived with the exposure carried to the next, and the guide
// line as nav sees it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "omniguide/core/expected.h"
#include "omniguide/nav/teach_control.h"
#include "omniguide/robot/interfaces.h"
#include "omniguide/vision/perception.h"

namespace omniguide::mission {

/// A frame, trying up to `attempts` captures (≥ 1); the last error when none came.
Expected<robot::OmniFrame> CaptureWithRetries(robot::OmniCamera& camera, int attempts);

/// A frame at a given exposure, for TeachPerception::Calibrate (up to `attempts` captures
/// each); empty when `enabled` is false.
std::function<Expected<cv::Mat>(double)> ExposureGrabber(robot::OmniCamera& camera, bool enabled,
                                                         int attempts = 1);

/// Perceives `frame` and sets the camera's exposure for the next one (Eq. 5.7); the hand is
/// looked for only when `detect_hands`.
vision::PerceptionResult PerceiveFrame(const vision::TeachPerception& perception,
                                       robot::OmniCamera& camera, const robot::OmniFrame& frame,
                                       bool detect_hands = true);

/// A camera whose driver froze sends the same image again, byte for byte; a real sensor's noise
/// never repeats a frame. The missions treat a repeated frame as no
/// frame, so a frozen camera stops the robot as a lost one does instead of steering it by an
/// old picture. (A simulated world without sensor noise, standing still, repeats frames too:
/// the robot then waits until something in view changes.)
class RepeatedFrameDetector {
 public:
  /// Whether `image` has the same bytes as the previous image given, on every 8th row
  /// (hashed: ≈ 0.35 ms a 1600 × 1200 frame); with a `valid` mask (robot::OmniFrame::valid),
  /// only its valid pixels count.
  bool Repeated(const cv::Mat& image, const cv::Mat* valid = nullptr);

 private:
  std::optional<std::uint64_t> last_hash_;
};

/// The guide line (γ, d, curb ahead) in nav's terms.
nav::GuideObservation ToObservation(const vision::GuideLineResult& line);

/// Every field finite: a driver that lost its odometry sends NaN, and the cycle then keeps
/// its last estimate.
bool IsFinite(const robot::Odometry& odometry);

/// What the sense stage read at the start of one cycle.
struct SensedCycle {
  robot::Time time = 0.0;  ///< s, the mission clock
  robot::Odometry odometry;
  bool odometry_ok = false;  ///< IsFinite(odometry)
  std::optional<robot::OmniFrame> frame;
  std::string frame_error;                       ///< why there is no frame
  std::optional<vision::PerceptionResult> seen;  ///< the frame perceived
  nav::GuideObservation guide;                   ///< the guide line, when there is a frame

  /// The frame's stamp (s), for the safety supervisor's frame timeout; none without a frame.
  std::optional<robot::Time> frame_stamp() const {
    return frame ? std::optional<robot::Time>(frame->stamp) : std::nullopt;
  }
};

/// The sense stage the teach and guide cycles share: the odometry, then a frame (one that
/// repeats the last byte for byte is none), perceived with the exposure carried to the next.
class SenseStage {
 public:
  /// `detect_hands`: whether the hand on the enclosure is looked for (teach only).
  SenseStage(robot::OmniCamera& camera, robot::DriveBase& drive, robot::Clock& clock,
             const vision::TeachPerception& perception, bool detect_hands);
  SensedCycle Sense();

  /// Tells the camera the pixels this stage's perception reads and those `also` marks (the
  /// guide's obstacle detectors'; CV_8UC1 of the image size, or empty), so that a simulator
  /// renders only them. From then on a frame that says which pixels it holds and lacks one
  /// of these is no frame. Call it once perception is calibrated: its reads are fixed then.
  void RequestPixels(const cv::Mat& also = {});

 private:
  robot::OmniCamera& camera_;
  robot::DriveBase& drive_;
  robot::Clock& clock_;
  const vision::TeachPerception& perception_;
  bool detect_hands_;
  RepeatedFrameDetector repeated_frames_;
  std::shared_ptr<const cv::Mat> reads_;  // what was requested (null: nothing yet)
  // The last valid mask found to hold reads_ (kept, so that its address is not reused).
  std::shared_ptr<const cv::Mat> holds_checked_;
};

}  // namespace omniguide::mission
