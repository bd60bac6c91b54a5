#include "omniguide/vision/exposure.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "testing/test_support.h"

namespace omniguide::vision {
namespace {

// An 800×600 camera: the controller must not assume one image size.
optics::TwoMirrorCamera SmallCamera() {
  optics::TwoMirrorCameraConfig config =
      optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"))->config();
  config.width = 800;
  config.height = 600;
  config.focal_length_px *= 0.5;
  config.principal_point = {399.5, 299.5};
  return *optics::TwoMirrorCamera::Create(config);
}

// Where perception looks: Mirror 1 pixels whose rays meet the ground 0.7–2.5 m to the right.
cv::Mat GroundMask(const optics::TwoMirrorCamera& camera) {
  cv::Mat mask(camera.config().height, camera.config().width, CV_8UC1, cv::Scalar(0));
  const Pose3 T_base_cam = camera.T_base_cam();
  for (int v = 0; v < mask.rows; ++v) {
    for (int u = 0; u < mask.cols; ++u) {
      const std::optional<optics::MirrorRay> ray =
          camera.BackProject({u, v}, optics::MirrorId::kMirror1);
      if (!ray) continue;
      const Eigen::Vector3d o = T_base_cam * ray->reflection_point,
                            d = T_base_cam.linear() * ray->direction;
      if (d.z() >= 0.0) continue;
      const Eigen::Vector3d g = o - o.z() / d.z() * d;
      if (g.y() < -0.7 && g.y() > -2.5 && std::abs(g.x()) < 1.5) mask.at<uchar>(v, u) = 255;
    }
  }
  return mask;
}

struct Rig {
  optics::TwoMirrorCamera camera = SmallCamera();
  cv::Mat mask = GroundMask(camera);
  sim::World world = *sim::LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));

  double Measure(double light, double exposure) const {
    sim::World lit = world;
    lit.lighting.ambient *= light;
    lit.lighting.sun_intensity *= light;
    lit.follower.enabled = false;
    std::unique_ptr<sim::Simulator> simulator = *sim::Simulator::Create(lit, camera);
    sim::RenderOptions options;
    options.exposure = exposure;
    return *MeanIntensity(simulator->RenderAt({2.0, 0.0, 0.0}, 0.0, options), mask);
  }
};

TEST(ExposureTest, Algorithm51FindsTheBaseIntensityAndFitsFexp) {
  const Rig rig;
  ASSERT_GT(cv::countNonZero(rig.mask), 1000);
  const double base = 120.0;
  const ExposureController controller = *ExposureController::Calibrate(
      [&](double e) -> Expected<double> { return rig.Measure(1.0, e); }, base, ExposureOptions{});
  const ExposureCalibration& c = controller.calibration();
  EXPECT_GE(c.samples.size(), 5u);
  EXPECT_NEAR(rig.Measure(1.0, c.exposure), base, 0.02 * base);
  EXPECT_GT(c.slope, 0.0);
  // The fitted line predicts the exposure of the base intensity.
  EXPECT_NEAR(c.slope * base + c.intercept, c.exposure, 0.05 * c.exposure);
}

TEST(ExposureTest, RecoversTheBaseIntensityWithinThreeCyclesAfterALightChange) {
  const Rig rig;
  const double base = 120.0;
  const ExposureController controller = *ExposureController::Calibrate(
      [&](double e) -> Expected<double> { return rig.Measure(1.0, e); }, base, ExposureOptions{});
  for (const double light : {0.4, 1.8}) {
    double exposure = controller.calibration().exposure;
    double intensity = rig.Measure(light, exposure);
    int cycles = 0;
    while (std::abs(intensity - base) > 0.05 * base && cycles < 3) {
      exposure = controller.Update(exposure, intensity);
      intensity = rig.Measure(light, exposure);
      ++cycles;
    }
    EXPECT_LE(std::abs(intensity - base), 0.05 * base) << "light x" << light;
    RecordProperty("cycles_at_light_" + std::to_string(static_cast<int>(light * 10)), cycles);
  }
}

TEST(ExposureTest, RefusesBadInput) {
  EXPECT_FALSE(MeanIntensity(cv::Mat()).has_value());
  const cv::Mat image(10, 10, CV_8UC3, cv::Scalar(10, 20, 30));
  EXPECT_NEAR(*MeanIntensity(image), 20.0, 1e-9);
  EXPECT_FALSE(MeanIntensity(image, cv::Mat(10, 10, CV_8UC1, cv::Scalar(0))).has_value());
  EXPECT_FALSE(MeanIntensity(image, cv::Mat(5, 5, CV_8UC1, cv::Scalar(1))).has_value());
  ExposureOptions bad;
  bad.exposure_min = 2.0;
  bad.exposure_max = 1.0;
  EXPECT_FALSE(
      ExposureController::Calibrate([](double) -> Expected<double> { return 1.0; }, 100.0, bad)
          .has_value());
  // A camera whose image does not brighten with exposure cannot be calibrated.
  EXPECT_FALSE(ExposureController::Calibrate([](double) -> Expected<double> { return 100.0; },
                                             120.0, ExposureOptions{})
                   .has_value());
}

}  // namespace
}  // namespace omniguide::vision
