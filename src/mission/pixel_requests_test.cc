// Rendering only what perception reads: the pixels each detector marks are all it reads (a
// frame whose other pixels are garbage gives the same results), the sense stage refuses a
// frame that lacks one, and a mission run on requested pixels is the same run as on whole
// frames.
#include <gtest/gtest.h>

#include <functional>
#include <opencv2/core.hpp>
#include <random>

#include "omniguide/mission/perception_step.h"
#include "omniguide/mission/teach.h"
#include "omniguide/vision/obstacle_detection.h"
#include "omniguide/vision/overhead_detection.h"
#include "omniguide/vision/pixel_reads.h"
#include "testing/perception_rig.h"

namespace omniguide::mission {
namespace {

// `frame` with every pixel `reads` does not mark replaced by uniform noise.
cv::Mat Poisoned(const cv::Mat& frame, const cv::Mat& reads, std::uint64_t seed) {
  cv::Mat garbage(frame.size(), frame.type());
  cv::RNG rng(seed);
  rng.fill(garbage, cv::RNG::UNIFORM, 0, 256);
  cv::Mat out = garbage;
  frame.copyTo(out, reads);
  return out;
}

sim::Obstacle Box(double x, double y) {
  sim::Obstacle o;
  o.type = sim::ObstacleType::kBox;
  o.position = {x, y};
  o.size = {0.5, 0.6, 0.6};
  o.colour = {0.2f, 0.3f, 0.75f};
  return o;
}

sim::Obstacle Sign(double x) {
  sim::Obstacle o;
  o.type = sim::ObstacleType::kOverhang;
  o.position = {x, 0.0};
  o.size = {0.1, 1.2, 0.6};
  o.bottom = 1.6;
  o.colour = {0.63f, 0.35f, 0.12f};
  return o;
}

TEST(PixelRequestsTest, PerceptionAndTheObstacleDetectorsReadNothingButWhatTheyMark) {
  testing::PerceptionRig rig("straight_short");
  const vision::TeachPerception perception = rig.Calibrate();
  const optics::TwoMirrorCamera& camera = rig.camera();
  const vision::ObstacleDetector detector = *vision::ObstacleDetector::Create(camera);
  const vision::PavingColours paving = vision::PavingColours::Build(perception.colours().sidewalk);
  vision::OverheadDetector overhead_whole = *vision::OverheadDetector::Create(camera);
  vision::OverheadDetector overhead_poisoned = overhead_whole;
  const cv::Size size(camera.config().width, camera.config().height);
  cv::Mat reads = vision::EmptyReads(size);
  const auto count = [&](const std::function<void(cv::Mat&)>& mark) {
    cv::Mat own = vision::EmptyReads(size);
    mark(own);
    reads |= own;
    return vision::ReadCount(own);
  };
  std::printf("reads: perception %d, hands %d, obstacle detector %d, overhead %d\n",
              count([&](cv::Mat& m) { perception.MarkReads(m, false); }),
              count([&](cv::Mat& m) { perception.hand_detector().MarkReads(m); }),
              count([&](cv::Mat& m) { detector.MarkReads(m); }),
              count([&](cv::Mat& m) { overhead_whole.MarkReads(m); }));
  const int marked = vision::ReadCount(reads);
  std::printf("reads: %d of %d pixels (%.1f %%)\n", marked, size.area(),
              100.0 * marked / size.area());
  EXPECT_GT(marked, 0);
  EXPECT_LT(marked, size.area() / 3);  // rendering them must be worth it

  sim::World world = rig.world();
  world.obstacles = {Box(4.6, 0.2), Sign(8.0)};
  const std::unique_ptr<sim::Simulator> sim = *sim::Simulator::Create(world, rig.render_camera());
  const vision::SidewalkStrip strip{-1.0, 2.0, 0.0};
  int guide_lines = 0, obstacles = 0, overhead_points = 0;
  for (int k = 0; k < 10; ++k) {
    const Pose2 pose{1.5 + 0.18 * k, 0.02 * k, 0.01 * k};
    const double time = 0.2 * k;
    const cv::Mat whole = sim->RenderAt(pose, time, {});
    const cv::Mat poisoned = Poisoned(whole, reads, 100 + k);
    const vision::PerceptionResult a = perception.Perceive(whole, 1.0, true);
    const vision::PerceptionResult b = perception.Perceive(poisoned, 1.0, true);
    EXPECT_EQ(a.intensity, b.intensity);
    EXPECT_EQ(a.next_exposure, b.next_exposure);
    EXPECT_EQ(a.hand.luminance, b.hand.luminance);
    for (int r = 0; r < vision::kEnclosureRegionCount; ++r) {
      EXPECT_EQ(a.hand.regions[r].skin, b.hand.regions[r].skin);
    }
    testing::ExpectSameLine(a.guide_line, b.guide_line);
    testing::ExpectSameLine(a.guide_line.front, b.guide_line.front);
    guide_lines += a.guide_line.found;

    const vision::ObstacleDetectionResult oa = *detector.Detect(whole, paving, strip);
    const vision::ObstacleDetectionResult ob = *detector.Detect(poisoned, paving, strip);
    EXPECT_EQ(oa.scans_with_outline, ob.scans_with_outline);
    ASSERT_EQ(oa.obstacles.size(), ob.obstacles.size());
    for (std::size_t i = 0; i < oa.obstacles.size(); ++i) {
      EXPECT_EQ(oa.obstacles[i].measurement.nearest_distance,
                ob.obstacles[i].measurement.nearest_distance);
      EXPECT_EQ(oa.obstacles[i].measurement.height, ob.obstacles[i].measurement.height);
    }
    obstacles += static_cast<int>(oa.obstacles.size());

    const vision::OverheadResult va = *overhead_whole.Update(whole, pose, time);
    const vision::OverheadResult vb = *overhead_poisoned.Update(poisoned, pose, time);
    EXPECT_EQ(va.obstacles.size(), vb.obstacles.size());
    ASSERT_EQ(overhead_whole.points().size(), overhead_poisoned.points().size());
    for (std::size_t i = 0; i < overhead_whole.points().size(); ++i) {
      EXPECT_EQ(overhead_whole.points()[i].p_map, overhead_poisoned.points()[i].p_map);
    }
    overhead_points = static_cast<int>(overhead_whole.points().size());
  }
  // The scenes exercise every reader: the curb, the box and the sign were seen.
  EXPECT_GT(guide_lines, 3);
  EXPECT_GT(obstacles, 0);
  EXPECT_GT(overhead_points, 0);

  // The comparison can fail: garbage on the pixels they do read changes what they see.
  const cv::Mat whole = sim->RenderAt({1.5, 0.0, 0.0}, 0.0, {});
  cv::Mat everything_poisoned = Poisoned(whole, vision::EmptyReads(size), 7);
  EXPECT_FALSE(perception.Perceive(everything_poisoned, 1.0, false).guide_line.found);
}

// A camera that sends its inner camera's frames marked as holding only `valid`.
class MarkingCamera : public robot::OmniCamera {
 public:
  MarkingCamera(robot::OmniCamera& inner, cv::Mat valid)
      : inner_(inner), valid_(std::make_shared<const cv::Mat>(std::move(valid))) {}
  Expected<robot::OmniFrame> Capture() override {
    Expected<robot::OmniFrame> frame = inner_.Capture();
    if (frame) frame->valid = valid_;
    return frame;
  }
  void RequestPixels(std::shared_ptr<const cv::Mat> mask) override { requested = std::move(mask); }
  double exposure() const override { return inner_.exposure(); }
  Status SetExposure(double e) override { return inner_.SetExposure(e); }
  std::pair<double, double> exposure_range() const override { return inner_.exposure_range(); }
  std::shared_ptr<const cv::Mat> requested;

