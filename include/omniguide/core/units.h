// Unit conversions. Inside the library everything is SI (m, rad, s); files and flags say their
// unit and convert at the edge with these helpers.
#pragma once

#include <numbers>

namespace omniguide {

constexpr double kPi = std::numbers::pi;

constexpr double DegToRad(double degrees) { return degrees * kPi / 180.0; }
constexpr double RadToDeg(double radians) { return radians * 180.0 / kPi; }

constexpr double kMetresPerCentimetre = 0.01;
constexpr double kMetresPerMillimetre = 0.001;

}  // namespace omniguide
