// Obstacles measured from rendered frames of the shipped camera on straight_short, against the
// simulator's truth (the measurement's acceptance figures, on a sample of cases).
#include "omniguide/vision/obstacle_detection.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "omniguide/core/units.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/vision/perception.h"
#include "omniguide/vision/pixel_reads.h"
#include "testing/perception_rig.h"
#include "testing/test_support.h"

namespace omniguide::vision {
namespace {

// The robot at x = 2 m on straight_short's taught line (y = 0): the curb's edge 1.0 m to the
// right, the far edge 2.0 m to the left.
const Pose2 kRobot{2.0, 0.0, 0.0};
const SidewalkStrip kStrip{-1.0, 2.0, 0.0};

struct Rig {
  // The shipped camera at its full 1600x1200 (the figures are the acceptance's; under the
  // sanitizers fewer cases run, at the same resolution).
  Rig() : camera(*optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"))) {
    world = *sim::LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
    world.follower.enabled = false;
    world.hands.clear();
    const std::unique_ptr<sim::Simulator> sim = *sim::Simulator::Create(world, camera);
    perception.emplace(*TeachPerception::Calibrate(sim->RenderAt({0, 0, 0}, 0.0, {}), camera,
                                                   world.route.start_curb_distance, {}));
    detector.emplace(*ObstacleDetector::Create(camera));
    paving.emplace(PavingColours::Build(perception->colours().sidewalk));
    // Frames are rendered only where the detector reads (its MarkReads contract).
    reads = EmptyReads(cv::Size(camera.config().width, camera.config().height));
    detector->MarkReads(reads);
  }
  // Renders the robot at kRobot with `obstacles` (world frame) and detects.
  ObstacleDetectionResult Detect(const std::vector<sim::Obstacle>& obstacles,
                                 std::uint64_t seed = 1) const {
    sim::World w = world;
    w.obstacles = obstacles;
    const std::unique_ptr<sim::Simulator> sim = *sim::Simulator::Create(w, camera, {}, seed);
    const sim::Renderer::Selection only = sim->Select(reads);
    const cv::Mat frame = sim->RenderAt(kRobot, 0.0, {}, &only);
    Expected<ObstacleDetectionResult> r = detector->Detect(frame, *paving, kStrip);
    EXPECT_TRUE(r) << r.error().message;
    return r ? *r : ObstacleDetectionResult{};
  }
  // As the guide measures them: the robot drives up to kRobot along y = 0 at its guide pace
  // (0.9 m/s, a frame every 0.2 s), from where the nearest face `nearest` m ahead of kRobot
  // enters the detector's band, each frame's feet remembered (ObstacleMemory). Also returns
  // the last frame's detection alone in `single`.
  ObstacleDetectionResult DetectApproaching(const std::vector<sim::Obstacle>& obstacles,
                                            double nearest, std::uint64_t seed,
                                            ObstacleDetectionResult* single) const {
    sim::World w = world;
    w.obstacles = obstacles;
    const std::unique_ptr<sim::Simulator> sim = *sim::Simulator::Create(w, camera, {}, seed);
    const sim::Renderer::Selection only = sim->Select(reads);
    constexpr double kStep = 0.18, kPeriod = 0.2;
    const int frames = 1 + static_cast<int>((detector->options().far - nearest) / kStep);
    ObstacleMemory memory = *ObstacleMemory::Create(*detector);
    ObstacleDetectionResult r;
    for (int k = frames - 1; k >= 0; --k) {
      const Pose2 pose{kRobot.x - k * kStep, 0.0, 0.0};
      const double time = (frames - 1 - k) * kPeriod;
      Expected<ObstacleDetectionResult> seen =
          detector->Detect(sim->RenderAt(pose, time, {}, &only), *paving, kStrip);
      EXPECT_TRUE(seen) << seen.error().message;
      if (!seen) return {};
      // kStrip is the sidewalk ahead of kRobot, and the robot drives along it.
      r = *seen;
      if (k == 0 && single) *single = r;
      EXPECT_TRUE(memory.Update(pose, time, &r));
    }
    return r;
  }
  optics::TwoMirrorCamera camera;
  sim::World world;
  std::optional<TeachPerception> perception;
  std::optional<ObstacleDetector> detector;
  std::optional<PavingColours> paving;
  cv::Mat reads;
};

const Rig& SharedRig() {
  static const Rig rig;
  return rig;
}

sim::Obstacle Box(double ahead, double lateral, double length, double width, double height,
                  double yaw_deg = 0.0) {
  sim::Obstacle o;
  o.type = sim::ObstacleType::kBox;
  o.size = {length, width, height};
  o.position = {kRobot.x + ahead + 0.5 * length, lateral};
  o.yaw = DegToRad(yaw_deg);
  o.colour = {0.7f, 0.3f, 0.2f};  // BGR: a blue box
  return o;
}

// The truth the measurement is compared with, in the base frame of kRobot.
struct Truth {
  double nearest = 0.0, y_right = 0.0, y_left = 0.0, height = 0.0;
};
Truth TruthOf(const sim::Obstacle& o) {
  Truth t;
  t.height = o.size.z();
  if (o.type == sim::ObstacleType::kCylinder) {
    const double r = 0.5 * o.size.x();
    t.nearest = o.position.x() - r - kRobot.x;
    t.y_right = o.position.y() - r;
    t.y_left = o.position.y() + r;
    return t;
  }
  t.nearest = 1e9;
  t.y_right = 1e9;
  t.y_left = -1e9;
  for (const double sx : {-0.5, 0.5}) {
    for (const double sy : {-0.5, 0.5}) {
      const Eigen::Vector2d corner =
          o.position +
          Eigen::Rotation2Dd(o.yaw) * Eigen::Vector2d(sx * o.size.x(), sy * o.size.y());
      t.nearest = std::min(t.nearest, corner.x() - kRobot.x);
      t.y_right = std::min(t.y_right, corner.y());
      t.y_left = std::max(t.y_left, corner.y());
    }
  }
  return t;
}

// Issue 11's measurement cases: boxes and cylinders 0.3–1.2 m tall, 0.2–1.0 m wide, 1.3–3 m
// ahead, turned up to ±15°, in the colours of the shipped worlds' obstacles.
std::vector<sim::Obstacle> MeasurementCases(int count) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> height(0.3, 1.2), width(0.2, 1.0), ahead(1.3, 3.0),
      yaw(-15.0, 15.0), lateral(-0.3, 0.3);
  const sim::Colour colours[] = {{0.75f, 0.31f, 0.16f},   // blue box (campus_loop)
                                 {0.16f, 0.63f, 0.78f},   // yellow
                                 {0.27f, 0.55f, 0.24f},   // green
                                 {0.35f, 0.35f, 0.35f},   // grey bin
                                 {0.55f, 0.16f, 0.59f}};  // purple
  std::vector<sim::Obstacle> cases;
  for (int k = 0; k < count; ++k) {
    const double w = width(rng), h = height(rng), d = ahead(rng), y = lateral(rng);
    const double turn = yaw(rng);
    sim::Obstacle o;
    if (k % 3 == 2) {
      o.type = sim::ObstacleType::kCylinder;
      o.size = {w, w, h};
      o.position = {kRobot.x + d + 0.5 * w, y};
    } else {
      o = Box(d, y, 0.2 + 0.6 * (k % 4) / 3.0, w, h, turn);
      // Turned about its centre: put the nearest corner at d.
      o.position.x() += d - TruthOf(o).nearest;
    }
    o.colour = colours[k % 5];
    cases.push_back(o);
  }
  return cases;
}

TEST(ObstacleDetectionTest, ABoxAheadIsMeasuredInTheBaseFrame) {
  const Rig& rig = SharedRig();
  for (const double ahead : {1.5, 2.0, 2.5}) {
    const ObstacleDetectionResult r = rig.Detect({Box(ahead, 0.1, 0.4, 0.6, 0.5)});
    ASSERT_EQ(r.obstacles.size(), 1u) << ahead;
    const ObstacleMeasurement& m = r.obstacles[0].measurement;
    std::printf(
        "ahead %.1f: D0 %.3f (sigma %.3f) depth %.3f height %.3f%s y [%.3f, %.3f] scans %zu "
        "blocking %d\n",
        ahead, m.nearest_distance, m.nearest_distance_sigma, m.depth, m.height,
        r.obstacles[0].height_open ? " (at least)" : "", m.y_right, m.y_left,
        r.obstacles[0].scans.size(), r.obstacles[0].blocking);
    // Truth: the near face `ahead` m before the axle, y from -0.2 to 0.4 m, 0.5 m tall.
    EXPECT_NEAR(m.nearest_distance, ahead, 0.03);
    EXPECT_NEAR(m.y_right, -0.2, 0.03);
    EXPECT_NEAR(m.y_left, 0.4, 0.03);
    EXPECT_FALSE(r.obstacles[0].height_open);
    EXPECT_NEAR(m.height, 0.5, 0.03);
    EXPECT_TRUE(r.obstacles[0].blocking);
    EXPECT_FALSE(m.flat);
  }
}

TEST(ObstacleDetectionTest, MeasuredWithinFiveCentimetresOverIssue11sCases) {
  const Rig& rig = SharedRig();
  std::vector<double> nearest, right, left, height;
  std::vector<double> right_single, left_single;  // the last frame alone
  int cases = 0, blocking_right = 0, open = 0, remembered = 0;
  const std::vector<sim::Obstacle> all = MeasurementCases(40);
  // The largest detection of a frame is the case's obstacle.
  const auto largest = [](const ObstacleDetectionResult& r) {
    const DetectedObstacle* found = &r.obstacles[0];
    for (const DetectedObstacle& d : r.obstacles) {
      if (d.scans.size() > found->scans.size()) found = &d;
    }
    return found;
  };
  for (std::size_t k = 0; k < all.size(); k += testing::SampleStride()) {
    const sim::Obstacle& o = all[k];
    const Truth truth = TruthOf(o);
    ObstacleDetectionResult last;
    const ObstacleDetectionResult r = rig.DetectApproaching({o}, truth.nearest, 100 + k, &last);
    ++cases;
    ASSERT_GE(r.obstacles.size(), 1u) << "case " << k << " at " << truth.nearest << " m";
    ASSERT_GE(last.obstacles.size(), 1u) << "case " << k << " at " << truth.nearest << " m";
    const DetectedObstacle* found = largest(r);
    const ObstacleMeasurement& m = found->measurement;
    nearest.push_back(std::abs(m.nearest_distance - truth.nearest));
    right.push_back(std::abs(m.y_right - truth.y_right));
    left.push_back(std::abs(m.y_left - truth.y_left));
    remembered += found->remembered_feet > 0;
    const ObstacleMeasurement& alone = largest(last)->measurement;
    right_single.push_back(std::abs(alone.y_right - truth.y_right));
    left_single.push_back(std::abs(alone.y_left - truth.y_left));
    // What memory adds is never less than the frame saw (it only widens).
    EXPECT_LE(m.y_right, alone.y_right);
    EXPECT_GE(m.y_left, alone.y_left);
    if (found->height_open) {
      ++open;
      EXPECT_LE(m.height, truth.height + 0.05) << "case " << k << ": 'at least' above the truth";
    } else {
      height.push_back(std::abs(m.height - truth.height));
    }
    blocking_right += found->blocking;  // every case overlaps the corridor and is not flat
  }
  const auto p95 = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : testing::Percentile(v, 0.95);
  };
  std::printf(
      "%d cases: D0 p95 %.3f m, y_right p95 %.3f m, y_left p95 %.3f m, height p95 %.3f m (%zu "
      "closed, %d 'at least'), blocking %d/%d\n",
      cases, p95(nearest), p95(right), p95(left), p95(height), height.size(), open, blocking_right,
      cases);
  EXPECT_LT(p95(nearest), 0.05);
  EXPECT_LT(p95(height), 0.05);
  const auto worst = [](const std::vector<double>& v) {
    return *std::max_element(v.begin(), v.end());
  };
  std::printf(
      "extent on the approach: y_right p95 %.3f m (worst %.3f), y_left p95 %.3f m (worst %.3f); "
      "%d cases widened by remembered feet\n"
      "extent from the last frame alone: y_right p95 %.3f m (worst %.3f), y_left p95 %.3f m "
      "(worst %.3f)\n",
      p95(right), worst(right), p95(left), worst(left), remembered, p95(right_single),
      worst(right_single), p95(left_single), worst(left_single));
  // Issue 11's 5 cm for each side of the extent, as the guide measures it (on the approach).
  // A turned box taller than the camera hides its receding back corner from near by, so the
  // last frame alone misses it (up to 19 cm); from farther out that corner was in view.
  EXPECT_LT(p95(right), 0.05);
  EXPECT_LT(p95(left), 0.05);
  EXPECT_EQ(blocking_right, cases);
}

