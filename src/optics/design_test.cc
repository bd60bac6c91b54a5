#include "omniguide/optics/design.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omniguide/core/units.h"

namespace omniguide::optics {
namespace {

TEST(DesignTest, ReproducesTable31) {
  const DesignSummary d = *DesignTwoMirrorCamera(DesignOptions{});  // thesis inputs
  // Mirror 2: a = 2.41, b = 4.38 cm (±0.01), c = 5.00 cm, d₂ = 10 cm, tan θ₂ = 0.1326.
  EXPECT_NEAR(d.mirror2.a * 100, 2.41, 0.01);
  EXPECT_NEAR(d.mirror2.b * 100, 4.38, 0.01);
  EXPECT_NEAR(d.mirror2.c * 100, 5.00, 0.005);
  EXPECT_NEAR(d.mirror2.focus_distance * 100, 10.0, 0.01);
  EXPECT_NEAR(std::tan(d.mirror2.rim_half_angle), 0.1326, 1e-4);
  // Mirror 1: c₁ = 15.00 cm, (a, b) ≈ (9.58, 11.54) cm, within 1.5 % of the printed row read
  // transposed (ERRATA 4: printed a = 11.46, b = 9.68).
  EXPECT_NEAR(d.mirror1.c * 100, 15.00, 0.005);
  EXPECT_NEAR(d.mirror1.a * 100, 9.58, 0.01);
  EXPECT_NEAR(d.mirror1.b * 100, 11.54, 0.01);
  EXPECT_NEAR(d.mirror1.a * 100, 9.68, 0.015 * 9.68);
  EXPECT_NEAR(d.mirror1.b * 100, 11.46, 0.015 * 11.46);
  // The printed pair, untransposed, is not a design for this camera (b₁ = 9.68 cm would not
  // image the rim at twice Mirror 2's radius).
  const double printed_a = 0.1146, printed_b = 0.0968;
  const double printed_rim_tangent =
      printed_a * printed_a / (2 * printed_b * std::hypot(printed_a, printed_b));
  EXPECT_GT(std::abs(printed_rim_tangent / std::tan(d.mirror2.rim_half_angle) - 2.0), 0.5);
  // The baseline is d₁ − d₂.
  EXPECT_NEAR(d.mirror1.focus_distance - d.mirror2.focus_distance, 0.20, 1e-12);
  // Mirror 1's rim images at r₁ and Mirror 2's at r₁/2.
  EXPECT_NEAR(d.mirror1.rim_image_radius, 0.0015916, 1e-12);
  EXPECT_NEAR(d.mirror2.rim_image_radius, 0.5 * 0.0015916, 1e-12);
}

TEST(DesignTest, RimsLieOnTheFocalPlanes) {
  // ERRATA 2 and 3: with the minus root, x = a²/b and tan θ = a²/(2bc).
  for (double ratio : {0.3, 0.5, 0.7}) {
    DesignOptions options;
    options.radius_ratio = ratio;
    const DesignSummary d = *DesignTwoMirrorCamera(options);
    for (const MirrorDesign& m : {d.mirror1, d.mirror2}) {
      EXPECT_LT(m.b, m.c);
      EXPECT_NEAR(m.rim_radius, m.a * m.a / m.b, 1e-12);
      EXPECT_NEAR(std::tan(m.rim_half_angle), m.a * m.a / (2 * m.b * m.c), 1e-12);
      // The plus root of Eq. 3.16 gives b > c: not a hyperbola (a² = c² − b² < 0).
      const double s = std::sin(m.rim_half_angle), co = std::cos(m.rim_half_angle);
      EXPECT_GT(m.c * (1 + s) / co, m.c);
    }
  }
}

TEST(DesignTest, StereoBandIsMirror1sVisibleRing) {
  const DesignSummary d = *DesignTwoMirrorCamera(DesignOptions{});
  EXPECT_NEAR(RadToDeg(d.stereo_elevation_min), -36.3, 0.2);
  EXPECT_DOUBLE_EQ(d.stereo_elevation_max, 0.0);
  EXPECT_DOUBLE_EQ(RadToDeg(d.mirror2.elevation_min), -90.0);
}

TEST(DesignTest, ScaleInvariantInFocalLength) {
  // Only r/f matters: the shipped 8.75 mm lens with its rim at 580 px × 4 µm gives the same
  // mirrors as the thesis's 6 mm lens.
  DesignOptions options;
  options.focal_length = 0.00875;
  options.rim_image_radius = 0.0015916 / 0.006 * 0.00875;
  const DesignSummary scaled = *DesignTwoMirrorCamera(options);
  const DesignSummary thesis = *DesignTwoMirrorCamera(DesignOptions{});
  EXPECT_NEAR(scaled.mirror1.a, thesis.mirror1.a, 1e-12);
  EXPECT_NEAR(scaled.mirror2.b, thesis.mirror2.b, 1e-12);
  const TwoMirrorCameraConfig config = *CameraConfigFromDesign(scaled, 4e-6, 1600, 1200);
  EXPECT_NEAR(config.focal_length_px, 2187.5, 1e-9);
  const TwoMirrorCamera camera = *TwoMirrorCamera::Create(config);
  EXPECT_NEAR(camera.rim_image_radius_px(MirrorId::kMirror1), 0.0015916 / 0.006 * 2187.5, 1e-6);
}

TEST(DesignTest, RejectsBadInputs) {
  DesignOptions options;
  options.radius_ratio = 1.2;
  EXPECT_EQ(DesignTwoMirrorCamera(options).error().code, ErrorCode::kInvalidInput);
  options = {};
  options.focal_length = -1;
  EXPECT_FALSE(DesignTwoMirrorCamera(options).has_value());
  options = {};
  options.baseline = std::nan("");
  EXPECT_FALSE(DesignTwoMirrorCamera(options).has_value());
  options = {};
  options.baseline = 0.01;  // the mirrors would intersect
  const Expected<DesignSummary> overlap = DesignTwoMirrorCamera(options);
  ASSERT_FALSE(overlap.has_value());
  EXPECT_NE(overlap.error().message.find("intersect"), std::string::npos)
      << overlap.error().message;
}

}  // namespace
}  // namespace omniguide::optics
