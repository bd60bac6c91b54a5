// The Pioneer 3-DX sonar ring (docs/reference/pioneer3dx.md): 16 transducers in two arrays of 8,
// each array firing one transducer at a time for 40 ms. A reading is the nearest surface in
// the transducer's cone, with range noise, random drop-outs and specular misses (a surface hit
// at more than `specular_limit` from its normal returns no echo: smooth ground and grazing
// walls stay silent).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "omniguide/core/units.h"
#include "omniguide/robot/interfaces.h"
#include "omniguide/sim/scene.h"

namespace omniguide::sim {

// The transducer geometry is robot::PioneerSonarRing() (the mission code needs it too).

struct SonarOptions {
  /// Full cone angle (rad). 20°: the −6 dB width is 15° (docs/reference/pioneer3dx.md; simulators
  /// use 15°–30°), but a strong echo comes from beyond it, and with 15° hard-edged cones the
  /// two forward transducers (±10°) leave a 5° gap straight ahead in which a leg at 1.2 m is
  /// invisible: a gap no real ring has.
  double beam_width = DegToRad(20.0);
  double min_range = 0.1, max_range = 5.0;  ///< m
  double height = 0.21;                     ///< above the ground (m)
  double firing_period = 0.040;             ///< s per transducer
  /// The order each array fires in, one slot of firing_period each (transducers may repeat
  /// or be left out): the factory order, or robot::GuideFrontPolling() for the guide phase.
  std::vector<int> front_polling{0, 1, 2, 3, 4, 5, 6, 7};
  std::vector<int> rear_polling{8, 9, 10, 11, 12, 13, 14, 15};
  double specular_limit = 1.22;  ///< rad (70°): steeper incidence returns no echo
  int azimuth_samples = 9;       ///< rays across the cone, horizontally
  int elevation_samples = 3;     ///< and vertically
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
