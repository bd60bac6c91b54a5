// Extraction windows (thesis §5.3.4): a window is an azimuth range plus an elevation range per
// mirror; the camera model turns it into the pixels each mirror shows of it. The thesis gives
// its windows as pixel rectangles for its own image; those are loadable for comparison
// (config/thesis_windows.yaml) but never drive detection.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::vision {

/// Angles in the CCS: azimuth θ = atan2(X, Y) (rad), elevation from the mirror's focus O_k.
struct AngularWindow {
  double azimuth_begin = 0.0;  ///< rad; the window runs counter-clockwise from here …
  double azimuth_end = 0.0;    ///< … to here (end > begin; may pass ±π)
  /// [low, high] elevation (rad) seen from O₁ (index 0) and O₂ (index 1).
  std::array<std::pair<double, double>, 2> elevation{};
  bool IsValid(std::string* error) const;
  bool ContainsAzimuth(double azimuth) const;
};

/// The pixels one mirror shows of a window: a bounding rectangle and a mask over it.
struct PixelWindow {
  optics::MirrorId mirror = optics::MirrorId::kMirror1;
  cv::Rect bounds;  ///< in the image
  cv::Mat mask;     ///< CV_8UC1, bounds.size(); 255 inside the window
  int pixel_count = 0;
};

/// The window's pixels in both mirrors ([0]: Mirror 1, [1]: Mirror 2). A mirror whose part of
/// the window is empty gets an empty mask (pixel_count 0).
std::array<PixelWindow, 2> ToPixelWindows(const AngularWindow& window,
                                          const optics::TwoMirrorCamera& camera);

/// A rectangle of ground in the base frame (m, z = 0): x ∈ [x_min, x_max], y ∈ [y_min, y_max].
struct GroundRectangle {
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;
};
/// The smallest angular window that contains the ground rectangle as the mounted camera sees
/// it, elevations clipped to what each mirror shows.
AngularWindow WindowOverGround(const GroundRectangle& ground,
                               const optics::TwoMirrorCamera& camera);

/// One of the thesis's rectangular windows (§5.3.4, §6.2.2): pixel corners in its own image.
struct ThesisWindow {
  std::string name;                                       ///< lateral, frontal, obstacle
  double azimuth_begin_deg = 0.0, azimuth_end_deg = 0.0;  ///< as printed, in the thesis's ICS
  cv::Rect small, big;                                    ///< W_small (Mirror 2), W_big (Mirror 1)
};
/// Reads config/thesis_windows.yaml (strict: unknown keys, bad corners are errors).
Expected<std::vector<ThesisWindow>> LoadThesisWindows(const std::string& path);

}  // namespace omniguide::vision
