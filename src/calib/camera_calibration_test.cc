// Camera calibration from landmarks: the rig, the pano-mapping (Alg. 4.2 as
// corrected) and the physical two-mirror model, on the design and on the as-built camera.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "omniguide/calib/landmark_rig.h"
#include "omniguide/calib/pano_mapping.h"
#include "omniguide/calib/two_mirror_fit.h"
#include "omniguide/core/units.h"
#include "testing/test_support.h"

namespace omniguide::calib {
namespace {

using optics::MirrorId;
using testing::AsBuiltThesisCamera;
using testing::ThesisCamera;

constexpr double kSigmaPx = 0.5;  // the landmark noise the acceptance assumes
constexpr int kTrials = 20;       // independent detections per error figure

std::string Cm(double metres) { return std::to_string(100.0 * metres) + " cm"; }

TEST(LandmarkRigTest, Table44IsTheErrata9GridAndBothMirrorsSeeIt) {
  const std::vector<Eigen::Vector3d> grid = ThesisTable44Landmarks();
  ASSERT_EQ(grid.size(), 26u);
  EXPECT_EQ(grid.front(), Eigen::Vector3d(-1.2, -0.8, -0.57));
  EXPECT_EQ(grid[14], Eigen::Vector3d(-1.0, -1.2, -0.57));  // row 15, the thesis's outlier
  const std::vector<LandmarkDetection> seen = DetectLandmarksExactly(ThesisCamera(), grid, 0.0, 1);
  for (const LandmarkDetection& d : seen) {
    EXPECT_TRUE(d.pixel[0] && d.pixel[1]) << d.position.transpose();
  }
}

TEST(LandmarkRigTest, DetectionsAreDeterministicWithTheConfiguredNoise) {
  const optics::TwoMirrorCamera camera = ThesisCamera();
  const std::vector<Eigen::Vector3d> ring = RingRigLandmarks();
  EXPECT_EQ(ring.size(), 48u * 4u);
  const std::vector<LandmarkDetection> a = DetectLandmarksExactly(camera, ring, kSigmaPx, 7);
  const std::vector<LandmarkDetection> b = DetectLandmarksExactly(camera, ring, kSigmaPx, 7);
  const std::vector<LandmarkDetection> exact = DetectLandmarksExactly(camera, ring, 0.0, 7);
  double sum_squares = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    for (int m = 0; m < 2; ++m) {
      ASSERT_EQ(a[i].pixel[m].has_value(), exact[i].pixel[m].has_value());
      if (!a[i].pixel[m]) continue;
      EXPECT_EQ(*a[i].pixel[m], *b[i].pixel[m]);
      sum_squares += (*a[i].pixel[m] - *exact[i].pixel[m]).squaredNorm();
      count += 2;
    }
  }
  ASSERT_GT(count, 500);
  EXPECT_NEAR(std::sqrt(sum_squares / count), kSigmaPx, 0.04);  // ≈ 3σ of the estimate
  RingRigOptions bad;
  bad.radii = {-1.0};
  EXPECT_FALSE(bad.IsValid(nullptr));
  EXPECT_TRUE(RingRigLandmarks(bad).empty());
}

TEST(PanoMappingTest, NoiseFreeDesignGivesTheCentreAndTheTrueElevations) {
  const optics::TwoMirrorCamera camera = ThesisCamera();
  const Expected<PanoMapping> mapping =
      FitPanoMapping(DetectLandmarksExactly(camera, RingRigLandmarks(), 0.0, 1), camera);
  ASSERT_TRUE(mapping) << mapping.error().message;
  for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
    const MirrorPanoMapping& m = mapping->mirror[MirrorIndex(id)];
    EXPECT_LT((m.centre - camera.principal_point()).norm(), 0.02) << m.centre.transpose();
    EXPECT_LT(m.rms_radial_px, 0.05);
    // The table against Eq. 3.3 inverted in closed form, over the calibrated radii.
    double worst = 0.0;
    for (double r = m.radius_min; r <= m.radius_max; r += 1.0) {
      const double truth =
          camera.mirror(id).ElevationFromImageTangent(r / camera.focal_length_px());
      worst = std::max(worst, std::abs(*m.ElevationAtRadius(r) - truth));
    }
    EXPECT_LT(worst, DegToRad(0.02)) << "mirror " << static_cast<int>(id);
    EXPECT_FALSE(m.ElevationAtRadius(m.radius_max + 1.0));
  }
  // Exact detections of the Table 4.4 grid locate to well under the noise floor.
  const LocationErrors errors = EvaluateLocator(
      camera, ThesisTable44Landmarks(),
      [&](const Eigen::Vector2d& q1, const Eigen::Vector2d& q2) { return mapping->Locate(q1, q2); },
      0.0, 1, 3);
  EXPECT_EQ(errors.located, 26);
  EXPECT_LT(errors.max, 0.005);
}

