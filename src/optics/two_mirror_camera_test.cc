#include "omniguide/optics/two_mirror_camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "omniguide/core/units.h"
#include "testing/test_support.h"

namespace omniguide::optics {
namespace {

std::string FormatScientific(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3e", value);
  return buffer;
}

using testing::RandomStereoPoints;
using testing::ThesisCamera;

constexpr int kPointCount = 10000;

TEST(TwoMirrorCameraTest, FramesAndImageLayoutMatchDesignMd) {
  const TwoMirrorCamera camera = ThesisCamera();
  EXPECT_NEAR(camera.lens_centre().z(), -2.0 * camera.mirror(MirrorId::kMirror1).c(), 1e-15);
  EXPECT_NEAR(camera.focus(MirrorId::kMirror2).z(), -camera.baseline(), 1e-15);
  EXPECT_NEAR(camera.focus(MirrorId::kMirror2).z() - 2.0 * camera.mirror(MirrorId::kMirror2).c(),
              camera.lens_centre().z(), 1e-15);  // shared outer focus
  EXPECT_NEAR(camera.baseline(), 0.20, 1e-3);
  // r₁ ≈ 580 px, r₂ ≈ 290 px on the 1600×1200 sensor; Mirror 1 shows ≈ −36°…0°.
  EXPECT_NEAR(camera.rim_image_radius_px(MirrorId::kMirror1), 580.0, 1.0);
  EXPECT_NEAR(camera.rim_image_radius_px(MirrorId::kMirror2), 290.0, 1.0);
  const auto [low1, high1] = camera.visible_elevation_range(MirrorId::kMirror1);
  EXPECT_NEAR(RadToDeg(low1), -36.3, 0.2);
  EXPECT_NEAR(high1, 0.0, 1e-12);
  EXPECT_EQ(camera.MirrorAtPixel({799.5 + 100, 599.5}), MirrorId::kMirror2);
  EXPECT_EQ(camera.MirrorAtPixel({799.5 + 400, 599.5}), MirrorId::kMirror1);
  EXPECT_EQ(camera.MirrorAtPixel({799.5 + 590, 599.5}), std::nullopt);
}

TEST(TwoMirrorCameraTest, ClosedFormAgreesWithExactReflection) {
  const TwoMirrorCamera camera = ThesisCamera();
  double worst = 0.0;
  for (const Eigen::Vector3d& p : RandomStereoPoints(camera, kPointCount)) {
    for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
      const std::optional<Eigen::Vector2d> closed = camera.Project(p, id);
      const std::optional<Eigen::Vector2d> exact =
          camera.Project(p, id, ProjectionMethod::kExactReflection);
      ASSERT_TRUE(closed && exact);
      worst = std::max(worst, (*closed - *exact).norm());
    }
  }
  RecordProperty("worst_closed_vs_exact_px", FormatScientific(worst));
  EXPECT_LT(worst, 1e-6) << "worst closed-form vs exact difference (px)";
}

TEST(TwoMirrorCameraTest, PrintedEq33PlacementIsWrong) {
  // ERRATA 1: with the text's placement (mirror focus at −c, lens at +c) the closed form does
  // not match the ray trace; with the corrected one it does (previous test). Here: the printed
  // formula, evaluated literally in the hyperbola's centre frame with focus at (0, 0, −c).
  const TwoMirrorCamera camera = ThesisCamera();
  const HyperbolicMirror& m = camera.mirror(MirrorId::kMirror1);
  const Eigen::Vector3d p(0.4, 0.3, -0.5);  // CCS, seen by Mirror 1
  const Eigen::Vector2d exact = *camera.ProjectExact(p, MirrorId::kMirror1);
  const Eigen::Vector3d centre_frame_text = p + Eigen::Vector3d(0, 0, -m.c());  // focus at −c
  const double X = centre_frame_text.x(), Y = centre_frame_text.y(), Z = centre_frame_text.z();
  const double b = m.b(), c = m.c(), f = camera.focal_length_px();
  const double den =
      (b * b + c * c) * (Z - c) - 2 * b * c * std::sqrt((Z - c) * (Z - c) + X * X + Y * Y);
  const Eigen::Vector2d printed =
      camera.principal_point() + Eigen::Vector2d(X, Y) * f * (b * b - c * c) / den;
  EXPECT_GT((printed - exact).norm(), 10.0);
  // …and the same formula with the focus at +c (ERRATA 1) is the exact image.
  const Eigen::Vector3d centre_frame = p + Eigen::Vector3d(0, 0, m.c());
  const double Xc = centre_frame.x(), Yc = centre_frame.y(), Zc = centre_frame.z();
  const double den_c =
      (b * b + c * c) * (Zc - c) - 2 * b * c * std::sqrt((Zc - c) * (Zc - c) + Xc * Xc + Yc * Yc);
  const Eigen::Vector2d corrected =
      camera.principal_point() + Eigen::Vector2d(Xc, Yc) * f * (b * b - c * c) / den_c;
  EXPECT_LT((corrected - exact).norm(), 1e-6);
}

TEST(TwoMirrorCameraTest, ProjectThenTriangulateRoundTrip) {
  const TwoMirrorCamera camera = ThesisCamera();
  double worst = 0.0;
  for (const Eigen::Vector3d& p : RandomStereoPoints(camera, kPointCount)) {
    const std::optional<StereoPoint> stereo = camera.Triangulate(
        *camera.Project(p, MirrorId::kMirror1), *camera.Project(p, MirrorId::kMirror2));
    ASSERT_TRUE(stereo.has_value());
    worst = std::max(worst, (stereo->point - p).norm() / p.norm());
    EXPECT_NEAR(stereo->range, p.norm(), 1e-9 * p.norm());
  }
  RecordProperty("worst_relative_round_trip", FormatScientific(worst));
  EXPECT_LT(worst, 1e-9) << "worst relative round-trip error";
}

TEST(TwoMirrorCameraTest, LawOfSinesSignIsPinned) {
  // ERRATA 5: O₂ is nearer the lens, so a point appears higher from O₂: α₂ > α₁, and
  // d = h cos α₂ / sin(α₂ − α₁). The thesis's printed order, sin(α₁ − α₂), would give d < 0.
  const TwoMirrorCamera camera = ThesisCamera();
  const Eigen::Vector3d p(0.0, 1.5, -0.6);
  const MirrorRay r1 =
      *camera.BackProject(*camera.Project(p, MirrorId::kMirror1), MirrorId::kMirror1);
  const MirrorRay r2 =
      *camera.BackProject(*camera.Project(p, MirrorId::kMirror2), MirrorId::kMirror2);
  EXPECT_GT(r2.elevation, r1.elevation);
  const double h = camera.baseline();
  EXPECT_NEAR(h * std::cos(r2.elevation) / std::sin(r2.elevation - r1.elevation), p.norm(), 1e-9);
  EXPECT_LT(h * std::sin(kPi / 2 + r2.elevation) / std::sin(r1.elevation - r2.elevation), 0.0);
  EXPECT_NEAR(r1.azimuth, std::atan2(p.x(), p.y()), 1e-12);
  EXPECT_NEAR(r2.azimuth, r1.azimuth, 1e-12);  // rotational invariance
}

TEST(TwoMirrorCameraTest, BackProjectionInvertsProjection) {
  const TwoMirrorCamera camera = ThesisCamera();
  for (const Eigen::Vector3d& p : RandomStereoPoints(camera, 2000, 5)) {
    for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
      const Eigen::Vector2d pixel = *camera.Project(p, id);
      const std::optional<MirrorRay> ray = camera.BackProject(pixel, id);
      ASSERT_TRUE(ray.has_value());
      EXPECT_LT((ray->direction - (p - camera.focus(id)).normalized()).norm(), 1e-10);
      // The closed-form elevation of the image radius agrees with the ray.
      const double t = (pixel - camera.principal_point()).norm() / camera.focal_length_px();
      EXPECT_NEAR(camera.mirror(id).ElevationFromImageTangent(t), ray->elevation, 1e-10);
    }
  }
}

