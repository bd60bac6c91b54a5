// The as-built (misaligned) two-mirror camera: the exact ray tracer and its oracles. The
// design's closed forms no longer hold, so each test checks the general path
// against something independent of it: the law of reflection itself, a one-dimensional
// meridional ray trace where the camera stays rotationally symmetric, or the design where the
// difference is only a shift of the image.
#include <gtest/gtest.h>

#include <cmath>

#include "omniguide/core/units.h"
#include "omniguide/fit/root.h"
#include "omniguide/optics/two_mirror_camera.h"
#include "testing/test_support.h"

namespace omniguide::optics {
namespace {

using testing::AsBuiltThesisCamera;
using testing::AsBuiltThesisConfig;
using testing::RandomStereoPoints;
using testing::ThesisCamera;

constexpr MirrorId kBoth[] = {MirrorId::kMirror1, MirrorId::kMirror2};

double DistanceToRay(const MirrorRay& ray, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p - ray.origin;
  return (q - q.dot(ray.direction) * ray.direction).norm();
}

// The image angle (rad) between the two mirrors' pixels of one scene point, about a centre.
double RadialMisfit(const Eigen::Vector2d& centre, const Eigen::Vector2d& pixel1,
                    const Eigen::Vector2d& pixel2) {
  const Eigen::Vector2d a = pixel1 - centre, b = pixel2 - centre;
  return std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
}

TEST(AsBuiltCameraTest, ZeroDifferenceIsTheDesign) {
  const TwoMirrorCamera design = ThesisCamera();
  EXPECT_TRUE(design.is_nominal());
  const TwoMirrorCamera built = AsBuiltThesisCamera();
  EXPECT_FALSE(built.is_nominal());
  EXPECT_NEAR(built.focal_length_px(), 1.01 * design.focal_length_px(), 1e-9);
  EXPECT_NEAR((built.principal_point() - design.principal_point() - Eigen::Vector2d(5, 0)).norm(),
              0.0, 1e-12);
  const TwoMirrorCamera nominal = built.Nominal();
  EXPECT_TRUE(nominal.is_nominal());
  EXPECT_EQ(nominal.focal_length_px(), design.focal_length_px());
  EXPECT_EQ(nominal.focus(MirrorId::kMirror2), design.focus(MirrorId::kMirror2));
  // Mirror 2's focus moved 1 mm across the axis, Mirror 1's 2 mm along it.
  EXPECT_NEAR((built.focus(MirrorId::kMirror2) - design.focus(MirrorId::kMirror2)).norm(), 0.001,
              1e-12);
  EXPECT_NEAR(built.focus(MirrorId::kMirror1).z(), 0.002, 1e-12);
  // The tilted axis points toward the configured azimuth.
  const Eigen::Vector3d axis = built.T_cam_mirror(MirrorId::kMirror2).linear().col(2);
  EXPECT_NEAR(std::acos(axis.z()), DegToRad(0.5), 1e-12);
  EXPECT_NEAR(std::atan2(axis.x(), axis.y()), DegToRad(60.0), 1e-9);
}

TEST(AsBuiltCameraTest, ShiftedPrincipalPointShiftsTheImageOnly) {
  // A principal-point offset changes which pixel a lens ray lands on and nothing else, so the
  // general (Fermat) path must give the design's closed form plus the offset.
  TwoMirrorCameraConfig config;
  config.as_built.principal_point_offset = {3.25, -4.5};
  const TwoMirrorCamera shifted = *TwoMirrorCamera::Create(config);
  const TwoMirrorCamera design = ThesisCamera();
  ASSERT_FALSE(shifted.is_nominal());
  double worst = 0.0;
  for (const Eigen::Vector3d& p : RandomStereoPoints(design, 2000)) {
    for (const MirrorId id : kBoth) {
      const std::optional<Eigen::Vector2d> pixel = shifted.ProjectExact(p, id);
      ASSERT_TRUE(pixel);
      const Eigen::Vector2d expected =
          design.ProjectClosedForm(p, id) + config.as_built.principal_point_offset;
      worst = std::max(worst, (*pixel - expected).norm());
    }
  }
  EXPECT_LT(worst, 1e-7) << "px";
}

// An independent exact projection for a camera that stays rotationally symmetric (mirror k
// moved only along the axis): in P's meridional plane, Brent's root on the lens ray's tangent
// where the reflected ray passes through P.
std::optional<Eigen::Vector2d> MeridionalTrace(const TwoMirrorCamera& camera, MirrorId id,
                                               const Eigen::Vector3d& p_ccs) {
  const HyperbolicMirror& m = camera.mirror(id);
  const Eigen::Vector3d shift = camera.focus(id);
  const Eigen::Vector3d p = p_ccs - shift, lens = camera.lens_centre() - shift;
  const double rho = p.head<2>().norm();
  const Eigen::Vector2d e = p.head<2>() / rho;
  const auto residual = [&](double t) {
    const Eigen::Vector3d w = Eigen::Vector3d(t * e.x(), t * e.y(), 1.0).normalized();
    const std::optional<double> s = m.IntersectLine(lens, w, 0.0);
    if (!s) return std::nan("");
    const Eigen::Vector3d hit = lens + *s * w, n = m.OutwardNormal(hit);
    const Eigen::Vector3d r = w - 2.0 * w.dot(n) * n, q = p - hit;
    return r.head<2>().dot(e) * q.z() - r.z() * q.head<2>().dot(e);
  };
  const std::optional<double> t = fit::FindRootBrent(residual, 1e-9, 0.5);
  if (!t) return std::nullopt;
  const Eigen::Vector3d w = Eigen::Vector3d(*t * e.x(), *t * e.y(), 1.0).normalized();
  const Eigen::Vector3d hit = lens + *m.IntersectLine(lens, w, 0.0) * w;
  if (hit.z() > m.rim_z()) return std::nullopt;  // past the rim: not seen
  return camera.principal_point() + camera.focal_length_px() * *t * e;
}

TEST(AsBuiltCameraTest, AxialOffsetMatchesAnIndependentMeridionalTrace) {
  TwoMirrorCameraConfig config;
  config.as_built.mirror1.axial_offset = 0.002;
  config.as_built.mirror2.axial_offset = -0.003;
  config.as_built.focal_length_error = -0.02;
  const TwoMirrorCamera camera = *TwoMirrorCamera::Create(config);
  double worst = 0.0;
  int compared = 0;
  for (const Eigen::Vector3d& p : RandomStereoPoints(ThesisCamera(), 1000)) {
    for (const MirrorId id : kBoth) {
      const std::optional<Eigen::Vector2d> fermat = camera.ProjectExact(p, id);
      const std::optional<Eigen::Vector2d> meridional = MeridionalTrace(camera, id, p);
      if (!meridional) continue;  // past the rim in this camera
      ASSERT_TRUE(fermat);
      worst = std::max(worst, (*fermat - *meridional).norm());
      ++compared;
    }
  }
  EXPECT_GT(compared, 1900);
  EXPECT_LT(worst, 1e-6) << "px";
  // And it is not the design: the 2 mm moves Mirror 1's image by pixels.
  const Eigen::Vector3d p(1.0, 1.0, -0.5);
  EXPECT_GT((*camera.ProjectExact(p, MirrorId::kMirror1) -
             ThesisCamera().ProjectClosedForm(p, MirrorId::kMirror1))
                .norm(),
            1.0);
}

TEST(AsBuiltCameraTest, ProjectionAndBackProjectionInvertEachOther) {
  const TwoMirrorCamera camera = AsBuiltThesisCamera();
  double worst_distance = 0.0, worst_pixel = 0.0;
  int projected = 0;
  for (const Eigen::Vector3d& p : RandomStereoPoints(ThesisCamera(), 2000, 7)) {
    for (const MirrorId id : kBoth) {
      const std::optional<Eigen::Vector2d> pixel = camera.Project(p, id);
      if (!pixel) continue;
      ++projected;
      const std::optional<MirrorRay> ray = camera.BackProject(*pixel, id);
      ASSERT_TRUE(ray) << "pixel " << pixel->transpose();
      worst_distance = std::max(worst_distance, DistanceToRay(*ray, p));
      // Back again from another point of the same ray.
      const Eigen::Vector3d q = ray->origin + 3.0 * ray->direction;
      const std::optional<Eigen::Vector2d> again = camera.ProjectExact(q, id);
      ASSERT_TRUE(again);
      worst_pixel = std::max(worst_pixel, (*again - *pixel).norm());
    }
  }
  EXPECT_GT(projected, 3850);  // the rims moved: points next to one change mirror
  EXPECT_LT(worst_distance, 1e-9) << "m";
  EXPECT_LT(worst_pixel, 1e-7) << "px";
}

TEST(AsBuiltCameraTest, ReflectedRaysNoLongerShareAViewpoint) {
  // Aligned, every back-projected ray of a mirror passes through its focus; tilted and shifted
  // they miss it by up to a fraction of a millimetre (the view is slightly non-central).
  const TwoMirrorCamera camera = AsBuiltThesisCamera();
  double miss = 0.0;
  for (double r = 20.0; r < 280.0; r += 20.0) {
    for (double azimuth = 0.0; azimuth < 2.0 * kPi; azimuth += 0.5) {
      const Eigen::Vector2d pixel =
          camera.principal_point() + r * Eigen::Vector2d(std::sin(azimuth), std::cos(azimuth));
      const std::optional<MirrorRay> ray = camera.BackProject(pixel, MirrorId::kMirror2);
      if (ray) miss = std::max(miss, DistanceToRay(*ray, camera.focus(MirrorId::kMirror2)));
    }
  }
  EXPECT_GT(miss, 1e-5);
  EXPECT_LT(miss, 2e-3);
}

TEST(AsBuiltCameraTest, TiltAndLateralShiftBreakRotationalInvarianceAxialShiftDoesNot) {
  // Purpose 2 of §4.3: aligned mirrors image a scene point on one radial line.
  const auto worst_misfit = [](const TwoMirrorCamera& camera) {
    double worst = 0.0;
    for (const Eigen::Vector3d& p : RandomStereoPoints(ThesisCamera(), 300, 3)) {
      const std::optional<Eigen::Vector2d> q1 = camera.Project(p, MirrorId::kMirror1);
      const std::optional<Eigen::Vector2d> q2 = camera.Project(p, MirrorId::kMirror2);
      if (!q1 || !q2) continue;
      worst = std::max(worst, std::abs(RadialMisfit(camera.principal_point(), *q1, *q2)));
    }
    return worst;
  };
  TwoMirrorCameraConfig axial;
  axial.as_built.mirror1.axial_offset = 0.002;
  EXPECT_LT(worst_misfit(*TwoMirrorCamera::Create(axial)), 1e-9);
  TwoMirrorCameraConfig tilted;
  tilted.as_built.mirror2.tilt = DegToRad(0.5);
  EXPECT_GT(worst_misfit(*TwoMirrorCamera::Create(tilted)), DegToRad(0.5));
  TwoMirrorCameraConfig shifted;
  shifted.as_built.mirror2.lateral_offset = {0.001, 0.0};
  EXPECT_GT(worst_misfit(*TwoMirrorCamera::Create(shifted)), DegToRad(0.5));
}

TEST(AsBuiltCameraTest, TriangulationRecoversThePointFromExactPixels) {
  const TwoMirrorCamera camera = AsBuiltThesisCamera();
  double worst = 0.0;
  int triangulated = 0;
  for (const Eigen::Vector3d& p : RandomStereoPoints(ThesisCamera(), 1000, 11)) {
    const std::optional<Eigen::Vector2d> q1 = camera.Project(p, MirrorId::kMirror1);
    const std::optional<Eigen::Vector2d> q2 = camera.Project(p, MirrorId::kMirror2);
    if (!q1 || !q2) continue;
    const std::optional<StereoPoint> point = camera.Triangulate(*q1, *q2, 0.5);
    ASSERT_TRUE(point);
    worst = std::max(worst, (point->point - p).norm() / p.norm());
    EXPECT_GT(point->sigma, 0.0);
    ++triangulated;
  }
  EXPECT_GT(triangulated, 930);
  EXPECT_LT(worst, 1e-8) << "relative";
  // The design's model on the built camera's pixels is off by centimetres at a few metres.
  const Eigen::Vector3d p(2.0, 1.0, -0.6);
  const TwoMirrorCamera nominal = camera.Nominal();
  const std::optional<StereoPoint> wrong = nominal.Triangulate(
      *camera.Project(p, MirrorId::kMirror1), *camera.Project(p, MirrorId::kMirror2));
  ASSERT_TRUE(wrong);
  EXPECT_GT((wrong->point - p).norm(), 0.02);
}

TEST(AsBuiltCameraTest, CreateRefusesWhatIsNotAMisalignment) {
  const auto refused = [](const TwoMirrorCameraConfig& config, const std::string& key) {
    const Expected<TwoMirrorCamera> camera = TwoMirrorCamera::Create(config);
    if (camera) return ::testing::AssertionFailure() << "accepted";
    if (camera.error().message.find(key) == std::string::npos)
      return ::testing::AssertionFailure() << camera.error().message;
    return ::testing::AssertionSuccess();
  };
  TwoMirrorCameraConfig config = AsBuiltThesisConfig();
  ASSERT_TRUE(TwoMirrorCamera::Create(config));
  config.as_built.mirror2.tilt = DegToRad(6.0);
  EXPECT_TRUE(refused(config, "as_built.mirror2.tilt_deg"));
  config = AsBuiltThesisConfig();
  config.as_built.mirror2.lateral_offset = {0.005, 0.0};
  EXPECT_TRUE(refused(config, "as_built.mirror2.lateral_offset"));
  config = AsBuiltThesisConfig();
  config.as_built.mirror1.axial_offset = std::nan("");
  EXPECT_TRUE(refused(config, "as_built.mirror1"));
  config = AsBuiltThesisConfig();
  config.as_built.focal_length_error = 0.3;
  EXPECT_TRUE(refused(config, "as_built.focal_length_error"));
  config = AsBuiltThesisConfig();
  config.as_built.principal_point_offset = {900.0, 0.0};
  EXPECT_TRUE(refused(config, "as_built.principal_point_offset_px"));
}

}  // namespace
}  // namespace omniguide::optics
