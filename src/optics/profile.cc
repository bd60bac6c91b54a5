#include "omniguide/optics/profile.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "omniguide/core/units.h"

namespace omniguide::optics {
bool ProfileOptions::IsValid(std::string* error) const {
  if (radial_samples < 2 || radial_samples > 100000 || azimuth_samples < 8 ||
      azimuth_samples > 100000) {
    if (error) *error = "profile needs 2+ radial and 8+ azimuth samples";
    return false;
  }
  return true;
}

std::string MirrorProfileCsv(const HyperbolicMirror& mirror, const ProfileOptions& options) {
  std::string csv = "r_m,z_m\n";
  for (int i = 0; i < options.radial_samples; ++i) {
    const double r = mirror.rim_radius() * i / (options.radial_samples - 1);
    char line[96];
    std::snprintf(line, sizeof(line), "%.9f,%.9f\n", r, mirror.SurfaceZ(r) - mirror.vertex_z());
    csv += line;
  }
  return csv;
}

std::string MirrorStl(const HyperbolicMirror& mirror, const std::string& name,
                      const ProfileOptions& options) {
  // In mm, vertex at the origin, +z toward the rim plane. The solid is the region between the
  // surface z = sag(r) and the back plane z = sag(rim).
  const int nr = options.radial_samples, na = options.azimuth_samples;
  const double back_z = (mirror.SurfaceZ(mirror.rim_radius()) - mirror.vertex_z()) * 1e3;
  const auto surface_point = [&](int ring, int k) -> Eigen::Vector3f {
    const double r = mirror.rim_radius() * ring / (nr - 1);
    const double phi = 2.0 * kPi * k / na;
    return (Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi),
                            mirror.SurfaceZ(r) - mirror.vertex_z()) *
            1e3)
        .cast<float>();
  };
  // Binary STL: 80-byte header, facet count, then per facet the normal, three vertices
  // (little-endian float32) and a zero attribute word.
  std::string stl(80, ' ');
  const std::string header = "omniguide mirror " + name + " (mm)";
  stl.replace(0, std::min<std::size_t>(header.size(), 80), header.substr(0, 80));
  const std::uint32_t facets = static_cast<std::uint32_t>(na) * (2 * (nr - 2) + 2);
  stl.append(reinterpret_cast<const char*>(&facets), 4);
  const auto put = [&](const Eigen::Vector3f& v) {
    stl.append(reinterpret_cast<const char*>(v.data()), 3 * sizeof(float));
  };
  const auto facet = [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                         const Eigen::Vector3f& c) {
    put((b - a).cross(c - a).normalized());
    put(a);
    put(b);
    put(c);
    stl.append(2, '\0');
  };
  const Eigen::Vector3f vertex(0.0f, 0.0f, 0.0f),
      back_centre(0.0f, 0.0f, static_cast<float>(back_z));
  for (int k = 0; k < na; ++k) {
    const int k1 = (k + 1) % na;
    // The reflecting surface faces −z (toward the lens): outward normals point down.
    facet(vertex, surface_point(1, k1), surface_point(1, k));
    for (int ring = 1; ring + 1 < nr; ++ring) {
      facet(surface_point(ring, k), surface_point(ring, k1), surface_point(ring + 1, k1));
      facet(surface_point(ring, k), surface_point(ring + 1, k1), surface_point(ring + 1, k));
    }
    // The flat back on the rim plane, facing +z; the rim ring is shared with the surface.
    facet(back_centre, surface_point(nr - 1, k), surface_point(nr - 1, k1));
  }
  return stl;
}

}  // namespace omniguide::optics