TEST(TwoMirrorCameraTest, EachMirrorIsAUnifiedCameraLikeOpenCvOmnidir) {
  const TwoMirrorCamera camera = ThesisCamera();
  const std::vector<Eigen::Vector3d> points = RandomStereoPoints(camera, kPointCount, 99);
  for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
    const UnifiedModel mei = camera.Unified(id);
    const HyperbolicMirror& m = camera.mirror(id);
    EXPECT_NEAR(mei.xi, 2 * m.b() * m.c() / (m.b() * m.b() + m.c() * m.c()), 1e-15);
    const std::vector<Eigen::Vector2d> image = testing::ProjectWithOmnidir(camera, id, points);
    double worst = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d ours = camera.ProjectClosedForm(points[i], id);
      worst = std::max(worst, (ours - image[i]).norm());
    }
    RecordProperty("worst_vs_omnidir_px_mirror" + std::to_string(static_cast<int>(id)),
                   FormatScientific(worst));
    EXPECT_LT(worst, 1e-6) << "mirror " << static_cast<int>(id);
  }
}

TEST(TwoMirrorCameraTest, VisibilityReasons) {
  const TwoMirrorCamera camera = ThesisCamera();
  // Above Mirror 1's focal plane: behind the mirrors.
  EXPECT_EQ(camera.CheckVisibility({1, 0, 0.2}, MirrorId::kMirror1), Visibility::kAboveFocalPlane);
  // Between O₁ and its mirror.
  EXPECT_EQ(camera.CheckVisibility({0, 0.001, -0.001}, MirrorId::kMirror1),
            Visibility::kInsideMirror);
  // Steeply below O₁: its Mirror 1 reflection is in the central part that Mirror 2 hides.
  EXPECT_EQ(camera.CheckVisibility({0.2, 0, -2.0}, MirrorId::kMirror1),
            Visibility::kHiddenBehindMirror2);
  // Straight down the axis beyond the lens: Mirror 2 sees the camera's own body.
  EXPECT_EQ(camera.CheckVisibility({0.001, 0, -2.0}, MirrorId::kMirror2),
            Visibility::kBlockedByCameraBody);
  // Visible in both: ahead and below the focal planes.
  EXPECT_EQ(camera.CheckVisibility({0, 2, -0.8}, MirrorId::kMirror1), Visibility::kVisible);
  EXPECT_EQ(camera.CheckVisibility({0, 2, -0.8}, MirrorId::kMirror2), Visibility::kVisible);
  EXPECT_FALSE(camera.Project({1, 0, 0.2}, MirrorId::kMirror1).has_value());
}

