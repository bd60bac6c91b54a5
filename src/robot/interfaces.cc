#include "omniguide/robot/interfaces.h"

#include <cmath>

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

}  // namespace omniguide::robot
