#include "omniguide/vision/guide_line.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "omniguide/core/units.h"
#include "omniguide/optics/camera_io.h"
#include "omniguide/sim/simulator.h"
#include "testing/test_support.h"

namespace omniguide::vision {
namespace {

struct Rig {
  optics::TwoMirrorCamera camera =
      *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  sim::World world = [] {
    sim::World w = *sim::LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
    w.follower.enabled = false;
    return w;
  }();
  std::unique_ptr<sim::Simulator> simulator = *sim::Simulator::Create(world, camera);
  // The curb's sidewalk edge in straight_short.yaml: y = 0.5 − 3.0 / 2 = −1.0.
  static constexpr double kCurbY = -1.0;

  // Sidewalk colours from a sample region: ground 0.2–0.6 m to the right of the robot at the
  // start pose (on the sidewalk by the world's definition), seen in Mirror 1.
  SidewalkColourModel Train() const {
    const Pose2 start{0.0, 0.0, 0.0};
    const cv::Mat frame = simulator->RenderAt(start, 0.0, {});
    const Pose3 T_cam_world = (ToPose3(start) * camera.T_base_cam()).inverse();
    std::vector<Hsi> samples;
    for (double x = -0.2; x <= 1.6; x += 0.05) {
      for (double y = -0.7; y <= 0.6; y += 0.05) {
        for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
          const std::optional<Eigen::Vector2d> q =
              camera.Project(T_cam_world * Eigen::Vector3d(x, y, 0), id);
          if (q)
            samples.push_back(
                ToHsi(frame.at<cv::Vec3b>(static_cast<int>(q->y()), static_cast<int>(q->x()))));
        }
      }
    }
    return *SidewalkColourModel::Train(samples, 4.0);
  }
};

TEST(GuideLineTest, MeasuresTheCurbAcrossDistancesAndHeadings) {
  const Rig rig;
  const SidewalkColourModel sidewalk = rig.Train();
  std::vector<double> gamma_errors, distance_errors;
  int frames = 0, found = 0;
  for (const double curb_distance : {0.85, 1.0, 1.25, 1.5}) {
    for (const double heading_deg : {-20.0, -10.0, 0.0, 10.0, 20.0}) {
      const Pose2 pose{4.0, Rig::kCurbY + curb_distance, DegToRad(heading_deg)};
      const cv::Mat frame = rig.simulator->RenderAt(pose, 0.0, {});
      const GuideLineResult r = DetectGuideLine(frame, rig.camera, sidewalk, GuideLineOptions{});
      ++frames;
      if (!r.found) {
        ADD_FAILURE() << "no guide line at " << curb_distance << " m, " << heading_deg
                      << " deg: " << r.reason;
        continue;
      }
      ++found;
      // Truth: the line y = −1 seen from the pose: direction −heading in the base frame, and
      // the perpendicular distance from the axle is the curb distance whatever the heading.
      gamma_errors.push_back(std::abs(RadToDeg(r.gamma) + heading_deg));
      distance_errors.push_back(std::abs(r.distance - curb_distance));
    }
  }
  ASSERT_FALSE(gamma_errors.empty());
  const auto p95 = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(std::ceil(0.95 * v.size())) - 1];
  };
  RecordProperty("gamma_p95_deg", std::to_string(p95(gamma_errors)));
  RecordProperty("distance_p95_m", std::to_string(p95(distance_errors)));
  RecordProperty("found", std::to_string(found) + "/" + std::to_string(frames));
  EXPECT_LT(p95(gamma_errors), 1.0);
  EXPECT_LT(p95(distance_errors), 0.03);
}

TEST(GuideLineTest, NoLineWhereThereIsNoCurbOrNoImage) {
  const Rig rig;
  const SidewalkColourModel sidewalk = rig.Train();
  // A uniform grey frame, an empty one, and one of the wrong size: "no guide line" + reason.
  const cv::Mat grey(rig.camera.config().height, rig.camera.config().width, CV_8UC3,
                     cv::Scalar(128, 128, 128));
  GuideLineResult r = DetectGuideLine(grey, rig.camera, sidewalk, GuideLineOptions{});
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.reason.empty());
  r = DetectGuideLine(cv::Mat(), rig.camera, sidewalk, GuideLineOptions{});
  EXPECT_FALSE(r.found);
  r = DetectGuideLine(cv::Mat(600, 800, CV_8UC3, cv::Scalar(0)), rig.camera, sidewalk,
                      GuideLineOptions{});
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.reason.find("expects 1600x1200"), std::string::npos) << r.reason;
  // Looking for a curb on the left, where there is planting, not a curb-coloured strip of
  // the right shape: whatever is found there must not be reported as the curb at 1 m.
  GuideLineOptions left;
  left.curb_on_right = false;
  const cv::Mat frame = rig.simulator->RenderAt({4.0, 0.0, 0.0}, 0.0, {});
  r = DetectGuideLine(frame, rig.camera, sidewalk, left);
  if (r.found) {
    EXPECT_GT(std::abs(r.distance - 1.0), 0.3);
  }
}

}  // namespace
}  // namespace omniguide::vision
