#include "omniguide/robot/interfaces.h"

#include <cmath>

#include "omniguide/core/units.h"

namespace omniguide::robot {

bool DriveLimits::IsValid(std::string* error) const {
  for (double value : {max_linear, max_angular, acceleration, deceleration, angular_acceleration}) {
    if (!std::isfinite(value) || value <= 0.0) {
      if (error) *error = "drive limits must be positive and finite";
      return false;
    }
  }
  return true;
}

const std::array<SonarMount, kSonarCount>& PioneerSonarRing() {
  // reference/pioneer3dx.md, "SonarUnit n x_mm y_mm heading_deg".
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
