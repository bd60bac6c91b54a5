#include "omniguide/optics/coverage.h"

#include <gtest/gtest.h>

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
  // DESIGN.md: at γ = 45° only a band beside the robot is seen by both mirrors.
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
  const RobotBodyBox body;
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

}  // namespace
}  // namespace omniguide::optics