TEST(ObstacleDetectionTest, AMatIsFlatAndAnEmptySidewalkHasNoBlockingObstacle) {
  const Rig& rig = SharedRig();
  int mats = 0, flat = 0;
  for (const double ahead : {1.6, 2.2, 2.8}) {
    sim::Obstacle mat;
    mat.type = sim::ObstacleType::kMat;
    mat.size = {1.0, 0.8, 0.01};
    mat.position = {kRobot.x + ahead + 0.5, 0.0};
    mat.colour = {0.16f, 0.24f, 0.47f};  // campus_loop's brown mat
    const ObstacleDetectionResult r = rig.Detect({mat}, 7);
    ++mats;
    bool any_blocking = false;
    for (const DetectedObstacle& d : r.obstacles) any_blocking |= d.blocking;
    flat += !r.obstacles.empty() && !any_blocking;
  }
  EXPECT_EQ(flat, mats);
  int frames = 0, blocking = 0;
  for (int seed = 1; seed <= 20; seed += testing::SampleStride()) {
    const ObstacleDetectionResult r = rig.Detect({}, seed);
    ++frames;
    for (const DetectedObstacle& d : r.obstacles) blocking += d.blocking;
  }
  std::printf("mats flat %d/%d; empty frames with a blocking obstacle %d/%d\n", flat, mats,
              blocking, frames);
  EXPECT_EQ(blocking, 0);
}

