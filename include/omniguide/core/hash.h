// Counter-based hashing for deterministic noise: the same key always gives the same bits, so
// simulated sensor noise does not depend on call order or thread count.
#pragma once

#include <cstdint>

namespace omniguide {

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a well-mixed 64-bit function of x.
constexpr std::uint64_t HashMix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A uniform double in [0, 1) from the top 53 bits of a hash.
constexpr double HashToUnit(std::uint64_t h) {
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace omniguide
