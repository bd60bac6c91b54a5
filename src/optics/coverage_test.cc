#include "omniguide/optics/coverage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "omniguide/core/units.h"
#include "omniguide/optics/camera_io.h"
#include "testing/test_support.h"

namespace omniguide::optics {
namespace {

CoverageOptions FastOptions() {
  CoverageOptions options;
  options.cell_size = 0.1;  // coarse map; the probes keep their fine step
  return options;
}

TEST(CoverageTest, ShippedMountMeetsTheIssueFigures) {
  const TwoMirrorCamera camera = *LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  const CoverageMap map = *ComputeGroundCoverage(camera, FastOptions());
  EXPECT_LE(map.stereo_from_side_m, 0.85);
  EXPECT_LE(map.stereo_from_ahead_m, 1.5);
  EXPECT_GE(map.lens_height_m, 0.25);
  EXPECT_GT(map.lens_clearance_m, 0.0);  // above the top plate
  EXPECT_GT(map.both_area_m2, 5.0);
}

TEST(CoverageTest, ThesisMountHasNoStereoAhead) {
  // docs/design.md: at γ = 45° only a band beside the robot is seen by both mirrors.
  TwoMirrorCameraConfig config;
  config.mount.tilt = DegToRad(45.0);
  config.mount.position_base = {0.1, 0.0, 0.45};
  const TwoMirrorCamera camera = *TwoMirrorCamera::Create(config);
  const CoverageMap map = *ComputeGroundCoverage(camera, FastOptions());
  EXPECT_FALSE(map.ahead.found);
  EXPECT_TRUE(map.left.found && map.right.found);
  EXPECT_TRUE(std::isinf(map.stereo_from_ahead_m));
}

TEST(CoverageTest, ClassifiesGroundPoints) {
  const TwoMirrorCamera camera = *LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  const robot::Footprint body;
  EXPECT_EQ(ViewOfGroundPoint(camera, body, {0.0, 0.0}), GroundView::kNone);  // under the robot
  EXPECT_EQ(ViewOfGroundPoint(camera, body, {0.0, 1.2}), GroundView::kBoth);
  // Close beside the robot only Mirror 2 sees the ground (Mirror 1's steep part is hidden).
  const GroundView near = ViewOfGroundPoint(camera, body, {0.0, 0.4});
  EXPECT_TRUE(near == GroundView::kMirror2Only || near == GroundView::kNone);
  // Far behind, above the tilted focal planes: nothing.
  EXPECT_EQ(ViewOfGroundPoint(camera, body, {-5.0, 0.0}), GroundView::kNone);
}

TEST(CoverageTest, RangeUncertaintyGrowsWithDistance) {
  const TwoMirrorCamera camera = *LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  const CoverageMap map = *ComputeGroundCoverage(camera, FastOptions());
  // Along the left probe: the sigma at 2 m exceeds that at 1 m.
  const auto sigma_at = [&](double y) {
    const int col = static_cast<int>((map.half_extent - y) / map.cell_size);
    const int row = static_cast<int>(map.half_extent / map.cell_size);
    return map.range_sigma[static_cast<std::size_t>(row) * map.cells_x + col];
  };
  EXPECT_GT(sigma_at(2.0), sigma_at(1.0));
  EXPECT_GT(map.median_range_sigma_m, 0.0);
}

TEST(CoverageTest, RejectsBadOptions) {
  CoverageOptions options;
  options.cell_size = 0.0;
  EXPECT_FALSE(ComputeGroundCoverage(testing::ThesisCamera(), options).has_value());
}

TEST(StereoEnvelopeTest, TheShippedMountSeesTheCorridorAheadInStereo) {
  // Issue 11, item 2: which heights of the person's 2 m corridor ahead the shipped camera sees
  // in both mirrors; docs/obstacles.md tabulates this run.
  const TwoMirrorCamera camera = *LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  StereoEnvelopeOptions options;
  options.distance_step = 0.1;
  options.height_step = 0.02;
  const Expected<StereoEnvelope> envelope = ComputeStereoEnvelope(camera, options);
  ASSERT_TRUE(envelope) << envelope.error().message;
  ASSERT_EQ(envelope->columns.size(), 48u);  // 0.3 … 5.0 m
  double first_ground = std::numeric_limits<double>::infinity();
  for (const StereoEnvelopeColumn& c : envelope->columns) {
    if (c.seen) {
      std::printf("%.1f m: %.2f-%.2f m%s, range sigma %.3f-%.3f m\n", c.distance, c.low, c.high,
                  c.contiguous ? "" : " (gaps)", c.range_sigma_low, c.range_sigma_high);
    }
    if (c.seen && c.low == 0.0 && !std::isfinite(first_ground)) first_ground = c.distance;
    // Each end of the band is in stereo, and just outside it is not (the band is the truth of
    // ViewOfPoint, not an estimate).
    if (!c.seen) continue;
    EXPECT_EQ(ViewOfPoint(camera, options.body, {c.distance, 0.0, c.low}), GroundView::kBoth);
    EXPECT_EQ(ViewOfPoint(camera, options.body, {c.distance, 0.0, c.high}), GroundView::kBoth);
    if (c.high + options.height_step <= options.max_height) {
      EXPECT_NE(ViewOfPoint(camera, options.body, {c.distance, 0.0, c.high + options.height_step}),
                GroundView::kBoth);
    }
    EXPECT_GT(c.range_sigma_low, 0.0);
    EXPECT_GT(c.range_sigma_high, 0.0);
  }
  std::printf("ground in stereo from %.1f m; the whole 2 m from %.1f m\n", first_ground,
              envelope->full_height_from_m);
  // The ground ahead is in stereo from ≈ 1.3 m ("stereo ahead starts ≈ 1.3 m out"),
  // as the ground coverage map says.
  EXPECT_GE(first_ground, 1.0);
  EXPECT_LE(first_ground, 1.5);
  // Both mirrors see only below their focal planes (the rims lie on them), so the band's top
  // stays near the camera's height: an overhanging sign at 1.6 m is not in stereo within 5 m.
  EXPECT_LT(envelope->columns.back().high, 1.6);
  EXPECT_TRUE(std::isinf(envelope->full_height_from_m));
  StereoEnvelopeOptions bad = options;
  bad.max_distance = bad.min_distance;
  EXPECT_FALSE(ComputeStereoEnvelope(camera, bad));
  bad = options;
  bad.height_step = 0.0;
  EXPECT_FALSE(ComputeStereoEnvelope(camera, bad));
}

}  // namespace
}  // namespace omniguide::optics