// An obstacle as Detect reports it, from its feet (base frame, on the ground): one scan per
// foot at the foot's CCS azimuth, in the scans' order (azimuth rising).
DetectedObstacle ObstacleFromFeet(const optics::TwoMirrorCamera& camera,
                                  const std::vector<Eigen::Vector2d>& feet, bool flat = false) {
  const Pose3 T_cam_base = camera.T_base_cam().inverse();
  const auto azimuth_of = [&](double x, double y) {
    const Eigen::Vector3d c = T_cam_base * Eigen::Vector3d(x, y, 0.0);
    return std::atan2(c.x(), c.y());
  };
  // Unwrapped about straight ahead, as the detector's scans are (near ±π in the CCS).
  const double ahead = azimuth_of(3.0, 0.0);
  DetectedObstacle d;
  for (const Eigen::Vector2d& f : feet) {
    OutlineScan scan;
    scan.azimuth = ahead + std::remainder(azimuth_of(f.x(), f.y()) - ahead, 2.0 * kPi);
    scan.bottom = OutlinePoint{Eigen::Vector3d(f.x(), f.y(), 0.0), Eigen::Matrix3d::Zero()};
    d.scans.push_back(scan);
  }
  std::sort(d.scans.begin(), d.scans.end(),
            [](const OutlineScan& a, const OutlineScan& b) { return a.azimuth < b.azimuth; });
  d.measurement.y_right = 1e9;
  d.measurement.y_left = -1e9;
  for (const Eigen::Vector2d& f : feet) {
    d.measurement.y_right = std::min(d.measurement.y_right, f.y());
    d.measurement.y_left = std::max(d.measurement.y_left, f.y());
  }
  d.measurement.nearest_distance = feet.front().x();
  d.measurement.flat = flat;
  d.blocking = !flat;
  return d;
}

