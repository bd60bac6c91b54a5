// floor(x) as an int in the per-pixel hot paths (texture lookups, bilinear samples).
#pragma once

namespace omniguide {

/// floor(x) as an int, for |x| < 2^31 (pixel, texel and joint coordinates): a truncation and a
/// correction. std::floor takes a dozen instructions on x86-64 without SSE4.1 (the build's
/// baseline), several times per rendered or sampled pixel; this takes four. NaN or |x| ≥ 2^31
/// is outside the domain (as for the conversion of std::floor's result to int).
template <class Real>
constexpr int FloorToInt(Real x) {
  const int truncated = static_cast<int>(x);
  return truncated - (x < static_cast<Real>(truncated) ? 1 : 0);
}

}  // namespace omniguide
