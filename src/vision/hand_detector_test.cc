#include "omniguide/vision/hand_detector.h"

#include <gtest/gtest.h>

#include <map>
#include <random>

#include "omniguide/core/hash.h"

#include "omniguide/core/units.h"
#include "testing/perception_rig.h"

namespace omniguide::vision {
namespace {

using testing::PerceptionRig;

TEST(HandDetectorTest, EllipseFitRecoversKnownAxes) {
  // Eq. 5.17 on the boundary of an axis-aligned ellipse returns its semi-axes exactly.
  std::vector<cv::Point2d> boundary;
  for (int k = 0; k < 360; ++k) {
    const double t = DegToRad(k);
    boundary.emplace_back(0.03 * std::cos(t), 0.05 * std::sin(t));
  }
  const auto [a, b] = FitAxisAlignedEllipse(boundary);
  EXPECT_NEAR(a, 0.03, 1e-12);
  EXPECT_NEAR(b, 0.05, 1e-12);
  // All points on one line: degenerate, NaN rather than a made-up ellipse.
  const auto [a0, b0] = FitAxisAlignedEllipse({{0.0, 0.01}, {0.0, 0.02}, {0.0, -0.03}});
  EXPECT_TRUE(std::isnan(a0) || std::isnan(b0));
}

TEST(HandDetectorTest, DynamicThresholdFollowsEq520) {
  // Alg. 5.8: threY' = threY + (Y_in − Y_base)/Y_base · threY. A frame 20 % darker than the
  // base lowers the threshold by 20 %.
  const PerceptionRig rig("straight_short", 2);
  HandDetector detector = *HandDetector::Create(rig.camera(), HandDetectorOptions{});
  const cv::Mat base = rig.Render({2.0, 0.0, 0.0});
  ASSERT_TRUE(detector.SetBase(base));
  cv::Mat darker;
  base.convertTo(darker, -1, 0.8);
  const HandDetection d = detector.Detect(darker);
  const double expected =
      detector.options().luminance_threshold *
      (1.0 + (d.luminance - detector.base_luminance()) / detector.base_luminance());
  EXPECT_NEAR(d.luminance_threshold, expected, 1e-9);
  EXPECT_NEAR(d.luminance / detector.base_luminance(), 0.8, 0.01);
  // A wrong-size frame is no hand, with a note.
  const HandDetection wrong = detector.Detect(cv::Mat(10, 10, CV_8UC3, cv::Scalar(0)));
  EXPECT_EQ(wrong.sighting, HandSighting::kNone);
  EXPECT_FALSE(wrong.note.empty());
}

TEST(HandDetectorTest, RegionsFollowTheCameraModel) {
  // Each region is a sector of Mirror 1's image around its azimuth: UP is above the centre.
  const PerceptionRig rig("straight_short");
  const HandDetector detector = *HandDetector::Create(rig.camera(), HandDetectorOptions{});
  const Eigen::Vector2d c = rig.camera().principal_point();
  const double r2 = rig.camera().rim_image_radius_px(optics::MirrorId::kMirror2);
  const double r1 = rig.camera().rim_image_radius_px(optics::MirrorId::kMirror1);
  for (int k = 0; k < kEnclosureRegionCount; ++k) {
    const auto region = static_cast<EnclosureRegion>(k);
    const double azimuth = HandDetector::RegionAzimuth(region);
    ASSERT_GT(detector.region_pixels(region).size(), 100u);
    for (const cv::Point& p : detector.region_pixels(region)) {
      const double r = std::hypot(p.x - c.x(), p.y - c.y());
      EXPECT_GT(r, r2);
      EXPECT_LE(r, r1);
      EXPECT_LE(std::abs(WrapAngle(std::atan2(p.x - c.x(), p.y - c.y()) - azimuth)),
                detector.options().region_half_width + 1e-9);
    }
  }
}

// The acceptance set: every region, LEFT+RIGHT, no hand, and skin-coloured distractors (a
// bystander's arm 0.4–1.5 m away), at random poses on the three shipped worlds and light
// from ×0.6 to ×1.4 with the exposure left alone (Alg. 5.8 must cope).
TEST(HandDetectorTest, PrecisionAndRecallPerRegion) {
  const std::vector<std::pair<HandSighting, std::vector<sim::HandRegion>>> classes = {
      {HandSighting::kUp, {sim::HandRegion::kUp}},
      {HandSighting::kDown, {sim::HandRegion::kDown}},
      {HandSighting::kLeft, {sim::HandRegion::kLeft}},
      {HandSighting::kRight, {sim::HandRegion::kRight}},
      {HandSighting::kLeftRight, {sim::HandRegion::kLeftRight}},
      {HandSighting::kNone, {}},
      {HandSighting::kNone, {}},  // with a distractor
  };
  const int per_class = 75;  // 7 × 75 = 525 frames
  std::map<HandSighting, int> truth_count, said_count, correct;
  int frames = 0, index = 0;
  std::mt19937_64 rng(5401);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const char* world : {"straight_short", "corner", "campus_loop"}) {
    PerceptionRig rig(world);
    HandDetector detector = *HandDetector::Create(rig.camera(), HandDetectorOptions{});
    ASSERT_TRUE(detector.SetBase(rig.Render({0.0, 0.0, 0.0})));
    // The frames tested: only the pixels the detector reads.
    rig.RenderOnly([&](cv::Mat& reads) { detector.MarkReads(reads); });
    for (std::size_t c = 0; c < classes.size(); ++c) {
      for (int i = 0; i < per_class / 3 + (c % 3 == 0 ? 1 : 0); ++i) {
        const double s = 2.0 + unit(rng) * 10.0, d = 0.8 + unit(rng) * 0.8;
        const double heading = DegToRad(-20.0 + 40.0 * unit(rng));
        const double gain = 0.6 + 0.8 * unit(rng);
        std::vector<sim::Sphere> extra;
        if (c == 6) {
          // A bystander's arm: a chain of skin spheres at elbow height, beside the robot.
          const double azimuth = 2.0 * kPi * unit(rng), range = 0.4 + 1.1 * unit(rng);
          const double z = 0.7 + 0.5 * unit(rng);
          const testing::CurbPose p0 = rig.PoseAt(s, d, heading);
          for (int k = 0; k < 5; ++k) {
            const double rr = range + 0.06 * k;
            extra.push_back({Eigen::Vector3f(p0.pose.x + rr * std::cos(azimuth),
                                             p0.pose.y + rr * std::sin(azimuth), z - 0.05 * k),
                             0.04f});
          }
        }
        if (index++ % testing::SampleStride() != 0) continue;
        const testing::CurbPose p = rig.PoseAt(s, d, heading);
        const cv::Mat frame =
            rig.RenderWithHands(p.pose, classes[c].second, extra, gain, HashMix(index));
        const HandDetection det = detector.Detect(frame);
        const HandSighting truth = classes[c].first;
        ++frames;
        ++truth_count[truth];
        ++said_count[det.sighting];
        if (det.sighting == truth) {
          ++correct[truth];
        } else {
          std::printf("%s class %zu: said %s (", world, c, ToString(det.sighting));
          for (const RegionDetection& r : det.regions)
            std::printf("%s: %s; ", ToString(r.region), r.hand ? "hand" : r.reason.c_str());
          std::printf(")\n");
        }
      }
    }
  }
  std::printf("hand frames: %d\n", frames);
  if (testing::SampleStride() == 1) {
    EXPECT_GE(frames, 500);
  }
  for (const HandSighting s : {HandSighting::kUp, HandSighting::kDown, HandSighting::kLeft,
                               HandSighting::kRight, HandSighting::kLeftRight}) {
    const double precision = said_count[s] ? static_cast<double>(correct[s]) / said_count[s] : 1.0;
    const double recall = static_cast<double>(correct[s]) / std::max(1, truth_count[s]);
    std::printf("%-10s precision %.3f (%d/%d)  recall %.3f (%d/%d)\n", ToString(s), precision,
                correct[s], said_count[s], recall, correct[s], truth_count[s]);
    RecordProperty(std::string(ToString(s)) + "_precision", std::to_string(precision));
    RecordProperty(std::string(ToString(s)) + "_recall", std::to_string(recall));
    EXPECT_GE(precision, 0.99) << ToString(s);
    EXPECT_GE(recall, 0.95) << ToString(s);
  }
  // No hand, with or without a distractor: said "none".
  EXPECT_GE(correct[HandSighting::kNone], 0.99 * truth_count[HandSighting::kNone]);
}

TEST(HandDetectorTest, HeldHandsDecodeAsTable52) {
  // A user's sequence, frame by frame (hands held for several frames, let go in between):
  // UP, UP, UP, LEFT, DOWN, LEFT+RIGHT → stop and end guide line (C = 1), stop (C = 2,
  // the confirmation of ERRATA 17), go forward (C = 3), turn left, resume, finish.
  const PerceptionRig rig("straight_short", 2);
  HandDetector detector = *HandDetector::Create(rig.camera(), HandDetectorOptions{});
  ASSERT_TRUE(detector.SetBase(rig.Render({0.0, 0.0, 0.0})));
  const std::vector<std::vector<sim::HandRegion>> held = {
      {sim::HandRegion::kUp},   {sim::HandRegion::kUp},   {sim::HandRegion::kUp},
      {sim::HandRegion::kLeft}, {sim::HandRegion::kDown}, {sim::HandRegion::kLeftRight}};
  HandCommandDecoder decoder;
  std::vector<CommandEvent> events;
  std::uint64_t key = 1;
  const Pose2 pose{3.0, 0.0, 0.0};
  for (const auto& regions : held) {
    for (int f = 0; f < 5; ++f) {
      const HandDetection d =
          detector.Detect(rig.RenderWithHands(pose, regions, {}, 1.0, HashMix(++key)));
      if (auto e = decoder.Update(d.sighting)) events.push_back(*e);
    }
    for (int f = 0; f < 3; ++f) {
      const HandDetection d =
          detector.Detect(rig.RenderWithHands(pose, {}, {}, 1.0, HashMix(++key)));
      if (auto e = decoder.Update(d.sighting)) events.push_back(*e);
    }
  }
  ASSERT_EQ(events.size(), 6u);
  EXPECT_EQ(events[0].command, GuidanceCommand::kStopAndEndGuideLine);
  EXPECT_EQ(events[1].command, GuidanceCommand::kStop);
  EXPECT_TRUE(events[1].confirmation);
  EXPECT_EQ(events[2].command, GuidanceCommand::kGoForward);
  EXPECT_EQ(events[3].command, GuidanceCommand::kTurnLeft);
  EXPECT_EQ(events[4].command, GuidanceCommand::kResumeGuideLine);
  EXPECT_EQ(events[5].command, GuidanceCommand::kFinishLearning);
}

}  // namespace
}  // namespace omniguide::vision