TEST(PanoMappingTest, TableInversionEqualsTheThesisNearestRadiusRule) {
  // ERRATA 10: Alg. 4.2 Step 4 gives a pixel the α_i whose sampled radius r_i = f_r(α_i) is
  // nearest its own; inverting f_r once per radius gives the same table, to the sampling.
  const optics::TwoMirrorCamera camera = ThesisCamera();
  const Expected<PanoMapping> mapping =
      FitPanoMapping(DetectLandmarksExactly(camera, RingRigLandmarks(), kSigmaPx, 2), camera);
  ASSERT_TRUE(mapping);
  const MirrorPanoMapping& m = mapping->mirror[0];
  constexpr int kSamples = 20000;  // N of Eq. 4.12
  const double step = (m.elevation_max - m.elevation_min) / kSamples;
  double worst = 0.0;
  for (double r = m.radius_min + 0.5; r < m.radius_max; r += 3.7) {
    double best = 0.0, best_distance = 1e9;
    for (int i = 0; i < kSamples; ++i) {
      const double alpha = m.elevation_min + i * step;
      if (const double d = std::abs(m.f_r(alpha) - r); d < best_distance) {
        best_distance = d;
        best = alpha;
      }
    }
    worst = std::max(worst, std::abs(*m.ElevationAtRadius(r) - best));
  }
  EXPECT_LT(worst, 1.5 * step);
}

TEST(PanoMappingTest, Table44GridWithHalfAPixelOfNoiseIsNearTheNoiseFloor) {
  // Issue 12's first acceptance case: the design camera, Table 4.4's grid, σ = 0.5 px;
  // calibrated on one detection of the grid, evaluated on fresh detections of it.
  const optics::TwoMirrorCamera camera = ThesisCamera();
  const std::vector<Eigen::Vector3d> grid = ThesisTable44Landmarks();
  const LocationErrors floor =
      EvaluateLocator(camera, grid, TriangulationLocator(camera), kSigmaPx, kTrials, 100);
  const Expected<PanoMapping> mapping =
      FitPanoMapping(DetectLandmarksExactly(camera, grid, kSigmaPx, 5000), camera);
  ASSERT_TRUE(mapping) << mapping.error().message;
  const LocationErrors pano = EvaluateLocator(
      camera, grid,
      [&](const Eigen::Vector2d& q1, const Eigen::Vector2d& q2) { return mapping->Locate(q1, q2); },
      kSigmaPx, kTrials, 100);
  RecordProperty("noise_floor", Cm(floor.mean));
  RecordProperty("pano_mapping", Cm(pano.mean));
  EXPECT_NEAR(floor.mean, 0.0198, 0.002) << "the issue's noise floor";
  EXPECT_EQ(pano.located, 26);
  EXPECT_LE(pano.mean, 0.024) << Cm(pano.mean);
  EXPECT_GE(pano.mean, floor.mean * 0.95);
}

TEST(PanoMappingTest, RefusesTooFewLandmarksNamingTheMirror) {
  const optics::TwoMirrorCamera camera = ThesisCamera();
  std::vector<LandmarkDetection> few =
      DetectLandmarksExactly(camera, ThesisTable44Landmarks(), kSigmaPx, 1);
  few.resize(6);
  const Expected<PanoMapping> mapping = FitPanoMapping(few, camera);
  ASSERT_FALSE(mapping);
  EXPECT_EQ(mapping.error().code, ErrorCode::kInvalidInput);
  EXPECT_NE(mapping.error().message.find("mirror1: 6 landmarks seen"), std::string::npos)
      << mapping.error().message;
  std::vector<LandmarkDetection> none = DetectLandmarksExactly(camera, RingRigLandmarks(), 0.5, 1);
  for (LandmarkDetection& d : none) d.pixel[1].reset();
  const Expected<PanoMapping> blind = FitPanoMapping(none, camera);
  ASSERT_FALSE(blind);
  EXPECT_NE(blind.error().message.find("mirror2: 0 landmarks"), std::string::npos);
}

