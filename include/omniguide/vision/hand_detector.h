// Hand poses on the camera enclosure (thesis §5.4, Alg. 5.6–5.9): skin by YCbCr (Eq. 5.13–
// 5.14) with the luminance threshold scaled to the frame (Alg. 5.8, Eq. 5.20), the largest
// skin blob per region tested by the axis-aligned ellipse fit (Alg. 5.6, Eq. 5.17) and by its
// compactness (Alg. 5.7, Eq. 5.18–5.19 with ERRATA 13: d_mean is a mean).
//
// The four regions (Table 5.1, Fig. 5.14) are not pixel rectangles: each is an azimuth sector
// of Mirror 1's image around the enclosure direction (UP θ = π, DOWN 0, LEFT −π/2, RIGHT π/2,
// CCS azimuth; image up is −Y) over the heights of the enclosure a hand covers. Every sample
// pixel is mapped once to where its ray meets the enclosure cylinder — (arc length across,
// height along the axis) in metres — so the shape tests are in metres and hold for any image
// size: Eq. 5.17's a runs across the enclosure, b along it, and the thesis's one allowed pose
// (fingers gathered, pointing along the enclosure) has b > a.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/vision/hand_commands.h"

namespace omniguide::vision {

enum class EnclosureRegion { kUp = 0, kDown = 1, kLeft = 2, kRight = 3 };
constexpr int kEnclosureRegionCount = 4;
const char* ToString(EnclosureRegion region);
const char* ToString(HandSighting sighting);

struct HandDetectorOptions {
  /// m between Mirror 1's rim and the enclosure surface (the enclosure's radius is the rim's
  /// plus this).
  double enclosure_clearance = 0.02;
  double height_min = -0.13;        ///< m: lowest CCS Z of the enclosure a hand covers
  double region_half_width = 0.52;  ///< rad (30°) either side of a region's azimuth
  double sample_spacing = 0.004;    ///< m on the enclosure between sampled pixels
  // Eq. 5.13 (8-bit YCbCr, ITU-R BT.601): skin is Y ≤ threY, threY scaled by Alg. 5.8.
  double luminance_threshold = 215.0;  ///< threY at the base luminance
  /// Below this Y (scaled like threY) chroma is mostly noise: not skin.
  double luminance_min = 25.0;
  // Eq. 5.14 on chroma relative to luminance, (C − 128)/Y, not on raw C_b, C_r (deviation,
  // see the issue note): the chroma offsets scale with the light like Y does, so fixed raw
  // bounds let a red curb in shade (raw C_r ≈ 150–166) into the skin band while a lit hand
  // leaves it. As ratios, skin sits at C_r ≈ +0.14…+0.18 and C_b ≈ −0.16…−0.13 however it is
  // lit; the red curb is at C_r ≈ +0.55, sidewalk and road near 0, sky at C_r < 0.
  double cb_ratio_min = -0.30, cb_ratio_max = -0.06;
  double cr_ratio_min = 0.07, cr_ratio_max = 0.32;
  double min_blob_fraction = 0.06;   ///< of a region's samples: smaller blobs are noise
  double ellipse_threshold = 0.004;  ///< m: Alg. 5.6 Step 4, a hand needs b − a ≥ this
  double compactness_min = 0.012;    ///< m: Eq. 5.19 thre₁ < d_mean …
  double compactness_max = 0.05;     ///< m: … < thre₂
  bool IsValid(std::string* error) const;
};

struct RegionDetection {
  EnclosureRegion region = EnclosureRegion::kUp;
  int samples = 0;          ///< sampled pixels in the region
  int skin = 0;             ///< of them classified skin
  int blob = 0;             ///< in the largest connected skin blob
  double a = 0.0, b = 0.0;  ///< m: Eq. 5.17 (NaN when the fit is degenerate)
  double d_mean = 0.0;      ///< m: Eq. 5.18 with ERRATA 13
  bool hand = false;
  std::string reason;                  ///< why not a hand (empty when hand)
  cv::Point2d centre;                  ///< image pixel of the blob's centre
  std::vector<cv::Point> blob_pixels;  ///< image pixels of the blob (for figures)
};

struct HandDetection {
  HandSighting sighting = HandSighting::kNone;
  std::array<RegionDetection, kEnclosureRegionCount> regions;
  double luminance = 0.0;            ///< Y_input of Alg. 5.8
  double luminance_threshold = 0.0;  ///< threY' of Eq. 5.20
  std::string note;                  ///< e.g. an ambiguous combination of regions
};

class HandDetector {
 public:
  static Expected<HandDetector> Create(const optics::TwoMirrorCamera& camera,
                                       const HandDetectorOptions& options);

  /// Records Y_base (Alg. 5.8 input) from a frame without a hand.
  Status SetBase(const cv::Mat& bgr);
  /// Alg. 5.9: one frame's sighting. A frame of the wrong size gives kNone with a note.
  HandDetection Detect(const cv::Mat& bgr) const;

  /// Marks on `reads` (CV_8UC1, the frame's size) the pixels Detect reads.
  void MarkReads(cv::Mat& reads) const;

  double base_luminance() const { return base_luminance_; }
  const HandDetectorOptions& options() const { return options_; }
  /// The region's sample pixels (for figures and tests).
  const std::vector<cv::Point>& region_pixels(EnclosureRegion region) const {
    return regions_[static_cast<int>(region)].pixels;
  }
  /// A region's azimuth (rad, CCS).
  static double RegionAzimuth(EnclosureRegion region);

 private:
  struct Region {
    std::vector<cv::Point> pixels;     // sampled image pixels
    std::vector<cv::Point> grid;       // their cell in the sampling grid
    std::vector<cv::Point2d> surface;  // (across, along) on the enclosure, m
    cv::Size grid_size;
  };
  double MeanLuminance(const cv::Mat& bgr) const;

  int width_ = 0, height_ = 0;
  HandDetectorOptions options_;
  std::array<Region, kEnclosureRegionCount> regions_;
  double base_luminance_ = 0.0;
};

/// Eq. 5.17 on centred points (x across, y along): the semi-axes of the axis-aligned ellipse
/// x²/a² + y²/b² = 1 fitted by least squares. NaN when degenerate.
std::pair<double, double> FitAxisAlignedEllipse(const std::vector<cv::Point2d>& centred);

}  // namespace omniguide::vision
