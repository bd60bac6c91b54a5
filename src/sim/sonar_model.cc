#include "omniguide/sim/sonar_model.h"

#include <cmath>
#include <limits>

#include "omniguide/core/hash.h"
#include "omniguide/core/units.h"

namespace omniguide::sim {

bool SonarOptions::IsValid(std::string* error) const {
  if (!(beam_width > 0.0 && beam_width < kPi / 2) || !(min_range > 0.0 && max_range > min_range) ||
      !(firing_period > 0.0) || azimuth_samples < 1 || elevation_samples < 1 ||
      !(specular_limit > 0.0 && specular_limit <= kPi / 2)) {
    if (error) *error = "invalid sonar options";
    return false;
  }
  for (const auto& [sequence, first] :
       {std::pair{&front_polling, 0}, std::pair{&rear_polling, 8}}) {
    if (sequence->empty() || sequence->size() > 32) {
      if (error) *error = "a sonar polling sequence has 1 to 32 slots";
      return false;
    }
    for (const int transducer : *sequence) {
      if (transducer < first || transducer >= first + 8) {
        if (error) {
          *error = "sonar polling: transducer " + std::to_string(transducer) +
                   " is not in the array of " + std::to_string(first) + "-" +
                   std::to_string(first + 7);
        }
        return false;
      }
    }
  }
  return true;
}

SonarModel::SonarModel(const Scene& scene, const Noise& noise, std::uint64_t seed,
                       SonarOptions options)
    : scene_(scene), noise_(noise), seed_(seed), options_(options) {}

std::optional<double> SonarModel::LastFiring(int transducer, double time) const {
  // Each array (0–7, 8–15) fires its polling sequence in order, one slot every firing_period.
  const std::vector<int>& sequence =
      transducer < 8 ? options_.front_polling : options_.rear_polling;
  const double cycle = static_cast<double>(sequence.size()) * options_.firing_period;
  std::optional<double> last;
  for (std::size_t slot = 0; slot < sequence.size(); ++slot) {
    if (sequence[slot] != transducer) continue;
    const double offset = static_cast<double>(slot) * options_.firing_period;
    if (time < offset) continue;
    const double fired = std::floor((time - offset) / cycle + 1e-9) * cycle + offset;
    if (!last || fired > *last) last = fired;
  }
  return last;
}

std::optional<double> SonarModel::TrueRange(int transducer, const DynamicState& dynamic) const {
  const robot::SonarMount& unit = robot::PioneerSonarRing()[transducer];
  const Pose2& T = dynamic.T_world_base;
  const Eigen::Vector2d origin_xy = T * unit.position_base;
  const Eigen::Vector3f origin(origin_xy.x(), origin_xy.y(), options_.height);
  const double heading = T.yaw + unit.heading;
  const double half = 0.5 * options_.beam_width;
  double best = std::numeric_limits<double>::infinity();
  for (int a = 0; a < options_.azimuth_samples; ++a) {
    const double da = options_.azimuth_samples == 1
                          ? 0.0
                          : -half + 2.0 * half * a / (options_.azimuth_samples - 1);
    for (int e = 0; e < options_.elevation_samples; ++e) {
      const double de = options_.elevation_samples == 1
                            ? 0.0
                            : -half + 2.0 * half * e / (options_.elevation_samples - 1);
      if (da * da + de * de > half * half * 1.0001) continue;  // inside the circular cone
      const Eigen::Vector3f direction(static_cast<float>(std::cos(de) * std::cos(heading + da)),
                                      static_cast<float>(std::cos(de) * std::sin(heading + da)),
                                      static_cast<float>(std::sin(de)));
      const std::optional<Hit> hit = scene_.Intersect(origin, direction, dynamic, 1e-3f,
                                                      static_cast<float>(options_.max_range));
      if (!hit) continue;
      const double incidence = std::acos(std::min(1.0f, std::abs(hit->normal.dot(direction))));
      if (incidence > options_.specular_limit) continue;  // specular miss
      best = std::min(best, static_cast<double>(hit->t));
    }
  }
  if (!std::isfinite(best) || best < options_.min_range) return std::nullopt;
  return best;
}

std::optional<double> SonarModel::Fire(int transducer, double time,
                                       const DynamicState& dynamic) const {
  const std::optional<double> range = TrueRange(transducer, dynamic);
  const std::uint64_t key =
      HashMix(seed_ ^ HashMix(static_cast<std::uint64_t>(transducer) + 0x51A2ull) ^
              HashMix(static_cast<std::uint64_t>(std::llround(time * 1e6))));
  if (HashToUnit(HashMix(key + 1)) < noise_.sonar_dropout) return std::nullopt;
  if (!range) return std::nullopt;
  // Box–Muller from two hashed uniforms.
  const double u1 = std::max(1e-300, HashToUnit(HashMix(key + 2))),
               u2 = HashToUnit(HashMix(key + 3));
  const double gaussian = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  const double sigma = noise_.sonar_sigma + noise_.sonar_relative_sigma * *range;
  const double noisy = *range + sigma * gaussian;
  if (noisy < options_.min_range || noisy > options_.max_range) return std::nullopt;
  return noisy;
}

}  // namespace omniguide::sim