TEST(TwoMirrorFitTest, ParameterVectorRoundTrips) {
  const optics::TwoMirrorCameraConfig built = testing::AsBuiltThesisConfig();
  const optics::TwoMirrorCameraConfig back =
      FromParameterVector(optics::TwoMirrorCameraConfig{}, ToParameterVector(built));
  EXPECT_NEAR(back.as_built.focal_length_error, 0.01, 1e-15);
  EXPECT_NEAR(back.as_built.mirror2.tilt, built.as_built.mirror2.tilt, 1e-15);
  EXPECT_NEAR(back.as_built.mirror2.tilt_azimuth, built.as_built.mirror2.tilt_azimuth, 1e-12);
  EXPECT_EQ(back.as_built.mirror1.axial_offset, 0.002);
}

TEST(TwoMirrorFitTest, RecoversTheAsBuiltCameraWithinTwoSigmaAtTheNoiseFloor) {
  // Issue 12's second acceptance case: calibrated on the ring rig, evaluated on the held-out
  // Table 4.4 grid.
  const optics::TwoMirrorCamera camera = AsBuiltThesisCamera();
  const Expected<TwoMirrorFit> fit = FitTwoMirrorModel(
      DetectLandmarksExactly(camera, RingRigLandmarks(), kSigmaPx, 5000), camera.Nominal());
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_TRUE(fit->converged);
  EXPECT_EQ(fit->scope, FitScope::kFull);  // a misaligned camera all round: every parameter
  const auto truth = ToParameterVector(camera.config());
  for (int k = 0; k < kTwoMirrorParameterCount; ++k) {
    EXPECT_LE(std::abs(fit->parameters(k) - truth(k)), 2.0 * fit->sigma(k))
        << TwoMirrorParameters()[k].name << " " << fit->parameters(k) << " vs " << truth(k) << " σ "
        << fit->sigma(k);
  }
  // The detections' noise per axis comes back as the residual (√2 σ per detection).
  for (int m = 0; m < 2; ++m) EXPECT_NEAR(fit->rms_px[m], std::sqrt(2.0) * kSigmaPx, 0.06);
  const optics::TwoMirrorCamera fitted = *optics::TwoMirrorCamera::Create(fit->config);
  const std::vector<Eigen::Vector3d> grid = ThesisTable44Landmarks();
  const LocationErrors floor =
      EvaluateLocator(camera, grid, TriangulationLocator(camera), kSigmaPx, kTrials, 100);
  const LocationErrors model =
      EvaluateLocator(camera, grid, TriangulationLocator(fitted), kSigmaPx, kTrials, 100);
  const optics::TwoMirrorCamera nominal = camera.Nominal();
  const LocationErrors uncalibrated =
      EvaluateLocator(camera, grid, TriangulationLocator(nominal), kSigmaPx, kTrials, 100);
  RecordProperty("noise_floor", Cm(floor.mean));
  RecordProperty("model", Cm(model.mean));
  RecordProperty("uncalibrated", Cm(uncalibrated.mean));
  EXPECT_LE(model.mean, 1.2 * floor.mean) << Cm(model.mean) << " vs " << Cm(floor.mean);
  EXPECT_GT(uncalibrated.mean, 10.0 * floor.mean);
}

TEST(TwoMirrorFitTest, DesignCameraOnTheTable44Grid) {
  const optics::TwoMirrorCamera camera = ThesisCamera();
  const std::vector<Eigen::Vector3d> grid = ThesisTable44Landmarks();
  const Expected<TwoMirrorFit> fit =
      FitTwoMirrorModel(DetectLandmarksExactly(camera, grid, kSigmaPx, 5000), camera);
  ASSERT_TRUE(fit) << fit.error().message;
  const optics::TwoMirrorCamera fitted = *optics::TwoMirrorCamera::Create(fit->config);
  const LocationErrors model =
      EvaluateLocator(camera, grid, TriangulationLocator(fitted), kSigmaPx, kTrials, 100);
  RecordProperty("model", Cm(model.mean));
  EXPECT_LE(model.mean, 0.022) << Cm(model.mean);
}

