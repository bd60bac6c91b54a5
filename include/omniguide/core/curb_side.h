// The side of the sidewalk the curb (and the road beyond it) is on: one type for the world, the
// map, perception and navigation, and one sign convention.
#pragma once

#include <optional>
#include <string_view>

namespace omniguide {

/// Seen in the direction of travel.
enum class CurbSide { kRight, kLeft };

/// +1 with the curb on the right, −1 on the left. In the base frame (y left) the curb lies
/// toward −SideSign·y and the sidewalk toward +SideSign·y.
constexpr double SideSign(CurbSide side) { return side == CurbSide::kRight ? 1.0 : -1.0; }

/// "right" / "left", as world.yaml and map.json write it.
constexpr const char* ToString(CurbSide side) {
  return side == CurbSide::kRight ? "right" : "left";
}
/// The side named "right" or "left"; none for anything else.
constexpr std::optional<CurbSide> CurbSideFromString(std::string_view text) {
  if (text == "right") return CurbSide::kRight;
  if (text == "left") return CurbSide::kLeft;
  return std::nullopt;
}

}  // namespace omniguide
