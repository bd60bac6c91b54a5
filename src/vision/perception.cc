#include "omniguide/vision/perception.h"

#include <algorithm>
#include <cmath>

#include "omniguide/core/pose.h"
#include "omniguide/vision/pixel_reads.h"

namespace omniguide::vision {
namespace {

// Pixels of the frame that show the base-frame ground points, in both mirrors.
std::vector<Hsi> SampleGround(const cv::Mat& bgr, const optics::TwoMirrorCamera& camera,
                              double x_min, double x_max, double y0, double y1, double step) {
  const Pose3 T_cam_base = camera.T_base_cam().inverse();
  std::vector<Hsi> samples;
  const double y_lo = std::min(y0, y1), y_hi = std::max(y0, y1);
  for (double x = x_min; x <= x_max + 1e-9; x += step) {
    for (double y = y_lo; y <= y_hi + 1e-9; y += step) {
      for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
        const std::optional<Eigen::Vector2d> q =
            camera.Project(T_cam_base * Eigen::Vector3d(x, y, 0.0), id);
        if (!q) continue;
        const int u = static_cast<int>(std::lround(q->x())),
                  v = static_cast<int>(std::lround(q->y()));
        if (u < 0 || v < 0 || u >= bgr.cols || v >= bgr.rows) continue;
        samples.push_back(ToHsi(bgr.at<cv::Vec3b>(v, u)));
      }
    }
  }
  return samples;
}

bool FrameFits(const cv::Mat& bgr, const optics::TwoMirrorCamera& camera) {
  return !bgr.empty() && bgr.type() == CV_8UC3 && bgr.cols == camera.config().width &&
         bgr.rows == camera.config().height;
}

}  // namespace

bool PerceptionOptions::IsValid(std::string* error) const {
  if (!guide_line.IsValid(error) || !hand.IsValid(error) || !exposure.IsValid(error)) return false;
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(sidewalk_threshold > 0.0) || !(curb_hue_margin >= 0.0) || !(curb_saturation_margin >= 0.0))
    return fail("colour thresholds must be positive");
  if (!(sidewalk_near > 0.0 && sidewalk_curb_gap >= 0.0 && curb_inset >= 0.0 && curb_depth > 0.0 &&
        train_x_max > train_x_min && train_step > 0.0)) {
    return fail("training regions out of range");
  }
  if (intensity_stride < 1) return fail("intensity stride must be >= 1");
  return true;
}