TEST(TwoMirrorCameraTest, HiddenDiscCoversEveryRayThatWouldCrossMirror2) {
  // A scene ray into Mirror 1 that would pass through Mirror 2's body is steep, so its
  // reflection lies near Mirror 1's vertex and images inside Mirror 2's disc: the hidden-disc
  // test alone decides it (which is why CheckVisibility needs no separate body test).
  const TwoMirrorCamera camera = ThesisCamera();
  const HyperbolicMirror& m1 = camera.mirror(MirrorId::kMirror1);
  const Eigen::Vector3d o2 = camera.focus(MirrorId::kMirror2);
  int crossing = 0;
  for (double elevation = -1.5707; elevation < 0.0; elevation += 0.0005) {
    const Eigen::Vector3d s(0.0, std::cos(elevation), std::sin(elevation));
    const Eigen::Vector3d m = *m1.PointOnFocusRay(s);
    const Eigen::Vector3d p = 5.0 * s;  // far along the incoming line
    if (!camera.mirror(MirrorId::kMirror2).SegmentHitsBody(p - o2, m - o2)) continue;
    ++crossing;
    EXPECT_EQ(camera.CheckVisibility(p, MirrorId::kMirror1), Visibility::kHiddenBehindMirror2);
  }
  EXPECT_GT(crossing, 10);
}

