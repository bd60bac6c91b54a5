// Image files given to `perceive --image`: decoded as the verb decodes them (OpenCV, colour),
// then what the verb does with the frame: the teach perception's calibration on it, one
// perception cycle and the obstacle detector. The camera is the shipped one on a sensor 4×
// smaller (400 × 300 px, the seeds' size), so a harness run sees many inputs; a decoded frame
// of any other size or depth must be refused or perceived, never crash.
#include <opencv2/imgcodecs.hpp>

#include "fuzz/fuzz_support.h"
#include "omniguide/vision/obstacle_detection.h"
#include "omniguide/vision/perception.h"

using namespace omniguide;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;  // imdecode asserts on no bytes; imread of an empty file gives none
  const cv::Mat bytes(1, static_cast<int>(size), CV_8U, const_cast<std::uint8_t*>(data));
  const cv::Mat frame = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (frame.empty()) return 0;
  const optics::TwoMirrorCamera& camera = fuzz::ShippedCamera(4);
  const vision::PerceptionOptions options;
  // The seeds are the corner world's start: 1.0 m from the curb.
  constexpr double kCurbDistance = 1.0;
  const Expected<vision::TeachPerception> perception =
      vision::TeachPerception::Calibrate(frame, camera, kCurbDistance, options);
  if (!perception) return 0;
  const vision::PerceptionResult result = perception->Perceive(frame, 1.0);
  static const Expected<vision::ObstacleDetector> detector =
      vision::ObstacleDetector::Create(camera);
  if (!detector) return 0;
  const vision::GuideLineResult& g = result.guide_line;
  constexpr double kSidewalkWidth = 3.0;
  const vision::SidewalkStrip strip = vision::StripFromGuideLine(
      g.found, g.gamma, g.distance, options.guide_line.curb_side, kCurbDistance, kSidewalkWidth);
  (void)detector->Detect(frame, vision::PavingColours::Build(perception->colours().sidewalk),
                         strip);
  return 0;
}