Expected<TeachPerception> TeachPerception::Calibrate(
    const cv::Mat& start_frame, const optics::TwoMirrorCamera& camera, double curb_distance,
    const PerceptionOptions& options,
    const std::function<Expected<cv::Mat>(double)>& set_exposure_and_grab) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  if (!FrameFits(start_frame, camera)) {
    return Error::InvalidInput(
        "calibration frame must be 8-bit BGR " + std::to_string(camera.config().width) + "x" +
        std::to_string(camera.config().height) + ", got " + std::to_string(start_frame.cols) + "x" +
        std::to_string(start_frame.rows));
  }
  if (!(curb_distance > options.sidewalk_near + options.sidewalk_curb_gap) ||
      !std::isfinite(curb_distance)) {
    return Error::InvalidInput("curb distance at the start must exceed " +
                               std::to_string(options.sidewalk_near + options.sidewalk_curb_gap) +
                               " m");
  }
  TeachPerception p(camera, options);
  const double side = -SideSign(options.guide_line.curb_side);
  const std::vector<Hsi> sidewalk = SampleGround(
      start_frame, camera, options.train_x_min, options.train_x_max, side * options.sidewalk_near,
      side * (curb_distance - options.sidewalk_curb_gap), options.train_step);
  Expected<SidewalkColourModel> model =
      SidewalkColourModel::Train(sidewalk, options.sidewalk_threshold);
  if (!model) return Error::InvalidInput("sidewalk colour: " + model.error().message);
  // The curb's top strip: it stands curb-height above the ground, but at these distances the
  // ground points just beyond the edge still land on the curb's side face or top.
  std::vector<Hsi> curb = SampleGround(
      start_frame, camera, options.train_x_min, options.train_x_max,
      side * (curb_distance + options.curb_inset),
      side * (curb_distance + options.curb_inset + options.curb_depth), options.train_step / 2.0);
  // Keep what the sidewalk model rejects: the curb is what the sidewalk is not.
  curb.erase(
      std::remove_if(curb.begin(), curb.end(), [&](const Hsi& h) { return model->IsSidewalk(h); }),
      curb.end());
  Expected<HueSaturationBand> band =
      HueSaturationBand::FromSamples(curb, options.curb_hue_margin, options.curb_saturation_margin);
  if (!band) return Error::InvalidInput("curb colour: " + band.error().message);
  p.colours_ = CurbColours{*model, *band};
  p.colour_memo_ = std::make_shared<const CurbColourMemo>();

  // Where the intensity is measured: the lateral window's pixels in both mirrors.
  const std::array<PixelWindow, 2> windows =
      ToPixelWindows(WindowOverGround(LateralGround(options.guide_line), camera), camera);
  for (const PixelWindow& w : windows) {
    for (int v = 0; v < w.bounds.height; v += options.intensity_stride) {
      for (int u = 0; u < w.bounds.width; u += options.intensity_stride) {
        if (w.mask.at<uchar>(v, u))
          p.intensity_pixels_.emplace_back(w.bounds.x + u, w.bounds.y + v);
      }
    }
  }
  if (p.intensity_pixels_.empty()) {
    return Error::InvalidInput("the lateral window lies outside the image for this camera");
  }
  Expected<double> base = p.WindowIntensity(start_frame);
  if (!base) return base.error();
  p.base_intensity_ = *base;

  Expected<HandDetector> hand = HandDetector::Create(camera, options.hand);
  if (!hand) return hand.error();
  if (Status s = hand->SetBase(start_frame); !s) return s.error();
  p.hand_ = std::move(*hand);

  if (set_exposure_and_grab) {
    const auto measure = [&](double exposure) -> Expected<double> {
      Expected<cv::Mat> frame = set_exposure_and_grab(exposure);
      if (!frame) return frame.error();
      return p.WindowIntensity(*frame);
    };
    Expected<ExposureController> controller =
        ExposureController::Calibrate(measure, p.base_intensity_, options.exposure);
    if (!controller) return controller.error();
    p.exposure_ = std::move(*controller);
  }
  return p;
}

Expected<double> TeachPerception::WindowIntensity(const cv::Mat& bgr) const {
  if (!FrameFits(bgr, camera_)) {
    return Error::InvalidInput("frame is not 8-bit BGR " + std::to_string(camera_.config().width) +
                               "x" + std::to_string(camera_.config().height));
  }
  double sum = 0.0;
  for (const cv::Point& p : intensity_pixels_) {
    const cv::Vec3b& c = bgr.at<cv::Vec3b>(p);
    sum += (c[0] + c[1] + c[2]) / 3.0;
  }
  return sum / static_cast<double>(intensity_pixels_.size());
}

PerceptionResult TeachPerception::Perceive(const cv::Mat& bgr, double exposure_now,
                                           bool detect_hands) const {
  PerceptionResult result;
  result.next_exposure = exposure_now;
  const Expected<double> intensity = WindowIntensity(bgr);
  if (intensity) {
    result.intensity = *intensity;
    if (exposure_) result.next_exposure = exposure_->Update(exposure_now, *intensity);
  }
  if (detect_hands) result.hand = hand_->Detect(bgr);
  result.guide_line =
      DetectGuideLine(bgr, camera_, colours_, options_.guide_line, colour_memo_.get());
  return result;
}

void TeachPerception::MarkReads(cv::Mat& reads, bool detect_hands) const {
  for (const cv::Point& p : intensity_pixels_) MarkRead(reads, p.x, p.y);
  if (detect_hands) hand_->MarkReads(reads);
  MarkGuideLineReads(camera_, options_.guide_line, reads);
}

}  // namespace omniguide::vision
