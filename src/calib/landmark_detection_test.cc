// Landmark centres found in rendered frames of the calibration rig, and the
// calibrations run on them instead of on projected pixels.
#include "omniguide/calib/landmark_detection.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "omniguide/calib/two_mirror_fit.h"
#include "omniguide/sim/calibration_scene.h"
#include "testing/test_support.h"

namespace omniguide::calib {
namespace {

using optics::MirrorId;

sim::World Scenery() {
  return *sim::LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
}

TEST(LandmarkDetectionTest, RenderedRingRigIsFoundWhereTheCameraImagesIt) {
  for (const bool built : {false, true}) {
    const optics::TwoMirrorCamera camera =
        built ? testing::AsBuiltThesisCamera() : testing::ThesisCamera();
    const std::vector<Eigen::Vector3d> rig = RingRigLandmarks();
    const Expected<cv::Mat> image = sim::RenderCalibrationScene(camera, Scenery(), rig);
    ASSERT_TRUE(image) << image.error().message;
    if (std::getenv("OMNIGUIDE_DUMP"))
      cv::imwrite(built ? "/tmp/g/rig_built.png" : "/tmp/g/rig_design.png", *image);
    const Expected<LandmarkImageResult> found =
        DetectLandmarksInImage(*image, camera.Nominal(), rig);
    ASSERT_TRUE(found) << found.error().message;
    const std::vector<LandmarkDetection> exact = DetectLandmarksExactly(camera, rig, 0.0, 1);
    double sum = 0.0, worst = 0.0;
    int compared = 0, wrong = 0;
    for (std::size_t i = 0; i < rig.size(); ++i) {
      for (int m = 0; m < 2; ++m) {
        if (!found->detections[i].pixel[m]) continue;
        if (!exact[i].pixel[m]) {
          ++wrong;
          continue;
        }
        const double e = (*found->detections[i].pixel[m] - *exact[i].pixel[m]).norm();
        if (e > 3.0) ++wrong;  // matched to another landmark's blob
        sum += e * e;
        worst = std::max(worst, e);
        ++compared;
      }
    }
    const double rms = std::sqrt(sum / std::max(1, compared));
    std::printf(
        "%s: %d blobs, matched %d / %d, rms %.3f px, worst %.3f px, wrong %d, shift2 %.1f %.1f\n",
        built ? "as built" : "design", found->blobs, found->matched[0], found->matched[1], rms,
        worst, wrong, found->shift_px[1].x(), found->shift_px[1].y());
    RecordProperty(built ? "as_built" : "design",
                   "rms " + std::to_string(rms) + " px, worst " + std::to_string(worst));
    // A landmark the design sees but the built camera hides behind a rim can take a
    // neighbour's blob; the model fit drops those as outliers.
    EXPECT_LE(wrong, 4);
    // Nearly every landmark a mirror shows (a few sit on the curb's shadow line or a rim).
    int visible[2] = {0, 0};
    for (const LandmarkDetection& d : exact) {
      for (int m = 0; m < 2; ++m) visible[m] += d.pixel[m].has_value();
    }
    EXPECT_GE(found->matched[0], 0.95 * visible[0]) << visible[0];
    EXPECT_GE(found->matched[1], 0.95 * visible[1]) << visible[1];
    if (wrong == 0) {
      EXPECT_LT(rms, 0.3);
    }
  }
}

TEST(LandmarkDetectionTest, TheModelFittedToRenderedDetectionsRecoversTheAsBuiltCamera) {
  const optics::TwoMirrorCamera camera = testing::AsBuiltThesisCamera();
  const std::vector<Eigen::Vector3d> rig = RingRigLandmarks();
  const Expected<cv::Mat> image = sim::RenderCalibrationScene(camera, Scenery(), rig);
  ASSERT_TRUE(image);
  const Expected<LandmarkImageResult> found = DetectLandmarksInImage(*image, camera.Nominal(), rig);
  ASSERT_TRUE(found);
  const Expected<TwoMirrorFit> fit = FitTwoMirrorModel(found->detections, camera.Nominal());
  ASSERT_TRUE(fit) << fit.error().message;
  const auto truth = ToParameterVector(camera.config());
  int within = 0;
  for (int k = 0; k < kTwoMirrorParameterCount; ++k) {
    within += std::abs(fit->parameters(k) - truth(k)) <= 2.0 * fit->sigma(k);
    std::printf("  %-20s %.6g truth %.6g sigma %.3g\n", TwoMirrorParameters()[k].name,
                fit->parameters(k), truth(k), fit->sigma(k));
  }
  std::printf("rendered ring: rms %.3f / %.3f px, %d of 13 within 2 sigma\n", fit->rms_px[0],
              fit->rms_px[1], within);
  const optics::TwoMirrorCamera fitted = *optics::TwoMirrorCamera::Create(fit->config);
  const LocationErrors model =
      EvaluateLocator(camera, ThesisTable44Landmarks(), TriangulationLocator(fitted), 0.5, 10, 100);
  const LocationErrors floor =
      EvaluateLocator(camera, ThesisTable44Landmarks(), TriangulationLocator(camera), 0.5, 10, 100);
  std::printf("held-out Table 4.4 at 0.5 px: model %.2f cm, floor %.2f cm\n", 100 * model.mean,
              100 * floor.mean);
  EXPECT_LE(model.mean, 1.2 * floor.mean);
}

TEST(LandmarkDetectionTest, RefusesFramesWithoutMarkersOrOfAnotherSize) {
  const optics::TwoMirrorCamera camera = testing::ThesisCamera();
  const cv::Mat grey(camera.config().height, camera.config().width, CV_8UC3,
                     cv::Scalar(90, 90, 90));
  const Expected<LandmarkImageResult> none =
      DetectLandmarksInImage(grey, camera, RingRigLandmarks());
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no landmark markers"), std::string::npos);
  const cv::Mat small(100, 100, CV_8UC3, cv::Scalar(0, 0, 0));
  const Expected<LandmarkImageResult> wrong =
      DetectLandmarksInImage(small, camera, RingRigLandmarks());
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("1600x1200"), std::string::npos);
}

}  // namespace
}  // namespace omniguide::calib