// Feet along a segment of the ground (base frame), every 2 cm.
std::vector<Eigen::Vector2d> FeetAlong(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  std::vector<Eigen::Vector2d> feet;
  const int n = std::max(2, static_cast<int>((to - from).norm() / 0.02) + 1);
  for (int i = 0; i < n; ++i) feet.push_back(from + (to - from) * (i / (n - 1.0)));
  return feet;
}

TEST(ObstacleMemoryTest, ACornerSeenFromFartherOutWidensTheBoxThatHidesItNow) {
  const Rig& rig = SharedRig();
  ObstacleMemory memory = *ObstacleMemory::Create(*rig.detector);
  // From the odometer's origin: a box's near face x = 2.2 m, y -0.3..0.45, and its left side
  // face receding to the back corner (2.8, 0.55).
  std::vector<Eigen::Vector2d> first = FeetAlong({2.2, -0.3}, {2.2, 0.45});
  for (const Eigen::Vector2d& f : FeetAlong({2.2, 0.45}, {2.8, 0.55})) first.push_back(f);
  ObstacleDetectionResult far{{ObstacleFromFeet(rig.camera, first)}, 0};
  ASSERT_TRUE(memory.Update({0.0, 0.0, 0.0}, 0.0, &far));
  EXPECT_EQ(far.obstacles[0].remembered_feet, 0);
  // 0.36 m on, the side face is hidden: only the near face, now 1.84 m ahead, is seen.
  ObstacleDetectionResult near{
      {ObstacleFromFeet(rig.camera, FeetAlong({1.84, -0.3}, {1.84, 0.45}))}, 0};
  ASSERT_TRUE(memory.Update({0.36, 0.0, 0.0}, 0.4, &near));
  const DetectedObstacle& d = near.obstacles[0];
  EXPECT_GT(d.remembered_feet, 0);
  EXPECT_NEAR(d.measurement.y_left, 0.55, 1e-9);  // the back corner, in the base frame
  EXPECT_NEAR(d.measurement.y_right, -0.3, 1e-9);
  // It stays remembered while hidden, in the frames after.
  ObstacleDetectionResult nearer{
      {ObstacleFromFeet(rig.camera, FeetAlong({1.66, -0.3}, {1.66, 0.45}))}, 0};
  ASSERT_TRUE(memory.Update({0.54, 0.0, 0.0}, 0.6, &nearer));
  EXPECT_NEAR(nearer.obstacles[0].measurement.y_left, 0.55, 1e-9);
}

