// The Pioneer 3-DX sonar ring (reference/pioneer3dx.md): 16 transducers in two arrays of 8,
// each array firing one transducer at a time for 40 ms. A reading is the nearest surface in
// the transducer's cone, with range noise, random drop-outs and specular misses (a surface hit
// at more than `specular_limit` from its normal returns no echo: smooth ground and grazing
// walls stay silent).
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "omniguide/core/units.h"
#include "omniguide/robot/interfaces.h"
#include "omniguide/sim/scene.h"

namespace omniguide::sim {

// The transducer geometry is robot::PioneerSonarRing() (the mission code needs it too).

struct SonarOptions {
  double beam_width = DegToRad(15.0);       ///< full cone angle (rad)
  double min_range = 0.1, max_range = 5.0;  ///< m
  double height = 0.21;                     ///< above the ground (m)
  double firing_period = 0.040;             ///< s per transducer
  double specular_limit = 1.22;             ///< rad (70°): steeper incidence returns no echo
  int azimuth_samples = 9;                  ///< rays across the cone, horizontally
  int elevation_samples = 3;                ///< and vertically
  bool IsValid(std::string* error) const;
};

class SonarModel {
 public:
  SonarModel(const Scene& scene, const Noise& noise, std::uint64_t seed, SonarOptions options = {});

  /// The time transducer i last fired at or before `time` (nullopt before its first firing).
  std::optional<double> LastFiring(int transducer, double time) const;
  /// One firing of transducer i at `time` (pose and dynamic state at that time). The noise
  /// comes from a counter-based hash of (seed, transducer, firing time): deterministic.
  std::optional<double> Fire(int transducer, double time, const DynamicState& dynamic) const;
  /// The noise-free nearest echo (for tests and ground truth).
  std::optional<double> TrueRange(int transducer, const DynamicState& dynamic) const;
  /// All 16 readings as they stand at `time`, each fired at its last firing time with
  /// `dynamic_at(t)` giving the scene then.
  template <typename DynamicAt>
  robot::SonarScan ScanAt(double time, DynamicAt&& dynamic_at) const {
    robot::SonarScan scan;
    for (int i = 0; i < robot::kSonarCount; ++i) {
      const std::optional<double> fired = LastFiring(i, time);
      if (!fired) continue;
      scan.stamps[i] = *fired;
      scan.ranges[i] = Fire(i, *fired, dynamic_at(*fired));
    }
    return scan;
  }
  const SonarOptions& options() const { return options_; }

 private:
  const Scene& scene_;
  Noise noise_;
  std::uint64_t seed_;
  SonarOptions options_;
};

}  // namespace omniguide::sim
