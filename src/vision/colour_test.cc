#include "omniguide/vision/colour.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omniguide/core/units.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "testing/test_support.h"

namespace omniguide::vision {
namespace {

TEST(ColourTest, HsiOfPrimariesAndGrey) {
  EXPECT_NEAR(ToHsi({0, 0, 255}).hue, 0.0, 1e-9);  // red (BGR order)
  EXPECT_NEAR(ToHsi({0, 255, 0}).hue, DegToRad(120.0), 1e-9);
  EXPECT_NEAR(ToHsi({255, 0, 0}).hue, DegToRad(240.0), 1e-9);
  EXPECT_NEAR(ToHsi({0, 0, 255}).saturation, 1.0, 1e-12);
  const Hsi grey = ToHsi({90, 90, 90});
  EXPECT_DOUBLE_EQ(grey.saturation, 0.0);
  EXPECT_NEAR(grey.intensity, 90.0 / 255.0, 1e-12);
  EXPECT_NEAR(ToHsi({40, 0, 255}).hue, DegToRad(360.0) - ToHsi({0, 40, 255}).hue,
              1e-9);  // mirror pair
}

TEST(ColourTest, HueBandWrapsThroughZero) {
  HueSaturationBand red{DegToRad(340.0), DegToRad(20.0), 0.3, 1.0};
  ASSERT_TRUE(red.IsValid(nullptr));
  EXPECT_TRUE(red.Contains({DegToRad(350.0), 0.6, 0.5}));
  EXPECT_TRUE(red.Contains({DegToRad(10.0), 0.6, 0.5}));
  EXPECT_FALSE(red.Contains({DegToRad(40.0), 0.6, 0.5}));
  EXPECT_FALSE(red.Contains({DegToRad(0.0), 0.1, 0.5}));  // too grey
  HueSaturationBand bad{DegToRad(400.0), 0.0, 0.0, 1.0};
  EXPECT_FALSE(bad.IsValid(nullptr));
}

TEST(ColourTest, CurbBandLearntFromSamplesWrapsThroughZero) {
  // Red curb pixels from 350° to 10°: the learnt band must wrap (min > max) and contain them,
  // not the opposite half of the circle.
  std::vector<Hsi> samples;
  for (int k = -10; k <= 10; ++k) {
    samples.push_back({std::fmod(DegToRad(360.0 + k), 2.0 * kPi), 0.5 + 0.01 * k, 0.4});
  }
  const Expected<HueSaturationBand> band =
      HueSaturationBand::FromSamples(samples, DegToRad(5.0), 0.05);
  ASSERT_TRUE(band) << band.error().message;
  EXPECT_GT(band->hue_min, band->hue_max);  // wraps
  EXPECT_TRUE(band->Contains({DegToRad(355.0), 0.5, 0.4}));
  EXPECT_TRUE(band->Contains({DegToRad(12.0), 0.5, 0.4}));
  EXPECT_FALSE(band->Contains({DegToRad(180.0), 0.5, 0.4}));
  EXPECT_FALSE(band->Contains({DegToRad(30.0), 0.5, 0.4}));
  EXPECT_FALSE(band->Contains({DegToRad(0.0), 0.2, 0.4}));  // greyer than any sample
  // Grey samples have no hue to learn; too few samples are refused.
  EXPECT_FALSE(
      HueSaturationBand::FromSamples(std::vector<Hsi>(10, Hsi{0.0, 0.01, 0.5}), 0.1, 0.05));
  EXPECT_FALSE(HueSaturationBand::FromSamples({samples[0], samples[1]}, 0.1, 0.05));
}

TEST(ColourTest, MahalanobisModelHandlesHueWrapAround) {
  // A reddish class straddling 0°: samples at 355° and 5° must give a mean near 0°, and a
  // pixel at 0° is close while one at 180° is far.
  std::vector<Hsi> samples;
  for (int i = 0; i < 50; ++i) {
    samples.push_back({DegToRad(i % 2 ? 355.0 - i % 5 : 5.0 + i % 5), 0.4 + 0.002 * (i % 7), 0.5});
  }
  const SidewalkColourModel model = *SidewalkColourModel::Train(samples, 3.0);
  EXPECT_NEAR(std::abs(HueDifference(model.mean_hue(), 0.0)), 0.0, DegToRad(1.0));
  EXPECT_TRUE(model.IsSidewalk({DegToRad(0.0), 0.405, 0.5}));
  EXPECT_FALSE(model.IsSidewalk({DegToRad(180.0), 0.405, 0.5}));
  EXPECT_FALSE(SidewalkColourModel::Train({samples[0], samples[1]}, 3.0).has_value());
  EXPECT_FALSE(SidewalkColourModel::Train(samples, -1.0).has_value());
}

TEST(ColourTest, Method2SeparatesTheSimulatedCurbFromTheSidewalk) {
  const optics::TwoMirrorCamera camera =
      *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  sim::World world = *sim::LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
  world.follower.enabled = false;
  std::unique_ptr<sim::Simulator> simulator = *sim::Simulator::Create(world, camera);
  const Pose2 pose{3.0, 0.0, 0.0};
  const cv::Mat image = simulator->RenderAt(pose, 0.0, {});
  const Pose3 T_cam_world = (ToPose3(pose) * camera.T_base_cam()).inverse();
  // Pixels of known ground points in Mirror 1: sidewalk 0.3–1.2 m left of the robot's line
  // ... and the curb top 1.0–1.15 m to the right, 0.5–3 m ahead (seen in stereo).
  const auto pixels_of = [&](double lateral_min, double lateral_max, double z) {
    std::vector<cv::Vec3b> colours;
    for (double x = 0.8; x <= 3.0; x += 0.1) {
      for (double y = lateral_min; y <= lateral_max; y += 0.03) {
        const std::optional<Eigen::Vector2d> q = camera.Project(
            T_cam_world * Eigen::Vector3d(pose.x + x, y, z), optics::MirrorId::kMirror1);
        if (q)
          colours.push_back(image.at<cv::Vec3b>(static_cast<int>(std::lround(q->y())),
                                                static_cast<int>(std::lround(q->x()))));
      }
    }
    return colours;
  };
  const std::vector<cv::Vec3b> sidewalk = pixels_of(-0.85, 0.5, 0.0);
  const std::vector<cv::Vec3b> curb = pixels_of(-1.13, -1.02, world.curb.height);
  ASSERT_GT(sidewalk.size(), 100u);
  ASSERT_GT(curb.size(), 20u);
  std::vector<Hsi> training;
  for (std::size_t i = 0; i < sidewalk.size(); i += 2) training.push_back(ToHsi(sidewalk[i]));
  const SidewalkColourModel model = *SidewalkColourModel::Train(training, 3.5);
  int sidewalk_ok = 0, curb_ok = 0;
  for (std::size_t i = 1; i < sidewalk.size(); i += 2)
    sidewalk_ok += model.IsSidewalk(ToHsi(sidewalk[i]));
  for (const cv::Vec3b& c : curb) curb_ok += !model.IsSidewalk(ToHsi(c));
  EXPECT_GT(sidewalk_ok, 0.95 * (sidewalk.size() / 2));
  EXPECT_GT(curb_ok, 0.95 * curb.size());
}

}  // namespace
}  // namespace omniguide::vision
