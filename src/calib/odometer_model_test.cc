#include "omniguide/calib/odometer_model.h"

#include <gtest/gtest.h>

#include <sstream>

#include "testing/test_support.h"

namespace omniguide::calib {
namespace {

OdometerCalibration Table41() {
  const OdometerSamples samples =
      *ReadOdometerCsv(testing::SourcePath("data/thesis/odometer_table_4_1.csv"));
  return *CalibrateOdometer(samples, OdometerModelOptions{});
}

TEST(OdometerModelTest, ReproducesErrata7OnTable41) {
  const OdometerCalibration c = Table41();
  EXPECT_EQ(c.samples.distance.size(), 51u);
  EXPECT_EQ(c.samples.distance_unit, "cm");
  const std::vector<double>& a = c.fit.polynomial.coefficients;
  ASSERT_EQ(a.size(), 3u);
  EXPECT_NEAR(a[0], -0.400, 0.005 * 0.400);
  EXPECT_NEAR(a[1], 9.589e-3, 0.005 * 9.589e-3);
  EXPECT_NEAR(a[2], 4.090e-5, 0.005 * 4.090e-5);
  // The printed model (0.00096 for the linear term) is a worse fit to the same data.
  const fit::Polynomial printed{{-0.4, 0.00096, 0.00004}};
  double printed_ss = 0.0, fitted_ss = 0.0;
  for (std::size_t i = 0; i < c.samples.distance.size(); ++i) {
    printed_ss += std::pow(c.samples.deviation[i] - printed(c.samples.distance[i]), 2);
    fitted_ss += std::pow(c.fit.residuals[i], 2);
  }
  EXPECT_GT(printed_ss, 1.1 * fitted_ss);
}

TEST(OdometerModelTest, SiModelAndPoseCorrection) {
  const OdometerCalibration c = Table41();
  // 17 tiles = 5.185 m: y(518.5 cm) − y(0) in metres.
  const double y_cm = c.fit.polynomial(518.5) - c.fit.polynomial(0.0);
  EXPECT_NEAR(c.model.DeviationAt(5.185), y_cm / 100.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.model.DeviationAt(0.0), 0.0);
  EXPECT_FALSE(c.model.IsExtrapolating(5.0));
  EXPECT_TRUE(c.model.IsExtrapolating(6.0));
  // A straight move along +y of the world: the true robot is displaced to the left (−x) by
  // the crab angle and turned left by the slope's growth.
  const Pose2 odometry{1.0, 2.0 + 5.185, M_PI / 2};
  const double crab = std::atan(c.model.polynomial().Derivative(0.0));
  const Pose2 corrected = c.model.CorrectStraightStep(odometry, M_PI / 2, 0.0, 5.185);
  EXPECT_NEAR(corrected.x, 1.0 - std::sin(crab) * 5.185, 1e-12);
  EXPECT_NEAR(corrected.y, odometry.y, 1e-12);
  EXPECT_NEAR(corrected.yaw, odometry.yaw + c.model.HeadingDriftAt(5.185), 1e-12);
  EXPECT_GT(corrected.yaw, odometry.yaw);  // turned left too
  // Step by step the body's turns add up to the whole run's (the steps telescope).
  Pose2 stepped = {1.0, 2.0, M_PI / 2};
  for (int k = 0; k < 100; ++k) {
    const double before = stepped.yaw;
    stepped = stepped * Pose2{0.05185, 0.0, 0.0};
    stepped = c.model.CorrectStraightStep(stepped, before, 0.05185 * k, 0.05185);
  }
  EXPECT_NEAR(WrapAngle(stepped.yaw - M_PI / 2), c.model.HeadingDriftAt(5.185), 1e-12);
}

TEST(OdometerModelTest, RefusesMalformedCsv) {
  const auto refuse = [](const std::string& text, const std::string& fragment) {
    std::istringstream in(text);
    const Expected<OdometerSamples> samples = ParseOdometerCsv(in, "odo.csv");
    ASSERT_FALSE(samples.has_value()) << text;
    EXPECT_NE(samples.error().message.find(fragment), std::string::npos) << samples.error().message;
  };
  refuse("distance,deviation\n1,2\n", "move_distance_");
  refuse("move_distance_cm,deviation_in\n1,2\n", "deviation_cm");
  refuse("move_distance_cm,deviation_cm\n30.5,0.2\n61,abc\n", "odo.csv:3");
  refuse("move_distance_cm,deviation_cm\n30.5,0.2\n61,0.1,0.3\n", "odo.csv:3");
  refuse("move_distance_cm,deviation_cm\n30.5,nan\n", "finite");
  refuse("move_distance_cm,deviation_cm\n-30.5,0.1\n", "line 2");
  refuse("move_distance_cm,deviation_cm\n", "no data");
}

}  // namespace
}  // namespace omniguide::calib
