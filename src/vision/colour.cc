#include "omniguide/vision/colour.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "omniguide/core/pose.h"
#include "omniguide/core/units.h"

namespace omniguide::vision {

double HueDifference(double a, double b) { return WrapAngle(a - b); }

Hsi ToHsi(const cv::Vec3b& bgr) {
  const double b = bgr[0] / 255.0, g = bgr[1] / 255.0, r = bgr[2] / 255.0;
  Hsi hsi;
  hsi.intensity = (r + g + b) / 3.0;
  if (hsi.intensity <= 0.0) return hsi;
  hsi.saturation = 1.0 - std::min({r, g, b}) / hsi.intensity;
  const double numerator = 0.5 * ((r - g) + (r - b));
  const double denominator = std::sqrt((r - g) * (r - g) + (r - b) * (g - b));
  if (denominator <= 1e-12) return hsi;  // grey: hue undefined, report 0
  const double theta = std::acos(std::clamp(numerator / denominator, -1.0, 1.0));
  hsi.hue = b > g ? 2.0 * kPi - theta : theta;
  if (hsi.hue >= 2.0 * kPi) hsi.hue -= 2.0 * kPi;
  return hsi;
}

bool HueSaturationBand::IsValid(std::string* error) const {
  const auto in_circle = [](double h) { return std::isfinite(h) && h >= 0.0 && h < 2.0 * kPi; };
  if (!in_circle(hue_min) || !in_circle(hue_max)) {
    if (error) *error = "hue thresholds must be in [0, 360) degrees";
    return false;
  }
  if (!(saturation_min >= 0.0 && saturation_max <= 1.0 && saturation_min <= saturation_max)) {
    if (error) *error = "saturation thresholds must satisfy 0 <= min <= max <= 1";
    return false;
  }
  return true;
}

bool HueSaturationBand::Contains(const Hsi& colour) const {
  const bool hue_ok = hue_min <= hue_max ? (colour.hue >= hue_min && colour.hue <= hue_max)
                                         : (colour.hue >= hue_min || colour.hue <= hue_max);
  return hue_ok && colour.saturation >= saturation_min && colour.saturation <= saturation_max;
}

Expected<HueSaturationBand> HueSaturationBand::FromSamples(const std::vector<Hsi>& samples,
                                                           double hue_margin,
                                                           double saturation_margin) {
  if (!(hue_margin >= 0.0 && hue_margin < kPi) || !(saturation_margin >= 0.0)) {
    return Error::InvalidInput("curb band margins out of range");
  }
  if (samples.size() < 3) {
    return Error::InvalidInput("training the curb colour needs at least 3 pixels, got " +
                               std::to_string(samples.size()));
  }
  double sx = 0.0, sy = 0.0, mean_saturation = 0.0;
  for (const Hsi& s : samples) {
    sx += s.saturation * std::cos(s.hue);
    sy += s.saturation * std::sin(s.hue);
    mean_saturation += s.saturation;
  }
  mean_saturation /= static_cast<double>(samples.size());
  if (mean_saturation < 0.05) {
    return Error::InvalidInput("the curb samples are grey (mean saturation " +
                               std::to_string(mean_saturation) + "): no hue band to learn");
  }
  const double mean_hue = std::atan2(sy, sx);
  std::vector<double> offsets, saturations;
  for (const Hsi& s : samples) {
    offsets.push_back(HueDifference(s.hue, mean_hue));
    saturations.push_back(s.saturation);
  }
  const auto percentile = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(std::round(q * static_cast<double>(v.size() - 1)))];
  };
  const auto wrap = [](double h) {
    h = std::fmod(h, 2.0 * kPi);
    return h < 0.0 ? h + 2.0 * kPi : h;
  };
  HueSaturationBand band;
  band.hue_min = wrap(mean_hue + percentile(offsets, 0.01) - hue_margin);
  band.hue_max = wrap(mean_hue + percentile(offsets, 0.99) + hue_margin);
  band.saturation_min = std::max(0.0, percentile(saturations, 0.01) - saturation_margin);
  band.saturation_max = std::min(1.0, percentile(saturations, 0.99) + saturation_margin);
  return band;
}

Expected<SidewalkColourModel> SidewalkColourModel::Train(const std::vector<Hsi>& samples,
                                                         double threshold) {
  if (!(threshold > 0.0) || !std::isfinite(threshold)) {
    return Error::InvalidInput("the Mahalanobis threshold must be > 0");
  }
  if (samples.size() < 3) {
    return Error::InvalidInput("training the sidewalk colour needs at least 3 pixels, got " +
                               std::to_string(samples.size()));
  }
  SidewalkColourModel model;
  model.threshold_ = threshold;
  // Circular mean of the hue, weighted by saturation (hue means little for grey pixels).
  double sx = 0.0, sy = 0.0;
  for (const Hsi& s : samples) {
    const double weight = std::max(s.saturation, 1e-6);
    sx += weight * std::cos(s.hue);
    sy += weight * std::sin(s.hue);
  }
  model.mean_hue_ = std::atan2(sy, sx);
  if (model.mean_hue_ < 0.0) model.mean_hue_ += 2.0 * kPi;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Hsi& s : samples) mean += model.Features(s);
  mean /= static_cast<double>(samples.size());
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const Hsi& s : samples) {
    const Eigen::Vector2d e = model.Features(s) - mean;
    covariance += e * e.transpose();
  }
  covariance /= static_cast<double>(samples.size() - 1);
  // A small floor keeps a nearly uniform class invertible: 0.5° of hue, 0.005 of saturation.
  covariance(0, 0) += std::pow(DegToRad(0.5), 2);
  covariance(1, 1) += 0.005 * 0.005;
  model.mean_ = mean;
  model.covariance_ = covariance;
  model.information_ = covariance.inverse();
  return model;
}

Expected<SidewalkColourModel> SidewalkColourModel::TrainFromImage(const cv::Mat& bgr,
                                                                  const cv::Mat& mask,
                                                                  double threshold) {
  if (bgr.type() != CV_8UC3) return Error::InvalidInput("training image must be 8-bit BGR");
  if (mask.size() != bgr.size() || mask.type() != CV_8UC1) {
    return Error::InvalidInput("training mask must be 8-bit, the image's size");
  }
  std::vector<Hsi> samples;
  for (int v = 0; v < bgr.rows; ++v) {
    for (int u = 0; u < bgr.cols; ++u) {
      if (mask.at<uchar>(v, u)) samples.push_back(ToHsi(bgr.at<cv::Vec3b>(v, u)));
    }
  }
  return Train(samples, threshold);
}

Eigen::Vector2d SidewalkColourModel::Features(const Hsi& colour) const {
  return {HueDifference(colour.hue, mean_hue_), colour.saturation};
}

double SidewalkColourModel::MahalanobisDistance(const Hsi& colour) const {
  const Eigen::Vector2d e = Features(colour) - mean_;
  return std::sqrt(std::max(0.0, e.dot(information_ * e)));  // Eq. 5.10
}

}  // namespace omniguide::vision
