#include "omniguide/calib/landmark_rig.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace omniguide::calib {

std::vector<Eigen::Vector3d> ThesisTable44Landmarks() {
  // ERRATA 9: the constant −57 cm is the distance along the optical axis (lens side of O₁); the
  // two rows are the other coordinate of plane A, X runs −120 … 120 cm in steps of 20 cm.
  constexpr double kAxial = -0.57, kStep = 0.20, kHalfSpan = 1.20;
  constexpr double kRows[] = {-0.80, -1.20};
  std::vector<Eigen::Vector3d> landmarks;
  for (const double row : kRows) {
    for (int k = 0; k <= static_cast<int>(std::lround(2.0 * kHalfSpan / kStep)); ++k) {
      landmarks.emplace_back(-kHalfSpan + k * kStep, row, kAxial);
    }
  }
  return landmarks;
}

bool RingRigOptions::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(azimuth_step > 1e-3) || azimuth_step > 3.2) return fail("azimuth step must be in (0, π]");
  if (radii.empty() || heights.empty()) return fail("the ring rig needs radii and heights");
  for (const double r : radii) {
    if (!(r > 0.0) || !std::isfinite(r)) return fail("ring radii must be > 0 m");
  }
  for (const double h : heights) {
    if (!std::isfinite(h)) return fail("ring heights must be finite");
  }
  if (!std::isfinite(azimuth_phase)) return fail("azimuth phase must be finite");
  return true;
}

std::vector<Eigen::Vector3d> RingRigLandmarks(const RingRigOptions& options) {
  std::vector<Eigen::Vector3d> landmarks;
  if (!options.IsValid(nullptr)) return landmarks;
  const int azimuths = static_cast<int>(std::floor(2.0 * M_PI / options.azimuth_step + 1e-9));
  for (int k = 0; k < azimuths; ++k) {
    const double azimuth = options.azimuth_phase + k * options.azimuth_step;
    const double radius = options.radii[k % options.radii.size()];
    for (const double height : options.heights) {
      landmarks.emplace_back(radius * std::sin(azimuth), radius * std::cos(azimuth), height);
    }
  }
  return landmarks;
}

std::vector<LandmarkDetection> DetectLandmarksExactly(const optics::TwoMirrorCamera& camera,
                                                      const std::vector<Eigen::Vector3d>& landmarks,
                                                      double pixel_sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<LandmarkDetection> detections;
  detections.reserve(landmarks.size());
  for (const Eigen::Vector3d& p : landmarks) {
    LandmarkDetection detection;
    detection.position = p;
    for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
      // Draw the noise whether or not the mirror sees the point, so one landmark's visibility
      // does not shift every later landmark's noise.
      // v's draw first, then u's: the order GCC gave the two constructor arguments (C++
      // leaves it unspecified; Clang went left to right), kept so seeded runs are unchanged.
      const double noise_v = noise(rng);
      const Eigen::Vector2d e(noise(rng), noise_v);
      const std::optional<Eigen::Vector2d> q =
          camera.Project(p, id, optics::ProjectionMethod::kExactReflection);
      if (q) detection.pixel[MirrorIndex(id)] = *q + pixel_sigma * e;
    }
    detections.push_back(detection);
  }
  return detections;
}

LocationErrors SummariseLocationErrors(
    const std::vector<Eigen::Vector3d>& truth,
    const std::vector<std::optional<Eigen::Vector3d>>& estimate) {
  LocationErrors summary;
  summary.landmarks = static_cast<int>(truth.size());
  std::vector<double> errors;
  for (std::size_t i = 0; i < truth.size() && i < estimate.size(); ++i) {
    if (!estimate[i]) continue;
    errors.push_back((*estimate[i] - truth[i]).norm());
  }
  summary.located = static_cast<int>(errors.size());
  if (errors.empty()) return summary;
  double sum = 0.0;
  for (const double e : errors) sum += e;
  summary.mean = sum / errors.size();
  summary.max = *std::max_element(errors.begin(), errors.end());
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  summary.median = errors[errors.size() / 2];
  return summary;
}

LocationErrors EvaluateLocator(const optics::TwoMirrorCamera& camera,
                               const std::vector<Eigen::Vector3d>& landmarks,
                               const LandmarkLocator& locate, double pixel_sigma, int trials,
                               std::uint64_t seed) {
  LocationErrors total;
  total.landmarks = static_cast<int>(landmarks.size());
  total.located = total.landmarks;
  if (trials < 1) return total;
  for (int trial = 0; trial < trials; ++trial) {
    const std::vector<LandmarkDetection> detections =
        DetectLandmarksExactly(camera, landmarks, pixel_sigma, seed + trial);
    std::vector<std::optional<Eigen::Vector3d>> estimates;
    for (const LandmarkDetection& d : detections) {
      estimates.push_back(d.pixel[0] && d.pixel[1] ? locate(*d.pixel[0], *d.pixel[1])
                                                   : std::nullopt);
    }
    const LocationErrors one = SummariseLocationErrors(landmarks, estimates);
    total.mean += one.mean / trials;
    total.median += one.median / trials;
    total.max = std::max(total.max, one.max);
    total.located = std::min(total.located, one.located);
  }
  return total;
}

LandmarkLocator TriangulationLocator(const optics::TwoMirrorCamera& camera) {
  return [&camera](const Eigen::Vector2d& q1,
                   const Eigen::Vector2d& q2) -> std::optional<Eigen::Vector3d> {
    const std::optional<optics::StereoPoint> p = camera.Triangulate(q1, q2);
    if (!p) return std::nullopt;
    return p->point;
  };
}

}  // namespace omniguide::calib
