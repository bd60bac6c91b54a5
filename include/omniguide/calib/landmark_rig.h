// Calibration landmarks around the two-mirror camera and their detections.
//
// Landmarks are points at known CCS positions (m). The thesis's rig is Table 4.4's grid read as
// ERRATA 9: a plane A perpendicular to the optical axis 0.57 m on the lens side of O₁, with
// X ∈ {−1.2 … 1.2} step 0.2 m and Y ∈ {−0.8, −1.2} m: 26 points on one side of the camera,
// all seen by both mirrors. The ring rig puts landmarks all the way round (every azimuth),
// which a camera whose mirrors are off the lens axis needs: a lateral offset or a tilt shows as
// a once-per-turn pattern in azimuth that a one-sided grid hardly sees.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"

namespace omniguide::calib {

/// Table 4.4's 26 landmarks in the CCS (ERRATA 9), in the table's row order.
std::vector<Eigen::Vector3d> ThesisTable44Landmarks();

/// Landmarks on coaxial cylinders round the camera: every `azimuth_step` rad one column of
/// landmarks at every height (CCS z, m), the columns taking the radii in turn. Defaults: 48
/// columns 7.5° apart on radii 0.8, 1.2, 1.7, 2.5 m, heights −0.85, −0.6, −0.35, −0.1 m
/// (192 landmarks; a rig on the floor round a camera 0.85 m up), spanning both mirrors'
/// elevations all round. One radius per column keeps each column's landmarks at well
/// separated elevations, so that their images never touch.
struct RingRigOptions {
  double azimuth_step = 7.5 * 3.14159265358979323846 / 180.0;  ///< rad, > 0
  std::vector<double> radii{0.8, 1.2, 1.7, 2.5};               ///< m from the axis, > 0
  std::vector<double> heights{-0.85, -0.6, -0.35, -0.1};       ///< CCS z (m)
  double azimuth_phase = 0.0;  ///< rad, added to every azimuth (a second, interleaved rig)
  bool IsValid(std::string* error) const;
};
std::vector<Eigen::Vector3d> RingRigLandmarks(const RingRigOptions& options = {});

/// One landmark's detection in each mirror (nullopt: not seen through that mirror).
struct LandmarkDetection {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   ///< CCS, m (the rig's known position)
  std::array<std::optional<Eigen::Vector2d>, 2> pixel;  ///< [0] Mirror 1, [1] Mirror 2 (px)
};

/// The landmarks as `camera` (usually as built) images them, each pixel with independent
/// Gaussian noise of `pixel_sigma` px per axis (fixed `seed`: the same inputs give the same
/// detections). A landmark a mirror does not show has no pixel in it.
std::vector<LandmarkDetection> DetectLandmarksExactly(const optics::TwoMirrorCamera& camera,
                                                      const std::vector<Eigen::Vector3d>& landmarks,
                                                      double pixel_sigma, std::uint64_t seed);

/// Index of the mirror in LandmarkDetection::pixel.
inline int MirrorIndex(optics::MirrorId id) { return id == optics::MirrorId::kMirror1 ? 0 : 1; }
/// The name each mirror goes by in files, JSON and messages, by MirrorIndex.
inline constexpr const char* kMirrorKeys[] = {"mirror1", "mirror2"};

/// Mean and max 3-D error (m) of landmark estimates against the truth, over the landmarks
/// that have an estimate; `located` counts them.
struct LocationErrors {
  double mean = 0.0, max = 0.0, median = 0.0;
  int located = 0, landmarks = 0;
};
LocationErrors SummariseLocationErrors(const std::vector<Eigen::Vector3d>& truth,
                                       const std::vector<std::optional<Eigen::Vector3d>>& estimate);

/// Locates a landmark from its Mirror 1 and Mirror 2 pixels (a calibration's 3-D estimate).
using LandmarkLocator =
    std::function<std::optional<Eigen::Vector3d>(const Eigen::Vector2d&, const Eigen::Vector2d&)>;
/// The locator's errors on `landmarks` imaged by `camera` with `pixel_sigma` noise, averaged
/// over `trials` independent detections (seeds seed, seed + 1, …): mean and median are the
/// trials' means, max the worst landmark of any trial, located the fewest of any trial. With
/// the camera's own triangulation as the locator this is the noise floor: what the noise costs
/// a perfect calibration.
LocationErrors EvaluateLocator(const optics::TwoMirrorCamera& camera,
                               const std::vector<Eigen::Vector3d>& landmarks,
                               const LandmarkLocator& locate, double pixel_sigma, int trials,
                               std::uint64_t seed);
/// The camera's own triangulation as a locator.
LandmarkLocator TriangulationLocator(const optics::TwoMirrorCamera& camera);

}  // namespace omniguide::calib