 private:
  robot::OmniCamera& inner_;
  std::shared_ptr<const cv::Mat> valid_;
};

TEST(PixelRequestsTest, TheSenseStageRequestsItsReadsAndRefusesAFrameThatLacksOne) {
  testing::PerceptionRig rig("straight_short", 2);
  const vision::TeachPerception perception = rig.Calibrate();
  const std::unique_ptr<sim::Simulator> sim =
      *sim::Simulator::Create(rig.world(), rig.render_camera());
  const cv::Size size(rig.camera().config().width, rig.camera().config().height);

  // The simulator honours the request: frames say which pixels they hold, and hold the reads.
  SenseStage direct(sim->camera(), sim->drive(), sim->clock(), perception, true);
  direct.RequestPixels();
  SensedCycle sensed = direct.Sense();
  ASSERT_TRUE(sensed.frame) << sensed.frame_error;
  ASSERT_TRUE(sensed.frame->valid);
  cv::Mat reads = vision::EmptyReads(size);
  perception.MarkReads(reads, true);
  EXPECT_TRUE(vision::FrameHolds(*sensed.frame->valid, reads));
  EXPECT_EQ(vision::ReadCount(*sensed.frame->valid), vision::ReadCount(reads));
  sim->Step();

  // A frame that holds everything the stage reads is taken; one that lacks a pixel is none.
  MarkingCamera holding(sim->camera(), reads.clone());
  SenseStage taken(holding, sim->drive(), sim->clock(), perception, true);
  taken.RequestPixels();
  ASSERT_TRUE(holding.requested);
  EXPECT_EQ(cv::countNonZero(*holding.requested != reads), 0);
  EXPECT_TRUE(taken.Sense().frame);
  cv::Mat short_one = reads.clone();
  cv::Point first;
  cv::minMaxLoc(reads, nullptr, nullptr, nullptr, &first);
  short_one.at<uchar>(first) = 0;
  MarkingCamera lacking(sim->camera(), short_one);
  SenseStage refused(lacking, sim->drive(), sim->clock(), perception, true);
  refused.RequestPixels();
  sensed = refused.Sense();
  EXPECT_FALSE(sensed.frame);
  EXPECT_NE(sensed.frame_error.find("lacks pixels perception reads"), std::string::npos)
      << sensed.frame_error;
}

TeachResult TeachStraightShort(bool requested_pixels, int* frames_with_mask) {
  testing::PerceptionRig rig("straight_short", 2);
  sim::SimulatorOptions sim_options;
  sim_options.render_requested_pixels = requested_pixels;
  std::unique_ptr<sim::Simulator> sim =
      *sim::Simulator::Create(rig.world(), rig.camera(), sim_options);
  TeachOptions options;
  // The first 25 s (of 45): calibration, the curb line placed, following and nodes recorded.
  options.max_time = 25.0;
  TeachMission mission(sim->camera(), sim->drive(), sim->clock(), rig.camera(),
                       testing::ThesisOdometerModel(), options);
  *frames_with_mask = 0;
  const auto observe = [&](const CycleRecord&) {};
  const auto advance = [&](double dt) {
    for (int k = 0; k < static_cast<int>(std::lround(dt / 0.01)); ++k) sim->Step();
  };
  // Whether the frames were partial: one capture after the run, as the mission's last.
  Expected<TeachResult> result =
      mission.Run(rig.world().route.start_curb_distance, advance, observe);
  EXPECT_TRUE(result) << result.error().message;
  Expected<robot::OmniFrame> last = sim->camera().Capture();
  if (last && last->valid) ++*frames_with_mask;
  return result ? *result : TeachResult{};
}

TEST(PixelRequestsTest, ATeachRunOnRequestedPixelsIsTheRunOnWholeFrames) {
  int partial_whole = 0, partial_requested = 0;
  const TeachResult whole = TeachStraightShort(false, &partial_whole);
  const TeachResult requested = TeachStraightShort(true, &partial_requested);
  EXPECT_EQ(partial_whole, 0);
  EXPECT_EQ(partial_requested, 1);
  ASSERT_GE(whole.map.nodes.size(), 10u) << whole.reason;
  EXPECT_GT(whole.anchor_readings_used, 50);
  EXPECT_EQ(whole.log, requested.log);
  ASSERT_EQ(whole.map.nodes.size(), requested.map.nodes.size());
  for (std::size_t i = 0; i < whole.map.nodes.size(); ++i) {
    EXPECT_EQ(whole.map.nodes[i].position, requested.map.nodes[i].position) << i;
    EXPECT_EQ(whole.map.nodes[i].travelled, requested.map.nodes[i].travelled) << i;
  }
  EXPECT_EQ(whole.anchor_readings_used, requested.anchor_readings_used);
}

}  // namespace
}  // namespace omniguide::mission