TEST(TwoMirrorFitTest, AOneSidedGridOfANearDesignCameraFitsFewerParameters) {
  // The CLI's default case (Table 4.4, σ = 0.5 px, calibration seed 1, the first
  // acceptance case): all 13 parameters fit the 52 detections' noise and locate the grid at
  // 2.27 cm against a 1.88 cm floor; the BIC keeps the intrinsics and the axial offsets, 1.93.
  const optics::TwoMirrorCamera camera = ThesisCamera();
  const std::vector<Eigen::Vector3d> grid = ThesisTable44Landmarks();
  const std::vector<LandmarkDetection> seen = DetectLandmarksExactly(camera, grid, kSigmaPx, 1);
  TwoMirrorFitOptions all_13;
  all_13.select_scope = false;
  const Expected<TwoMirrorFit> full = FitTwoMirrorModel(seen, camera, all_13);
  const Expected<TwoMirrorFit> selected = FitTwoMirrorModel(seen, camera);
  ASSERT_TRUE(full && selected);
  EXPECT_EQ(full->scope, FitScope::kFull);
  EXPECT_NE(selected->scope, FitScope::kFull);
  EXPECT_LT(full->chi2, selected->chi2);  // the freedom fits the noise …
  const auto located = [&](const TwoMirrorFit& f) {
    return EvaluateLocator(camera, grid,
                           TriangulationLocator(*optics::TwoMirrorCamera::Create(f.config)),
                           kSigmaPx, kTrials, 1 + 1000003)
        .mean;
  };
  const double floor =
      EvaluateLocator(camera, grid, TriangulationLocator(camera), kSigmaPx, kTrials, 1 + 1000003)
          .mean;
  std::printf("Table 4.4, seed 1: all 13 %s, %s %s, floor %s\n", Cm(located(*full)).c_str(),
              FitScopeName(selected->scope), Cm(located(*selected)).c_str(), Cm(floor).c_str());
  EXPECT_GT(located(*full), 0.022);  // … and costs the 3-D accuracy
  EXPECT_LE(located(*selected), 0.022);
  EXPECT_LE(located(*selected), 1.1 * floor);
  // Held parameters stay at the design, their σ still reported.
  if (selected->scope == FitScope::kIntrinsicsAndAxial) {
    EXPECT_EQ(selected->parameters(3), 0.0);  // Mirror 1 lateral x
    EXPECT_GT(selected->sigma(3), 0.0);
  }
}

TEST(TwoMirrorFitTest, RefusesTooFewLandmarks) {
  const optics::TwoMirrorCamera camera = ThesisCamera();
  std::vector<LandmarkDetection> few =
      DetectLandmarksExactly(camera, ThesisTable44Landmarks(), kSigmaPx, 1);
  for (std::size_t i = 5; i < few.size(); ++i) few[i].pixel[1].reset();
  const Expected<TwoMirrorFit> fit = FitTwoMirrorModel(few, camera);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().code, ErrorCode::kInvalidInput);
  EXPECT_NE(fit.error().message.find("mirror2: 5 landmarks seen"), std::string::npos)
      << fit.error().message;
}

TEST(TwoMirrorFitTest, OutliersAreDroppedOnlyWhileTheMirrorKeepsItsMinimum) {
  // The ring on the design, three of Mirror 2's detections 60 px off: all three are outliers,
  // but with a minimum of all but two only two may go.
  const optics::TwoMirrorCamera camera = ThesisCamera();
  std::vector<LandmarkDetection> seen =
      DetectLandmarksExactly(camera, RingRigLandmarks(), kSigmaPx, 3);
  int mirror2 = 0;
  for (const LandmarkDetection& d : seen) mirror2 += d.pixel[1].has_value();
  int moved = 0;
  for (LandmarkDetection& d : seen) {
    if (d.pixel[1] && moved < 3) {
      *d.pixel[1] += Eigen::Vector2d(60.0, 0.0);
      ++moved;
    }
  }
  TwoMirrorFitOptions options;
  options.min_landmarks_per_mirror = mirror2 - 2;
  const Expected<TwoMirrorFit> fit = FitTwoMirrorModel(seen, camera, options);
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_EQ(fit->rejected[1], 2);
  EXPECT_EQ(fit->points[1], options.min_landmarks_per_mirror);
  // With the usual minimum all three go.
  const Expected<TwoMirrorFit> usual = FitTwoMirrorModel(seen, camera);
  ASSERT_TRUE(usual) << usual.error().message;
  EXPECT_EQ(usual->rejected[1], 3);
}

}  // namespace
}  // namespace omniguide::calib
