// Mirror profiles for manufacture: the meridian as CSV and the mirror as a watertight STL
// solid (the reflecting surface of revolution closed by a flat back on the rim plane).
#pragma once

#include <string>

#include "omniguide/optics/hyperbolic_mirror.h"

namespace omniguide::optics {

struct ProfileOptions {
  int radial_samples = 200;   ///< points from the vertex to the rim
  int azimuth_samples = 180;  ///< facets around the axis (STL)
  bool IsValid(std::string* error) const;
};

/// "r_m,z_m" rows from the vertex (r = 0, z = 0) to the rim; z is the sag above the vertex
/// toward the focal plane (m).
std::string MirrorProfileCsv(const HyperbolicMirror& mirror, const ProfileOptions& options);

/// Binary STL in millimetres (the usual unit of slicers and CAM) of the solid mirror; each
/// edge is shared by exactly two facets with opposite orientation (watertight), and facet
/// normals point out of the solid.
std::string MirrorStl(const HyperbolicMirror& mirror, const std::string& name,
                      const ProfileOptions& options);

}  // namespace omniguide::optics
