#include "omniguide/vision/perception.h"

#include <gtest/gtest.h>

#include "omniguide/core/units.h"
#include "testing/perception_rig.h"

namespace omniguide::vision {
namespace {

using testing::Percentile;
using testing::PerceptionRig;

TEST(PerceptionTest, ExposureRecoversFromGlobalLightChanges) {
  // Light ×0.4 … ×1.8 after calibration at ×1: within 3 cycles the window intensity is back
  // within 5 % of the base, and the guide line is as accurate as in the base light.
  std::vector<double> gamma_errors, distance_errors;
  int index = 0;
  for (const char* world : {"straight_short", "corner", "campus_loop"}) {
    PerceptionRig rig(world);
    const TeachPerception perception = rig.Calibrate({}, /*with_exposure=*/true);
    ASSERT_TRUE(perception.exposure().has_value());
    rig.RenderOnly([&](cv::Mat& reads) { perception.MarkReads(reads, true); });
    const double base = perception.base_intensity();
    const double s = rig.StraightArcLengths(1).front();
    for (const double gain : {0.4, 0.6, 0.8, 1.25, 1.5, 1.8}) {
      for (const double heading_deg : {-15.0, 0.0, 15.0}) {
        if (index++ % testing::SampleStride() != 0) continue;
        const testing::CurbPose truth = rig.PoseAt(s, 1.1, DegToRad(heading_deg));
        double exposure = perception.exposure()->calibration().exposure;
        int cycles = 0;
        PerceptionResult r;
        for (; cycles <= 3; ++cycles) {
          r = perception.Perceive(rig.Render(truth.pose, gain, exposure), exposure);
          if (std::abs(r.intensity - base) <= 0.05 * base) break;
          exposure = r.next_exposure;
        }
        std::printf("%s gain %.2f heading %+.0f: %d cycles, intensity %.1f (base %.1f), E %.3f\n",
                    world, gain, heading_deg, cycles, r.intensity, base, exposure);
        EXPECT_LE(cycles, 3) << world << " gain " << gain;
        ASSERT_TRUE(r.guide_line.found) << r.guide_line.reason;
        gamma_errors.push_back(std::abs(RadToDeg(r.guide_line.gamma - truth.gamma)));
        distance_errors.push_back(std::abs(r.guide_line.distance - truth.curb_distance));
      }
    }
  }
  std::printf("after recovery: gamma p95 %.3f deg, d p95 %.4f m\n", Percentile(gamma_errors, 0.95),
              Percentile(distance_errors, 0.95));
  EXPECT_LT(Percentile(gamma_errors, 0.95), 1.0);
  EXPECT_LT(Percentile(distance_errors, 0.95), 0.03);
}

TEST(PerceptionTest, CalibrationRefusesBadInput) {
  const PerceptionRig rig("straight_short");
  const cv::Mat start = rig.Render({0.0, 0.0, 0.0});
  // Wrong size, a curb distance inside the sidewalk sample region, and a grey frame (no curb
  // hue to learn): clear errors, not a model trained on nothing.
  EXPECT_FALSE(TeachPerception::Calibrate(cv::Mat(10, 10, CV_8UC3), rig.camera(), 1.0, {}));
  EXPECT_FALSE(TeachPerception::Calibrate(start, rig.camera(), 0.2, {}));
  const cv::Mat grey(start.size(), CV_8UC3, cv::Scalar(120, 120, 120));
  const Expected<TeachPerception> p = TeachPerception::Calibrate(grey, rig.camera(), 1.0, {});
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("colour"), std::string::npos) << p.error().message;
  PerceptionOptions bad;
  bad.hand.region_half_width = 2.0;
  EXPECT_FALSE(TeachPerception::Calibrate(start, rig.camera(), 1.0, bad));
}

TEST(PerceptionTest, OneCycleReportsAllThree) {
  const PerceptionRig rig("campus_loop");
  const TeachPerception perception = rig.Calibrate();
  const testing::CurbPose truth = rig.PoseAt(6.0, 1.0, 0.0);
  const PerceptionResult r =
      perception.Perceive(rig.RenderWithHands(truth.pose, {sim::HandRegion::kUp}, {}, 1.0, 9), 1.0);
  EXPECT_TRUE(r.guide_line.found) << r.guide_line.reason;
  EXPECT_EQ(r.hand.sighting, HandSighting::kUp);
  EXPECT_NEAR(r.intensity, perception.base_intensity(), 0.1 * perception.base_intensity());
  // Without an exposure line the exposure is left as it is.
  EXPECT_DOUBLE_EQ(r.next_exposure, 1.0);
}

}  // namespace
}  // namespace omniguide::vision
