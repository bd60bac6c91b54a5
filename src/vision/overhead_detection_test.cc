// Overhanging obstacles by motion stereo on Mirror 1, from frames the simulator renders of the
// shipped camera driving toward a sign on straight_short, against the world's truth.
#include "omniguide/vision/overhead_detection.h"

#include "omniguide/vision/pixel_reads.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "omniguide/core/units.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "testing/perception_rig.h"
#include "testing/test_support.h"

namespace omniguide::vision {
namespace {

struct Drive {
  std::vector<OverheadResult> results;  ///< one per frame
  std::vector<Pose2> poses;
};

sim::Obstacle Sign(double x, double y, double width, double bottom) {
  sim::Obstacle o;
  o.type = sim::ObstacleType::kOverhang;
  o.position = {x, y};
  o.size = {0.1, width, 0.6};
  o.bottom = bottom;
  o.colour = {0.63f, 0.35f, 0.12f};  // BGR: obstacles.yaml's blue sign
  return o;
}

class OverheadDetectionTest : public ::testing::Test {
 protected:
  OverheadDetectionTest()
      : camera_(*optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"))) {
    world_ = *sim::LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
    world_.follower.enabled = false;
    world_.hands.clear();
  }
  // Drives along y = `lateral` from x = 0 toward `obstacles`, one frame every `step` m (the
  // guide's 0.9 m/s at 5 Hz), and detects on every frame.
  Drive DriveToward(const std::vector<sim::Obstacle>& obstacles, double to_x, double lateral = 0.0,
                    double step = 0.18, std::uint64_t seed = 1) {
    sim::World w = world_;
    w.obstacles = obstacles;
    const std::unique_ptr<sim::Simulator> sim = *sim::Simulator::Create(w, camera_, {}, seed);
    OverheadDetector detector = *OverheadDetector::Create(camera_);
    // Frames rendered only where the detector reads (its MarkReads contract).
    cv::Mat reads = EmptyReads(cv::Size(camera_.config().width, camera_.config().height));
    detector.MarkReads(reads);
    const sim::Renderer::Selection only = sim->Select(reads);
    Drive drive;
    double time = 0.0;
    for (double x = 0.0; x <= to_x + 1e-9; x += step, time += 0.2) {
      const Pose2 pose{x, lateral, 0.0};
      const cv::Mat frame = sim->RenderAt(pose, time, {}, &only);
      // The odometer's frame is the world's here (the detector needs only relative motion).
      Expected<OverheadResult> r = detector.Update(frame, pose, time);
      EXPECT_TRUE(r) << r.error().message;
      if (!r) break;
      drive.results.push_back(*r);
      drive.poses.push_back(pose);
    }
    return drive;
  }
  optics::TwoMirrorCamera camera_;
  sim::World world_;
};

// A sign (underside 1.6 m, 1.2 m wide) 9 m ahead: found while Mirror 1 sees it
// (≈ 5 m and beyond) and remembered after; at 2.5 m from its face (the guide plans its
// avoidance at ≤ 2.2 m) its place, width and height are those of the truth.
TEST_F(OverheadDetectionTest, ASignAboveTheRobotIsMeasuredOnTheApproachAndRemembered) {
  const double face = 9.0;
  const sim::Obstacle sign = Sign(face + 0.05, 0.1, 1.2, 1.6);
  const Drive drive = DriveToward({sign}, face - 2.5);
  ASSERT_FALSE(drive.results.empty());
  const OverheadResult& last = drive.results.back();
  const double x = drive.poses.back().x;
  ASSERT_EQ(last.obstacles.size(), 1u) << "edges " << last.edges;
  const OverheadObstacle& o = last.obstacles.front();
  std::printf(
      "sign at %.2f m: seen %.3f m, y %+.3f..%+.3f (truth -0.50..+0.70), bottom %.3f, top "
      "%.3f, %d points from %d frames\n",
      face - x, o.nearest_distance, o.y_right, o.y_left, o.bottom, o.top, o.points, o.frames);
  EXPECT_NEAR(o.nearest_distance, face - x, 0.10);
  EXPECT_NEAR(o.y_right, -0.5, 0.10);
  EXPECT_NEAR(o.y_left, 0.7, 0.10);
  EXPECT_NEAR(o.bottom, 1.6, 0.05);
  EXPECT_TRUE(o.blocking);
  // It was known well before the guide's avoid distance (2.2 m) and stayed known.
  int first_seen = -1;
  for (std::size_t k = 0; k < drive.results.size(); ++k) {
    if (!drive.results[k].obstacles.empty()) {
      first_seen = static_cast<int>(k);
      break;
    }
  }
  ASSERT_GE(first_seen, 0);
  std::printf("first reported %.2f m before its face\n", face - drive.poses[first_seen].x);
  EXPECT_GT(face - drive.poses[first_seen].x, 4.0);
  for (std::size_t k = static_cast<std::size_t>(first_seen); k < drive.results.size(); ++k) {
    EXPECT_EQ(drive.results[k].obstacles.size(), 1u) << "frame " << k;
  }
}

// The robot stands 7 m short of the sign behind a road-works barrier (as obstacles.yaml's),
// which hides the sign from Mirror 1, then the barrier goes and it drives on. Matched against
// the oldest view of where it stood (the barrier's), the sign was not triangulated before the
// robot was too near to see its underside (the fault campaign: the person walked into
// it); the newest view of that place shows it.
TEST_F(OverheadDetectionTest, ASignHiddenWhileTheRobotWaitedIsMeasuredOnceItDrivesOn) {
  if (testing::SanitizerScaleDown() > 1) GTEST_SKIP() << "checked in the release build";
  const double face = 9.0, stand = 2.0;
  const sim::Obstacle sign = Sign(face + 0.05, 0.0, 1.2, 1.6);
  sim::Obstacle barrier;
  barrier.position = {stand + 1.6, 0.5};
  barrier.size = {0.4, 3.0, 1.0};
  barrier.colour = {0.12f, 0.47f, 0.9f};
  sim::World blocked = world_, clear = world_;
  blocked.obstacles = {sign, barrier};
  clear.obstacles = {sign};
  const auto blocked_sim = *sim::Simulator::Create(blocked, camera_, {}, 1);
  const auto clear_sim = *sim::Simulator::Create(clear, camera_, {}, 1);
  OverheadDetector detector = *OverheadDetector::Create(camera_);
  double time = 0.0;
  Expected<OverheadResult> r = Error::Runtime("no frame");
  const auto frame = [&](sim::Simulator& sim, const Pose2& pose) {
    r = detector.Update(sim.RenderAt(pose, time, {}), pose, time);
    time += 0.2;
    ASSERT_TRUE(r) << r.error().message;
  };
  for (int k = 0; k < 10; ++k) frame(*blocked_sim, {stand, 0.0, 0.0});
  EXPECT_EQ(r->edges, 0) << "the barrier should hide everything Mirror 1 looks at overhead";
  for (int k = 0; k < 3; ++k) frame(*clear_sim, {stand, 0.0, 0.0});
  double first_blocking = -1.0;
  for (double x = stand + 0.18; x <= face - 2.5 + 1e-9; x += 0.18) {
    frame(*clear_sim, {x, 0.0, 0.0});
    if (first_blocking < 0.0 && !r->obstacles.empty() && r->obstacles.front().blocking) {
      first_blocking = face - x;
    }
  }
  std::printf("blocking from %.2f m before its face\n", first_blocking);
  EXPECT_GT(first_blocking, 2.5) << "the sign was not found blocking on the approach";
  ASSERT_FALSE(r->obstacles.empty());
  EXPECT_TRUE(r->obstacles.front().blocking);
  EXPECT_NEAR(r->obstacles.front().bottom, 1.6, 0.05);
  // Forgetting the views keeps what was measured.
  const std::size_t points = detector.points().size();
  ASSERT_GT(detector.views(), 0);
  detector.ForgetViews();
  EXPECT_EQ(detector.views(), 0);
  EXPECT_EQ(detector.points().size(), points);
}

// A sign high above the person (2.1 m) is seen and not blocking; nothing overhead on an empty
// sidewalk (the sky, the planting and the road are no obstacles); a sign beside the
// corridor is not blocking.
TEST_F(OverheadDetectionTest, OnlyWhatTheCorridorMeetsBelowThePersonsHeightBlocks) {
  // 107 rendered 1600x1200 frames: 185 s under the sanitizers, where the test above runs the
  // same code.
  if (testing::SanitizerScaleDown() > 1) GTEST_SKIP() << "checked in the release build";
  {
    const Drive drive = DriveToward({}, 6.0);
    for (const OverheadResult& r : drive.results) EXPECT_TRUE(r.obstacles.empty());
  }
  {
    const Drive drive = DriveToward({Sign(12.05, 0.0, 1.0, 2.1)}, 8.0);
    ASSERT_FALSE(drive.results.back().obstacles.empty());
    EXPECT_FALSE(drive.results.back().obstacles.front().blocking);
    EXPECT_NEAR(drive.results.back().obstacles.front().bottom, 2.1, 0.05);
  }
  {
    const Drive drive = DriveToward({Sign(8.05, 1.2, 0.8, 1.5)}, 5.0);
    ASSERT_FALSE(drive.results.back().obstacles.empty());
    const OverheadObstacle& o = drive.results.back().obstacles.front();
    EXPECT_FALSE(o.blocking) << o.y_right << ".." << o.y_left;
    EXPECT_NEAR(o.y_right, 0.8, 0.10);
  }
}

TEST_F(OverheadDetectionTest, RefusesBadFramesPosesAndOptions) {
  OverheadDetector detector = *OverheadDetector::Create(camera_);
  const cv::Mat small(120, 160, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_FALSE(detector.Update(small, {}, 0.0));
  const cv::Mat frame(camera_.config().height, camera_.config().width, CV_8UC3);
  EXPECT_FALSE(detector.Update(frame, {std::nan(""), 0.0, 0.0}, 0.0));
  OverheadDetectionOptions bad;
  bad.far = bad.near;
  EXPECT_FALSE(OverheadDetector::Create(camera_, bad));
  bad = {};
  bad.max_height = 0.5;  // below Mirror 1's focus
  EXPECT_FALSE(OverheadDetector::Create(camera_, bad));
}

}  // namespace
}  // namespace omniguide::vision