TEST(ObstacleMemoryTest, WhatIsNeitherSeenAgainNorHiddenIsForgotten) {
  const Rig& rig = SharedRig();
  ObstacleMemory memory = *ObstacleMemory::Create(*rig.detector);
  // A pedestrian's feet left of the line, then right of it: where they were is in view now.
  const std::vector<Eigen::Vector2d> left = FeetAlong({2.0, 0.3}, {2.0, 0.6});
  const std::vector<Eigen::Vector2d> right = FeetAlong({2.0, -0.6}, {2.0, -0.3});
  ObstacleDetectionResult before{{ObstacleFromFeet(rig.camera, left)}, 0};
  ASSERT_TRUE(memory.Update({0.0, 0.0, 0.0}, 0.0, &before));
  EXPECT_EQ(memory.size(), left.size());
  ObstacleDetectionResult after{{ObstacleFromFeet(rig.camera, right)}, 0};
  ASSERT_TRUE(memory.Update({0.0, 0.0, 0.0}, 0.2, &after));
  EXPECT_EQ(after.obstacles[0].remembered_feet, 0);
  EXPECT_NEAR(after.obstacles[0].measurement.y_left, -0.3, 1e-9);
  EXPECT_EQ(memory.size(), right.size());
  // Nothing seen: nothing remembered.
  ObstacleDetectionResult empty;
  ASSERT_TRUE(memory.Update({0.0, 0.0, 0.0}, 0.4, &empty));
  EXPECT_EQ(memory.size(), 0u);
  // A mat hides nothing and is not remembered.
  ObstacleDetectionResult mat{{ObstacleFromFeet(rig.camera, left, /*flat=*/true)}, 0};
  ASSERT_TRUE(memory.Update({0.0, 0.0, 0.0}, 0.6, &mat));
  EXPECT_EQ(memory.size(), 0u);
}

