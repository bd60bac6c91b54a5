// Colour classification for the curb and the sidewalk (thesis §5.3.3): HSI colours, Method 1
// (hue and saturation bands, Eq. 5.8) and Method 2 (a single-class Mahalanobis rule on the
// sidewalk's (H, S), Eq. 5.9–5.10, ERRATA 16 for the numbering).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "omniguide/core/expected.h"

namespace omniguide::vision {

/// Hue (rad, [0, 2π)), saturation and intensity ([0, 1]) of an 8-bit BGR pixel, by the HSI
/// model of the thesis (Fig. 5.4): I = (R + G + B)/3, S = 1 − min(R, G, B)/I, H from the
/// angle of the chromaticity (Gonzalez & Woods). Grey pixels have S = 0 and H = 0.
struct Hsi {
  double hue = 0.0;
  double saturation = 0.0;
  double intensity = 0.0;
};
Hsi ToHsi(const cv::Vec3b& bgr);

/// Method 1 (Eq. 5.8): curb if thH₁ ≤ h ≤ thH₂ and thS₁ ≤ s ≤ thS₂. A hue band may wrap
/// through 0 (e.g. red: from 340° to 20°): then h ≥ thH₁ or h ≤ thH₂.
struct HueSaturationBand {
  double hue_min = 0.0, hue_max = 0.0;  ///< rad, in [0, 2π)
  double saturation_min = 0.0, saturation_max = 1.0;
  bool IsValid(std::string* error) const;
  bool Contains(const Hsi& colour) const;

  /// The band of sample pixels of the curb: their hue (about the circular mean) and saturation
  /// from the 1st to the 99th percentile, widened by the margins. Fails on < 3 samples or on
  /// samples too grey for a hue (mean saturation < 0.05).
  static Expected<HueSaturationBand> FromSamples(const std::vector<Hsi>& samples, double hue_margin,
                                                 double saturation_margin);
};

/// Method 2 (Eq. 5.9–5.10): the sidewalk class ω_g as a Gaussian in (hue offset, saturation),
/// the hue offset being the signed angle from the class's circular-mean hue (so a class near
/// 0°/360° does not split). A pixel is sidewalk if its Mahalanobis distance d < threshold.
class SidewalkColourModel {
 public:
  /// Trains from sample pixels of the sidewalk (≥ 3, not all identical).
  static Expected<SidewalkColourModel> Train(const std::vector<Hsi>& samples, double threshold);
  /// Trains from the pixels of `image` under `mask` (non-zero = sidewalk).
  static Expected<SidewalkColourModel> TrainFromImage(const cv::Mat& bgr, const cv::Mat& mask,
                                                      double threshold);

  /// d(X) of Eq. 5.10 (unitless).
  double MahalanobisDistance(const Hsi& colour) const;
  bool IsSidewalk(const Hsi& colour) const { return MahalanobisDistance(colour) < threshold_; }
  double threshold() const { return threshold_; }
  double mean_hue() const { return mean_hue_; }
  const Eigen::Vector2d& mean() const { return mean_; }
  const Eigen::Matrix2d& covariance() const { return covariance_; }

 private:
  Eigen::Vector2d Features(const Hsi& colour) const;
  double threshold_ = 3.0;
  double mean_hue_ = 0.0;
  Eigen::Vector2d mean_ = Eigen::Vector2d::Zero();  // (hue offset, saturation)
  Eigen::Matrix2d covariance_ = Eigen::Matrix2d::Identity();
  Eigen::Matrix2d information_ = Eigen::Matrix2d::Identity();
};

/// Signed smallest angle a − b, in (−π, π].
double HueDifference(double a, double b);

}  // namespace omniguide::vision
