#include "omniguide/optics/hyperbolic_mirror.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "omniguide/core/units.h"

namespace omniguide::optics {
namespace {

HyperbolicMirror Mirror1() { return *HyperbolicMirror::Create(0.0958, 0.1154); }

TEST(HyperbolicMirrorTest, FocusAndRimFollowTheDesignCondition) {
  const HyperbolicMirror m = Mirror1();
  EXPECT_NEAR(m.c(), std::hypot(0.0958, 0.1154), 1e-15);  // Eq. 3.2
  EXPECT_NEAR(m.focus_distance(), 2.0 * m.c(), 1e-15);
  // ERRATA 2: the default rim is the semi-latus rectum a²/b and lies on the focal plane.
  EXPECT_NEAR(m.rim_radius(), 0.0958 * 0.0958 / 0.1154, 1e-15);
  EXPECT_DOUBLE_EQ(m.rim_z(), 0.0);
  EXPECT_NEAR(m.SurfaceZ(m.rim_radius()), 0.0, 1e-15);
  EXPECT_NEAR(m.rim_elevation(), 0.0, 1e-15);
  // tan θ = x/d = a²/(2bc) with d = 2c.
  EXPECT_NEAR(m.rim_image_tangent(), m.a() * m.a() / (2.0 * m.b() * m.c()), 1e-15);
  EXPECT_NEAR(m.vertex_z(), m.b() - m.c(), 1e-15);
}

TEST(HyperbolicMirrorTest, RejectsInvalidShapes) {
  EXPECT_FALSE(HyperbolicMirror::Create(0.0, 0.1).has_value());
  EXPECT_FALSE(HyperbolicMirror::Create(0.1, -0.1).has_value());
  EXPECT_FALSE(HyperbolicMirror::Create(std::nan(""), 0.1).has_value());
  // A rim past the focal plane is refused; a smaller one is a truncated mirror.
  EXPECT_FALSE(HyperbolicMirror::Create(0.0958, 0.1154, 0.09).has_value());
  const Expected<HyperbolicMirror> truncated = HyperbolicMirror::Create(0.0958, 0.1154, 0.05);
  ASSERT_TRUE(truncated.has_value());
  EXPECT_LT(truncated->rim_elevation(), 0.0);
  EXPECT_LT(truncated->rim_z(), 0.0);
}

TEST(HyperbolicMirrorTest, ElevationAndImageTangentAreInverse) {
  const HyperbolicMirror m = Mirror1();
  for (double degrees = -89.0; degrees <= 0.0; degrees += 0.5) {
    const double alpha = DegToRad(degrees);
    const double t = m.ImageTangentFromElevation(alpha);
    EXPECT_GT(t, 0.0);
    EXPECT_NEAR(m.ElevationFromImageTangent(t), alpha, 1e-12) << degrees;
  }
  EXPECT_NEAR(m.ElevationFromImageTangent(0.0), -kPi / 2.0, 1e-12);
  EXPECT_NEAR(m.ElevationFromImageTangent(m.rim_image_tangent()), 0.0, 1e-12);
  // Monotonic: a larger image radius sees higher.
  EXPECT_LT(m.ElevationFromImageTangent(0.1), m.ElevationFromImageTangent(0.2));
}

TEST(HyperbolicMirrorTest, FocalRaysAndLensRaysMeetOnTheSurface) {
  const HyperbolicMirror m = Mirror1();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> elevation(-1.55, 0.0), azimuth(-kPi, kPi);
  for (int i = 0; i < 500; ++i) {
    const double a = elevation(rng), t = azimuth(rng);
    const Eigen::Vector3d s(std::cos(a) * std::sin(t), std::cos(a) * std::cos(t), std::sin(a));
    const std::optional<Eigen::Vector3d> hit = m.PointOnFocusRay(s);
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(hit->z(), m.SurfaceZ(hit->head<2>().norm()), 1e-13);
    // The lens ray through the same point comes back to it (the other focal radius).
    const Eigen::Vector3d lens(0, 0, -m.focus_distance());
    const std::optional<Eigen::Vector3d> again = m.PointOnLensRay((*hit - lens).normalized());
    ASSERT_TRUE(again.has_value());
    EXPECT_LT((*again - *hit).norm(), 1e-13);
    // And the general line intersection agrees.
    const std::optional<double> s_line = m.IntersectLine(lens, (*hit - lens).normalized(), 0.0);
    ASSERT_TRUE(s_line.has_value());
    EXPECT_NEAR(*s_line, (*hit - lens).norm(), 1e-12);
  }
}

TEST(HyperbolicMirrorTest, ReflectionAtTheSurfaceSendsFocalRaysToTheLens) {
  // The optical property behind Fig. 3.3, checked with the law of reflection and the normal.
  const HyperbolicMirror m = Mirror1();
  const Eigen::Vector3d lens(0, 0, -m.focus_distance());
  for (double rho = 0.001; rho < m.rim_radius(); rho += 0.005) {
    const Eigen::Vector3d point(rho * 0.6, rho * 0.8, m.SurfaceZ(rho));
    const Eigen::Vector3d n = m.OutwardNormal(point);
    // n is perpendicular to the surface's meridional tangent.
    const double h = 1e-5;  // central difference: truncation error ~h²
    const Eigen::Vector3d tangent =
        Eigen::Vector3d((rho + h) * 0.6, (rho + h) * 0.8, m.SurfaceZ(rho + h)) -
        Eigen::Vector3d((rho - h) * 0.6, (rho - h) * 0.8, m.SurfaceZ(rho - h));
    EXPECT_NEAR(n.dot(tangent.normalized()), 0.0, 1e-8);
    EXPECT_LT(n.z(), 0.0);                                 // faces the lens
    const Eigen::Vector3d incoming = -point.normalized();  // travelling toward the focus
    const Eigen::Vector3d reflected = incoming - 2.0 * incoming.dot(n) * n;
    EXPECT_LT((reflected - (lens - point).normalized()).norm(), 1e-12);
  }
}

TEST(HyperbolicMirrorTest, BodyOcclusionOfSegments) {
  const HyperbolicMirror m = *HyperbolicMirror::Create(0.0241, 0.0438);
  // Through the middle of the mirror's body, along the axis.
  EXPECT_TRUE(m.SegmentHitsBody({0, 0, -1}, {0, 0, 1}));
  // Beside it, and past the rim.
  EXPECT_FALSE(m.SegmentHitsBody({0.02, 0, -1}, {0.02, 0, 1}));
  // A horizontal segment through the rim plane's disc, and one just below the vertex.
  EXPECT_TRUE(m.SegmentHitsBody({-1, 0, -0.001}, {1, 0, -0.001}));
  EXPECT_FALSE(m.SegmentHitsBody({-1, 0, m.vertex_z() - 1e-4}, {1, 0, m.vertex_z() - 1e-4}));
  // A segment that stops short of the body.
  EXPECT_FALSE(m.SegmentHitsBody({0, 0, -1}, {0, 0, m.vertex_z() - 0.01}));
}

}  // namespace
}  // namespace omniguide::optics