TEST(ObstacleMemoryTest, AHiddenFootIsForgottenWhenOldOrWhenFramesWereMissed) {
  const Rig& rig = SharedRig();
  const ObstacleMemoryOptions options;
  const std::vector<Eigen::Vector2d> face = FeetAlong({2.0, -0.3}, {2.0, 0.45});
  std::vector<Eigen::Vector2d> with_corner = face;
  with_corner.push_back({2.6, 0.55});
  // The robot stands still with the box ahead: the corner stays hidden, and is kept for
  // max_age (s) after it was last seen.
  ObstacleMemory memory = *ObstacleMemory::Create(*rig.detector, options);
  ObstacleDetectionResult first{{ObstacleFromFeet(rig.camera, with_corner)}, 0};
  ASSERT_TRUE(memory.Update({0.0, 0.0, 0.0}, 0.0, &first));
  double last_widened = -1.0;
  for (double t = 0.2; t < options.max_age + 1.0; t += 0.2) {
    ObstacleDetectionResult r{{ObstacleFromFeet(rig.camera, face)}, 0};
    ASSERT_TRUE(memory.Update({0.0, 0.0, 0.0}, t, &r));
    if (r.obstacles[0].measurement.y_left > 0.5) last_widened = t;
  }
  EXPECT_GT(last_widened, options.max_age - 0.3);
  EXPECT_LE(last_widened, options.max_age + 1e-9);
  // Frames not looked at for longer than max_gap: the memory starts afresh.
  ObstacleMemory gap = *ObstacleMemory::Create(*rig.detector, options);
  ObstacleDetectionResult seen{{ObstacleFromFeet(rig.camera, with_corner)}, 0};
  ASSERT_TRUE(gap.Update({0.0, 0.0, 0.0}, 0.0, &seen));
  ObstacleDetectionResult later{{ObstacleFromFeet(rig.camera, face)}, 0};
  ASSERT_TRUE(gap.Update({0.0, 0.0, 0.0}, options.max_gap + 0.1, &later));
  EXPECT_EQ(later.obstacles[0].remembered_feet, 0);
  EXPECT_NEAR(later.obstacles[0].measurement.y_left, 0.45, 1e-9);
}

TEST(ObstacleMemoryTest, BadPosesAndOptionsAreRefused) {
  const Rig& rig = SharedRig();
  ObstacleMemory memory = *ObstacleMemory::Create(*rig.detector);
  ObstacleDetectionResult r;
  const Status s = memory.Update({std::nan(""), 0.0, 0.0}, 0.0, &r);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("non-finite"), std::string::npos);
  EXPECT_FALSE(memory.Update({0.0, 0.0, 0.0}, std::nan(""), &r));
  ObstacleMemoryOptions bad;
  bad.max_depth = 0.0;
  EXPECT_FALSE(ObstacleMemory::Create(*rig.detector, bad));
  bad = {};
  bad.max_age = -1.0;
  EXPECT_FALSE(ObstacleMemory::Create(*rig.detector, bad));
}

TEST(ObstacleDetectionTest, BadInputIsRefused) {
  const Rig& rig = SharedRig();
  const Expected<ObstacleDetectionResult> r =
      rig.detector->Detect(cv::Mat(10, 10, CV_8UC3), *rig.paving, kStrip);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("expected a " + std::to_string(rig.camera.config().width) + "x"),
            std::string::npos);
  ObstacleDetectionOptions bad;
  bad.far = bad.near;
  EXPECT_FALSE(ObstacleDetector::Create(rig.camera, bad));
}

}  // namespace
}  // namespace omniguide::vision
