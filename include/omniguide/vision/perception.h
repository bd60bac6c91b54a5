// One teach-phase perception cycle (thesis Alg. 5.5 Steps 1–4 without the driving): measure
// the intensity where perception looks and propose the next exposure (§5.3.2), look for a hand
// on the enclosure (§5.4), and find the guide line (§5.3.4–5.3.5).
//
// Calibration at the teach start: the robot stands on the sidewalk `curb_distance` from the
// curb (the world's start_curb_distance in simulation; the user's placement on a robot). The
// sidewalk's colour model (Method 2) is trained on ground between the robot and the curb, the
// curb's hue/saturation band (Method 1) on the curb's top strip, the base intensity and the
// hand detector's base luminance on the same frame, and — given a way to set the exposure —
// Alg. 5.1 records the exposure line.
#pragma once

#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/vision/colour.h"
#include "omniguide/vision/exposure.h"
#include "omniguide/vision/guide_line.h"
#include "omniguide/vision/hand_detector.h"

namespace omniguide::vision {

struct PerceptionOptions {
  GuideLineOptions guide_line;
  HandDetectorOptions hand;
  ExposureOptions exposure;
  double sidewalk_threshold = 4.0;  ///< Mahalanobis d of Eq. 5.10 below which a pixel is sidewalk
  double curb_hue_margin = 0.14;    ///< rad (8°) added to the learnt curb hue band
  double curb_saturation_margin = 0.08;
  // Training regions at the start (base frame): sidewalk from sidewalk_near to
  // curb_distance − sidewalk_curb_gap on the curb side, x ∈ [train_x_min, train_x_max];
  // curb from curb_distance + curb_inset over curb_depth.
  double sidewalk_near = 0.3;
  double sidewalk_curb_gap = 0.15;
  double curb_inset = 0.02;
  double curb_depth = 0.08;
  double train_x_min = -0.6, train_x_max = 1.4;
  double train_step = 0.02;  ///< m between sampled ground points
  /// Every n-th pixel (in both directions) of the lateral window is used for the intensity.
  int intensity_stride = 4;
  bool IsValid(std::string* error) const;
};

struct PerceptionResult {
  double intensity = 0.0;      ///< mean intensity in the lateral window (0–255)
  double next_exposure = 1.0;  ///< Eq. 5.7 from the exposure in use
  GuideLineResult guide_line;
  HandDetection hand;
};

class TeachPerception {
 public:
  /// Trains the colour models, base intensity and hand base luminance on `start_frame`.
  /// `set_exposure_and_grab`, when given, runs Alg. 5.1 around exposure 1 (the base image's).
  static Expected<TeachPerception> Calibrate(
      const cv::Mat& start_frame, const optics::TwoMirrorCamera& camera, double curb_distance,
      const PerceptionOptions& options,
      const std::function<Expected<cv::Mat>(double)>& set_exposure_and_grab = {});

  /// One cycle on a frame taken at `exposure_now`. The guide phase takes no hand commands:
  /// with `detect_hands` false the hand is not looked for (`hand` stays empty).
  PerceptionResult Perceive(const cv::Mat& bgr, double exposure_now,
                            bool detect_hands = true) const;

  /// Marks on `reads` (CV_8UC1, the camera's image size) every pixel Perceive reads (with
  /// `detect_hands` as it will be called): fixed once calibrated.
  void MarkReads(cv::Mat& reads, bool detect_hands) const;

  /// Mean intensity in the lateral window; fails on a frame of the wrong size.
  Expected<double> WindowIntensity(const cv::Mat& bgr) const;

  const CurbColours& colours() const { return colours_; }
  double base_intensity() const { return base_intensity_; }
  const std::optional<ExposureController>& exposure() const { return exposure_; }
  const HandDetector& hand_detector() const { return *hand_; }
  const PerceptionOptions& options() const { return options_; }
  const optics::TwoMirrorCamera& camera() const { return camera_; }

 private:
  TeachPerception(const optics::TwoMirrorCamera& camera, const PerceptionOptions& options)
      : camera_(camera), options_(options) {}

  optics::TwoMirrorCamera camera_;
  PerceptionOptions options_;
  CurbColours colours_;
  double base_intensity_ = 0.0;
  std::optional<ExposureController> exposure_;
  std::optional<HandDetector> hand_;
  std::vector<cv::Point> intensity_pixels_;
  /// colours_' verdicts, shared by copies (the colours never change after calibration).
  std::shared_ptr<const CurbColourMemo> colour_memo_;
};

}  // namespace omniguide::vision
