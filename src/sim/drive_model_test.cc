#include "omniguide/sim/drive_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace omniguide::sim {
namespace {

// Drives straight at 0.3 m/s until the odometer says `distance`, then stops.
DriveModel DriveStraight(double distance, std::uint64_t seed, const Noise& noise = {}) {
  DriveModel drive(Drift{}, noise, seed);
  drive.SetTarget({0.3, 0.0});
  while (drive.distance() < distance) drive.Step(0.01);
  drive.SetTarget({0.0, 0.0});
  for (int i = 0; i < 100; ++i) drive.Step(0.01);
  return drive;
}

TEST(DriveModelTest, SeventeenTilesReproduceTable41) {
  // Table 4.1 / ERRATA 7: y(518.5 cm) − y(0) = 9.589e-3·518.5 + 4.090e-5·518.5² ≈ 15.97 cm.
  const double x_cm = 17 * 30.5;
  const double expected_m = (9.589e-3 * x_cm + 4.090e-5 * x_cm * x_cm) / 100.0;
  double sum = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const DriveModel drive = DriveStraight(5.185, seed);
    // The odometer believes it drove straight along +x; the truth is to its left.
    EXPECT_NEAR(drive.odometry_pose().y, 0.0, 1e-9);
    sum += drive.true_pose().y - drive.odometry_pose().y;
  }
  const double mean = sum / 20.0;
  RecordProperty("mean_deviation_m", std::to_string(mean));
  EXPECT_NEAR(mean, expected_m, 0.10 * expected_m);
}

TEST(DriveModelTest, RespectsLimits) {
  DriveModel drive(Drift{}, Noise{}, 1);
  drive.SetTarget({5.0, 0.0});  // beyond the limit
  drive.Step(0.5);
  EXPECT_NEAR(drive.velocity().linear, 0.3 * 0.5, 1e-12);  // 0.3 m/s² acceleration
  for (int i = 0; i < 2000; ++i) drive.Step(0.01);
  EXPECT_NEAR(drive.velocity().linear, drive.limits().max_linear, 1e-12);
  drive.SetTarget({0.0, 0.0});
  drive.Step(1.0);
  EXPECT_NEAR(drive.velocity().linear, drive.limits().max_linear - 0.6, 1e-12);  // 0.6 m/s²
}

TEST(DriveModelTest, TurningInPlaceHasNoDriftAndOdometryTracksRotation) {
  Noise quiet;
  quiet.odometry_distance = quiet.odometry_heading = 0.0;
  DriveModel drive(Drift{}, quiet, 1);
  drive.SetTarget({0.0, 1.0});
  for (int i = 0; i < 100; ++i) drive.Step(0.01);
  EXPECT_NEAR(drive.true_pose().yaw, drive.odometry_pose().yaw, 1e-12);
  EXPECT_NEAR(drive.true_pose().x, 0.0, 1e-12);
}

TEST(DriveModelTest, SameSeedSameTruthOtherSeedOtherNoise) {
  // Odometer noise makes the stop point (by odometer distance) differ between seeds.
  const DriveModel a = DriveStraight(3.0, 4), b = DriveStraight(3.0, 4), c = DriveStraight(3.0, 5);
  EXPECT_EQ(a.true_pose().x, b.true_pose().x);
  EXPECT_EQ(a.true_pose().y, b.true_pose().y);
  EXPECT_NE(a.true_pose().x, c.true_pose().x);
  EXPECT_NE(a.true_distance(), a.distance());
}

TEST(DriveModelTest, AnEmergencyStopBrakesAtTheEmergencyDeceleration) {
  const robot::DriveLimits limits;
  for (const bool emergency : {false, true}) {
    DriveModel drive(Drift{}, Noise{}, 1);
    drive.SetTarget({0.9, 0.0});
    while (drive.velocity().linear < 0.9 - 1e-9) drive.Step(0.01);
    const double before = drive.distance();
    robot::VelocityCommand stop;
    stop.linear = 0.5;  // ignored by an emergency stop
    stop.emergency_stop = emergency;
    if (!emergency) stop.linear = 0.0;
    drive.SetTarget(stop);
    while (drive.velocity().linear > 0.0) drive.Step(0.01);
    const double deceleration = emergency ? limits.emergency_deceleration : limits.deceleration;
    // v²/(2a), to within a step's travel.
    EXPECT_NEAR(drive.distance() - before, 0.81 / (2.0 * deceleration), 0.01) << emergency;
  }
}

}  // namespace
}  // namespace omniguide::sim
