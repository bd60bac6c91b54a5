#include "omniguide/robot/interfaces.h"

#include <cmath>

#include "omniguide/core/units.h"

namespace omniguide::robot {

bool DriveLimits::IsValid(std::string* error) const {
  for (double value : {max_linear, max_angular, acceleration, deceleration, angular_acceleration,
                       emergency_deceleration}) {
    if (!std::isfinite(value) || value <= 0.0) {
      if (error) *error = "drive limits must be positive and finite";
      return false;
    }
  }
  if (emergency_deceleration < deceleration) {
    if (error) *error = "the emergency deceleration must be at least the normal deceleration";
    return false;
  }
  return true;
}

const std::vector<int>& GuideFrontPolling() {
  static const std::vector<int> sequence{3, 4, 2, 5, 3, 4, 1, 6};
  return sequence;
}

const std::array<SonarMount, kSonarCount>& PioneerSonarRing() {
  // docs/reference/pioneer3dx.md, "SonarUnit n x_mm y_mm heading_deg".
  static const std::array<SonarMount, kSonarCount> ring = [] {
    const double table[kSonarCount][3] = {
        {69, 136, 90},     {114, 119, 50},     {148, 78, 30},     {166, 27, 10},
        {166, -27, -10},   {148, -78, -30},    {114, -119, -50},  {69, -136, -90},
        {-157, -136, -90}, {-203, -119, -130}, {-237, -78, -150}, {-255, -27, -170},
        {-255, 27, 170},   {-237, 78, 150},    {-203, 119, 130},  {-157, 136, 90}};
    std::array<SonarMount, kSonarCount> units;
    for (int i = 0; i < kSonarCount; ++i) {
      units[i] = {Eigen::Vector2d(table[i][0], table[i][1]) * 1e-3, DegToRad(table[i][2])};
    }
    return units;
  }();
  return ring;
}

}  // namespace omniguide::robot