TEST(TwoMirrorCameraTest, FirstOrderUncertaintyMatchesMonteCarlo) {
  const TwoMirrorCamera camera = ThesisCamera();
  const Eigen::Vector3d p(0.3, 1.8, -0.7);
  const Eigen::Vector2d q1 = *camera.Project(p, MirrorId::kMirror1);
  const Eigen::Vector2d q2 = *camera.Project(p, MirrorId::kMirror2);
  const double sigma = 0.5;
  const StereoPoint predicted = *camera.Triangulate(q1, q2, sigma);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, sigma);
  Eigen::Matrix3d empirical = Eigen::Matrix3d::Zero();
  const int trials = 20000;
  for (int i = 0; i < trials; ++i) {
    // One draw per statement, in the order the test was tuned in (testing::Draw2).
    const Eigen::Vector2d e2 = testing::Draw2(noise, rng);
    const Eigen::Vector2d e1 = testing::Draw2(noise, rng);
    const std::optional<StereoPoint> s = camera.Triangulate(q1 + e1, q2 + e2);
    ASSERT_TRUE(s.has_value());
    const Eigen::Vector3d e = s->point - p;
    empirical += e * e.transpose() / trials;
  }
  // Small noise: linearisation holds to within Monte-Carlo and second-order effects (≈10 %).
  EXPECT_NEAR(std::sqrt(empirical.trace()), predicted.sigma, 0.1 * predicted.sigma);
  EXPECT_GT(predicted.range_sigma, 0.0);
  EXPECT_LE(predicted.range_sigma, predicted.sigma * (1 + 1e-12));
  // Farther points are measured worse (range error grows ~ d²).
  const Eigen::Vector3d far = p * 2.0;
  const StereoPoint far_stereo = *camera.Triangulate(
      *camera.Project(far, MirrorId::kMirror1), *camera.Project(far, MirrorId::kMirror2), sigma);
  EXPECT_GT(far_stereo.range_sigma, 3.0 * predicted.range_sigma);
}

TEST(TwoMirrorCameraTest, TriangulationRefusesImpossiblePairs) {
  const TwoMirrorCamera camera = ThesisCamera();
  const Eigen::Vector3d p(0.0, 2.0, -0.8);
  const Eigen::Vector2d q1 = *camera.Project(p, MirrorId::kMirror1);
  const Eigen::Vector2d q2 = *camera.Project(p, MirrorId::kMirror2);
  EXPECT_FALSE(camera.Triangulate(q2, q1).has_value());  // swapped: each is outside its mirror
  EXPECT_FALSE(camera.Triangulate({2000, 2000}, q2).has_value());
  EXPECT_FALSE(camera.Triangulate(q1, {std::nan(""), 0.0}).has_value());
  // Mirror 2 pixel moved inward along the radial line: no positive disparity.
  const Eigen::Vector2d pp = camera.principal_point();
  const Eigen::Vector2d inward = pp + 0.2 * (q2 - pp);
  EXPECT_FALSE(camera.Triangulate(q1, inward).has_value());
}

TEST(TwoMirrorCameraTest, CreateRejectsInconsistentCameras) {
  TwoMirrorCameraConfig config;
  config.principal_point = {1700, 600};
  EXPECT_FALSE(TwoMirrorCamera::Create(config).has_value());
  config = {};
  config.mirror2 = config.mirror1;  // not nearer the lens
  EXPECT_FALSE(TwoMirrorCamera::Create(config).has_value());
  config = {};
  config.mirror2 = {0.05, 0.03, std::nullopt};  // a wide rim angle: images outside Mirror 1
  const Expected<TwoMirrorCamera> outside = TwoMirrorCamera::Create(config);
  ASSERT_FALSE(outside.has_value());
  EXPECT_NE(outside.error().message.find("outside mirror1"), std::string::npos)
      << outside.error().message;
  config = {};
  config.focal_length_px = -1;
  EXPECT_FALSE(TwoMirrorCamera::Create(config).has_value());
}

}  // namespace
}  // namespace omniguide::optics
