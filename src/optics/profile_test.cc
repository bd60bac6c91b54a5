#include "omniguide/optics/profile.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>
#include <tuple>

#include "omniguide/core/units.h"

namespace omniguide::optics {
namespace {

struct Triangle {
  Eigen::Vector3f normal, v[3];
};

std::vector<Triangle> ParseBinaryStl(const std::string& data) {
  std::uint32_t count = 0;
  std::memcpy(&count, data.data() + 80, 4);
  EXPECT_EQ(data.size(), 84u + 50u * count);
  std::vector<Triangle> triangles(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const char* p = data.data() + 84 + 50 * i;
    std::memcpy(triangles[i].normal.data(), p, 12);
    for (int k = 0; k < 3; ++k) std::memcpy(triangles[i].v[k].data(), p + 12 + 12 * k, 12);
  }
  return triangles;
}

TEST(ProfileTest, StlIsAWatertightOutwardSolidOfTheRightVolume) {
  const HyperbolicMirror mirror = *HyperbolicMirror::Create(0.0241, 0.0438);
  ProfileOptions options;
  options.radial_samples = 60;
  options.azimuth_samples = 90;
  const std::vector<Triangle> mesh = ParseBinaryStl(MirrorStl(mirror, "m2", options));
  ASSERT_FALSE(mesh.empty());
  // Every directed edge appears once and its reverse once: closed and consistently oriented.
  using Key = std::tuple<float, float, float>;
  std::map<std::pair<Key, Key>, int> directed;
  double volume = 0.0;  // divergence theorem: Σ (a · (b × c)) / 6
  for (const Triangle& t : mesh) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& a = t.v[k];
      const Eigen::Vector3f& b = t.v[(k + 1) % 3];
      ++directed[{Key(a.x(), a.y(), a.z()), Key(b.x(), b.y(), b.z())}];
    }
    volume += t.v[0].cast<double>().dot(t.v[1].cast<double>().cross(t.v[2].cast<double>())) / 6.0;
    // The stored normal agrees with the winding.
    const Eigen::Vector3f n = (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]).normalized();
    EXPECT_GT(n.dot(t.normal), 0.99f);
  }
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1);
    EXPECT_EQ(directed.count({edge.second, edge.first}), 1u);
  }
  // The solid between the sag and the back plane: ∫ 2πr (back − sag(r)) dr, in mm³.
  const double back = mirror.SurfaceZ(mirror.rim_radius()) - mirror.vertex_z();
  double expected = 0.0;
  const int steps = 20000;
  for (int i = 0; i < steps; ++i) {
    const double r = mirror.rim_radius() * (i + 0.5) / steps;
    expected += 2 * kPi * r * (back - (mirror.SurfaceZ(r) - mirror.vertex_z())) *
                mirror.rim_radius() / steps;
  }
  EXPECT_GT(volume, 0.0);  // outward normals
  EXPECT_NEAR(volume, expected * 1e9, 0.01 * expected * 1e9);
}

TEST(ProfileTest, CsvRunsFromTheVertexToTheRim) {
  const HyperbolicMirror mirror = *HyperbolicMirror::Create(0.0958, 0.1154);
  ProfileOptions options;
  options.radial_samples = 11;
  std::istringstream csv(MirrorProfileCsv(mirror, options));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "r_m,z_m");
  std::vector<std::pair<double, double>> rows;
  while (std::getline(csv, line)) {
    double r = 0, z = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf", &r, &z), 2);
    rows.emplace_back(r, z);
  }
  ASSERT_EQ(rows.size(), 11u);
  EXPECT_DOUBLE_EQ(rows.front().first, 0.0);
  EXPECT_DOUBLE_EQ(rows.front().second, 0.0);
  EXPECT_NEAR(rows.back().first, mirror.rim_radius(), 1e-9);
  EXPECT_NEAR(rows.back().second, mirror.rim_z() - mirror.vertex_z(), 1e-9);
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_GT(rows[i].second, rows[i - 1].second);
}

}  // namespace
}  // namespace omniguide::optics
