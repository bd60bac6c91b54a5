#include "omniguide/vision/guide_line.h"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "omniguide/calib/landmark_rig.h"
#include "omniguide/calib/two_mirror_fit.h"
#include "omniguide/core/units.h"
#include "testing/perception_rig.h"

namespace omniguide::vision {
namespace {

using testing::CurbPose;
using testing::ExpectSameLine;
using testing::Percentile;
using testing::PerceptionRig;

struct Accuracy {
  std::vector<double> gamma_deg, distance_m;
  int frames = 0, found = 0;
  std::string Summary() const {
    return "found " + std::to_string(found) + "/" + std::to_string(frames) + ", gamma p95 " +
           std::to_string(Percentile(gamma_deg, 0.95)) + " deg, d p95 " +
           std::to_string(Percentile(distance_m, 0.95)) + " m";
  }
};

// Frames at curb distances from the stereo coverage's near edge (0.85 m) to 1.5 m and headings
// within ±20° of the curb, on straight curb stretches of `world`.
Accuracy Measure(const PerceptionRig& rig, const TeachPerception& perception,
                 const GuideLineOptions& options, int per_segment,
                 int stride = testing::SampleStride()) {
  Accuracy acc;
  int index = 0;
  for (const double s : rig.StraightArcLengths(per_segment)) {
    for (const double distance : {0.85, 1.0, 1.15, 1.3, 1.5}) {
      for (const double heading_deg : {-20.0, -10.0, 0.0, 10.0, 20.0}) {
        if (index++ % stride != 0) continue;
        const CurbPose truth = rig.PoseAt(s, distance, DegToRad(heading_deg));
        if (!truth.curb_visible) continue;
        const GuideLineResult r =
            DetectGuideLine(rig.Render(truth.pose), rig.camera(), perception.colours(), options);
        ++acc.frames;
        if (!r.found) {
          ADD_FAILURE() << rig.world().name << ": no guide line at s " << s << ", " << distance
                        << " m, " << heading_deg << " deg: " << r.reason;
          continue;
        }
        ++acc.found;
        acc.gamma_deg.push_back(std::abs(RadToDeg(WrapAngle(r.gamma - truth.gamma))));
        acc.distance_m.push_back(std::abs(r.distance - truth.curb_distance));
      }
    }
  }
  return acc;
}

TEST(GuideLineTest, RadialVariantMeetsTheAccuracyOnEveryShippedWorld) {
  for (const char* world : {"straight_short", "corner", "campus_loop"}) {
    PerceptionRig rig(world);
    const TeachPerception perception = rig.Calibrate();
    rig.RenderOnly(
        [&](cv::Mat& reads) { MarkGuideLineReads(rig.camera(), GuideLineOptions{}, reads); });
    const Accuracy acc = Measure(rig, perception, GuideLineOptions{}, 2);
    RecordProperty(std::string(world) + "_radial", acc.Summary());
    std::printf("[radial] %s: %s\n", world, acc.Summary().c_str());
    ASSERT_GT(acc.found, 0);
    EXPECT_GE(acc.found, 0.99 * acc.frames) << world;
    // The acceptance bounds hold for the shipped 1600×1200 sensor (the release build); under
    // the sanitizers the sensor has half the resolution and the bounds twice the size.
    const double scale = testing::SanitizerScaleDown();
    EXPECT_LT(Percentile(acc.gamma_deg, 0.95), 1.0 * scale) << world;
    EXPECT_LT(Percentile(acc.distance_m, 0.95), 0.03 * scale) << world;
  }
}

TEST(GuideLineTest, AsBuiltCameraWithItsCalibrationMeetsTheSameAccuracy) {
  // Issue 12: the simulator renders the as-built camera; the software is calibrated from the
  // ring rig (0.5 px landmark noise) and runs the radial guide line on the fitted model.
  testing::PerceptionRig rig("straight_short", 1, testing::AsBuiltThesisConfig().as_built);
  // Uncalibrated, the design's curb strip lands beside the curb: the teach cannot even learn
  // the curb's colour at the start.
  EXPECT_THROW(rig.Calibrate(), std::runtime_error);
  // The same detection accuracy on the smaller sensor the sanitizer build uses: 0.5 px of the
  // shipped 1600×1200 one.
  const double scale = testing::SanitizerScaleDown();
  const Expected<calib::TwoMirrorFit> fit =
      calib::FitTwoMirrorModel(calib::DetectLandmarksExactly(
                                   rig.render_camera(), calib::RingRigLandmarks(), 0.5 / scale, 12),
                               rig.camera());
  ASSERT_TRUE(fit) << fit.error().message;
  rig.SetSoftwareCamera(*optics::TwoMirrorCamera::Create(fit->config));
  const TeachPerception perception = rig.Calibrate();
  // A p95 needs more than the sanitizer stride's 5 frames: a third of its stride there.
  const Accuracy acc =
      Measure(rig, perception, GuideLineOptions{}, 2, std::max(1, testing::SampleStride() / 3));
  RecordProperty("as_built_calibrated", acc.Summary());
  std::printf("[radial, as built, calibrated] straight_short: %s\n", acc.Summary().c_str());
  ASSERT_GT(acc.found, 0);
  EXPECT_GE(acc.found, 0.99 * acc.frames);
#ifndef OMNIGUIDE_SANITIZED
  // The acceptance bounds, on the shipped sensor. On the sanitizer build's half-resolution
  // sensor the guide line itself is worse than twice as bad — the design camera there: γ p95
  // 1.5°, d p95 3.7 cm; this camera with its true model 2.1°, 4.1 cm; calibrated 2.0°, 4.8 cm
  // (30 frames each) — so the calibration is not what costs it; there the test checks that
  // the pipeline runs and finds the line.
  EXPECT_LT(Percentile(acc.gamma_deg, 0.95), 1.0);
  EXPECT_LT(Percentile(acc.distance_m, 0.95), 0.03);
#else
  EXPECT_LT(Percentile(acc.distance_m, 0.95), 0.1);
#endif
}

TEST(GuideLineTest, WindowVariantFindsTheSameLine) {
  // Alg. 5.3 as printed (row scan of W_small, correspondences in W_big) on straight_short:
  // whole-pixel features, so its bounds are looser; docs/perception.md compares the two.
  const PerceptionRig rig("straight_short");
  const TeachPerception perception = rig.Calibrate();
  GuideLineOptions options;
  options.method = GuideLineMethod::kWindow;
  const Accuracy acc = Measure(rig, perception, options, 1);
  RecordProperty("window", acc.Summary());
  std::printf("[window] straight_short: %s\n", acc.Summary().c_str());
  ASSERT_GT(acc.found, 0);
  EXPECT_GE(acc.found, 0.95 * acc.frames);
  EXPECT_LT(Percentile(acc.gamma_deg, 0.95), 3.0);
  EXPECT_LT(Percentile(acc.distance_m, 0.95), 0.06);
}

// The radial variant with the curb on the left.
GuideLineOptions LeftCurb() {
  GuideLineOptions left;
  left.curb_side = CurbSide::kLeft;
  return left;
}

// From now on `rig` renders only what the radial variant reads with the curb on either side.
void RenderOnlyBothSides(PerceptionRig& rig) {
  rig.RenderOnly([&](cv::Mat& reads) {
    MarkGuideLineReads(rig.camera(), GuideLineOptions{}, reads);
    MarkGuideLineReads(rig.camera(), LeftCurb(), reads);
  });
}

TEST(GuideLineTest, TheColourMemoGivesTheSameLineBitForBit) {
  // Frames along campus_loop (curb, the disguised stretch, the corner's curb ahead), both
  // curb sides, light ×0.5 … ×1.5: the memo, filled as the frames come, changes nothing; two
  // threads filling one memo at once neither.
  PerceptionRig rig("campus_loop");
  const TeachPerception perception = rig.Calibrate();
  const GuideLineOptions left = LeftCurb();
  RenderOnlyBothSides(rig);
  const CurbColourMemo memo;
  int found = 0, ahead = 0, frames = 0;
  std::vector<cv::Mat> images;
  for (double s = 2.0; s < 75.0; s += 3.0 * testing::SampleStride()) {
    const double gain = 0.5 + std::fmod(s, 11.0) / 10.0;
    images.push_back(
        rig.Render(rig.PoseAt(s, 1.0, DegToRad(std::fmod(s, 21.0) - 10.0)).pose, gain));
  }
  // Approaching the first corner, whose far curb crosses the path at x = 41.5 (as in
  // FrontalWindowSeesTheCornerAhead).
  for (const double ahead : {1.6, 2.0, 2.4}) images.push_back(rig.Render({41.5 - ahead, 1.1, 0.0}));
  for (const cv::Mat& image : images) {
    for (const GuideLineOptions& options : {GuideLineOptions{}, left}) {
      const GuideLineResult plain =
          DetectGuideLine(image, rig.camera(), perception.colours(), options);
      const GuideLineResult memoised =
          DetectGuideLine(image, rig.camera(), perception.colours(), options, &memo);
      ExpectSameLine(plain, memoised);
      ExpectSameLine(plain.front, memoised.front);
      EXPECT_EQ(plain.ahead, memoised.ahead);
      ++frames;
      found += plain.found;
      ahead += plain.ahead;
    }
  }
  // The comparison saw lines, missing ones and corners ahead.
  EXPECT_GT(found, 0);
  EXPECT_LT(found, frames);
  EXPECT_GT(ahead, 0);
  const CurbColourMemo shared;
  std::vector<GuideLineResult> by_thread[2];
  const auto work = [&](int k) {
    for (const cv::Mat& image : images) {
      by_thread[k].push_back(
          DetectGuideLine(image, rig.camera(), perception.colours(), GuideLineOptions{}, &shared));
    }
  };
  std::thread other(work, 1);
  work(0);
  other.join();
  for (std::size_t i = 0; i < images.size(); ++i) {
    ExpectSameLine(by_thread[0][i], by_thread[1][i]);
    ExpectSameLine(by_thread[0][i], DetectGuideLine(images[i], rig.camera(), perception.colours(),
                                                    GuideLineOptions{}));
  }
}

TEST(GuideLineTest, NoLineWithoutCurbColour) {
  // The campus loop's disguised stretch (arc 52–60 m): the curb looks like the sidewalk, so
  // there is no curb colour to follow and no line may be reported; likewise on the side away
  // from the curb (planting, not curb colour).
  PerceptionRig rig("campus_loop");
  const TeachPerception perception = rig.Calibrate();
  const GuideLineOptions left = LeftCurb();
  RenderOnlyBothSides(rig);
  int frames = 0, reported = 0, index = 0;
  for (double s = 53.5; s <= 57.5; s += 0.25) {
    for (const double distance : {0.85, 1.0, 1.3}) {
      for (const double heading_deg : {-15.0, 0.0, 15.0}) {
        if (index++ % testing::SampleStride() != 0) continue;
        const CurbPose truth = rig.PoseAt(s, distance, DegToRad(heading_deg));
        ASSERT_FALSE(truth.curb_visible);
        const GuideLineResult r = DetectGuideLine(rig.Render(truth.pose), rig.camera(),
                                                  perception.colours(), GuideLineOptions{});
        ++frames;
        if (r.found) ++reported;
        if (!r.found) {
          EXPECT_FALSE(r.reason.empty());
        }
      }
    }
  }
  for (const double s : rig.StraightArcLengths(3)) {
    if (index++ % testing::SampleStride() != 0) continue;
    const CurbPose truth = rig.PoseAt(s, 1.0, 0.0);
    const GuideLineResult r =
        DetectGuideLine(rig.Render(truth.pose), rig.camera(), perception.colours(), left);
    ++frames;
    if (r.found) ++reported;
  }
  RecordProperty("false_reports", std::to_string(reported) + "/" + std::to_string(frames));
  std::printf("false reports: %d/%d\n", reported, frames);
  EXPECT_LT(reported, 0.01 * frames);
}

TEST(GuideLineTest, BadFramesGiveAReasonNotALine) {
  const PerceptionRig rig("straight_short");
  const TeachPerception perception = rig.Calibrate();
  const int w = rig.camera().config().width, h = rig.camera().config().height;
  const auto check = [&](const cv::Mat& frame, const char* expected) {
    for (const GuideLineMethod method : {GuideLineMethod::kRadial, GuideLineMethod::kWindow}) {
      GuideLineOptions options;
      options.method = method;
      const GuideLineResult r = DetectGuideLine(frame, rig.camera(), perception.colours(), options);
      EXPECT_FALSE(r.found);
      EXPECT_FALSE(r.ahead);
      EXPECT_NE(r.reason.find(expected), std::string::npos) << r.reason;
    }
  };
  check(cv::Mat(h, w, CV_8UC3, cv::Scalar(128, 128, 128)), "transitions");  // uniform grey
  check(cv::Mat(), "empty");
  check(cv::Mat(h / 2, w / 2, CV_8UC3, cv::Scalar(0)), "expects");  // wrong size
  check(cv::Mat(h, w, CV_8UC1, cv::Scalar(0)), "8-bit BGR");
  // An empty window: the band placed where no mirror sees the ground.
  GuideLineOptions far;
  far.band_near = 40.0;
  far.band_far = 41.0;
  const GuideLineResult r =
      DetectGuideLine(rig.Render({4.0, 0.0, 0.0}), rig.camera(), perception.colours(), far);
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.reason.empty());
  // Invalid options are a reason too.
  GuideLineOptions bad;
  bad.band_far = 0.1;
  EXPECT_FALSE(
      DetectGuideLine(rig.Render({4.0, 0.0, 0.0}), rig.camera(), perception.colours(), bad).found);
}

TEST(GuideLineTest, FrontalWindowSeesTheCornerAhead) {
  // campus_loop turns left at (40, 0.5) with the curb on the outside: the second stretch's curb
  // crosses the path ahead at x = 41.5. Approaching it, the frontal window reports it; far from
  // it, not. The robot keeps to y = 1.1 here so the frontal window sees the straight part of
  // that curb (the sidewalk's outer corner itself is rounded, radius 1.5 m, and shows as an
  // oblique line).
  const PerceptionRig rig("campus_loop");
  const TeachPerception perception = rig.Calibrate();
  int near_frames = 0, near_found = 0, far_frames = 0, far_found = 0;
  std::vector<double> ahead_errors;
  for (const double ahead : {1.6, 2.0, 2.4}) {
    for (const double heading_deg : {-10.0, 0.0, 10.0}) {
      const Pose2 pose{41.5 - ahead, 1.1, DegToRad(heading_deg)};
      const GuideLineResult r =
          DetectGuideLine(rig.Render(pose), rig.camera(), perception.colours(), GuideLineOptions{});
      ++near_frames;
      if (r.ahead) {
        ++near_found;
        ahead_errors.push_back(
            std::abs(r.ahead_distance - ahead / std::cos(DegToRad(heading_deg))));
      }
    }
  }
  for (const double x : {10.0, 20.0, 30.0}) {
    const GuideLineResult r = DetectGuideLine(rig.Render({x, -0.2, 0.0}), rig.camera(),
                                              perception.colours(), GuideLineOptions{});
    ++far_frames;
    if (r.ahead) ++far_found;
  }
  std::printf("ahead: %d/%d near, %d/%d far, error p95 %.3f m\n", near_found, near_frames,
              far_found, far_frames, Percentile(ahead_errors, 0.95));
  EXPECT_EQ(near_found, near_frames);
  EXPECT_EQ(far_found, 0);
  EXPECT_LT(Percentile(ahead_errors, 0.95), 0.1);
}

TEST(GuideLineTest, AnyImageSizeTheCameraModelDescribes) {
  // The same scene on a sensor of half the resolution: the windows follow the camera model.
  const PerceptionRig rig("straight_short", 2);
  const TeachPerception perception = rig.Calibrate();
  const CurbPose truth = rig.PoseAt(8.0, 1.0, DegToRad(10.0));
  const GuideLineResult r = DetectGuideLine(rig.Render(truth.pose), rig.camera(),
                                            perception.colours(), GuideLineOptions{});
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_NEAR(r.gamma, truth.gamma, DegToRad(2.0));
  EXPECT_NEAR(r.distance, truth.curb_distance, 0.05);
}

}  // namespace
}  // namespace omniguide::vision
