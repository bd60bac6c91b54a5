// The alignment checks of §4.3 (Purposes 1–2) on rendered frames of aligned and misaligned
// cameras: a misalignment of 0.5° or 1 mm must show, the design must not.
#include "omniguide/calib/alignment_check.h"

#include <gtest/gtest.h>

#include "omniguide/core/units.h"
#include "omniguide/sim/simulator.h"
#include "omniguide/sim/world.h"
#include "testing/test_support.h"

namespace omniguide::calib {
namespace {

struct Checked {
  AlignmentReport report;
  std::string summary;
};

Checked Check(const optics::AsBuilt& as_built) {
  optics::TwoMirrorCameraConfig config = testing::ThesisCamera().config();
  config.as_built = as_built;
  const optics::TwoMirrorCamera camera = *optics::TwoMirrorCamera::Create(config);
  sim::World world = *sim::LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
  world.follower.enabled = false;
  const std::unique_ptr<sim::Simulator> simulator = *sim::Simulator::Create(world, camera);
  sim::RenderOptions render;
  render.noise = true;
  const cv::Mat frame = simulator->RenderAt(Pose2{0.0, 0.0, 0.0}, 0.0, render);
  const Expected<AlignmentReport> report = CheckAlignment(
      frame, camera.Nominal(), DetectLandmarksExactly(camera, RingRigLandmarks(), 0.5, 9));
  EXPECT_TRUE(report) << report.error().message;
  if (!report) return {};
  const AlignmentReport& r = *report;
  char text[400];
  std::snprintf(text, sizeof(text),
                "lens-rim1 %.2f px (%.2f mm%s), lens-rim2 %.2f px (%.2f mm%s), circle sigmas %.2f "
                "%.2f %.2f px; invariance amplitude %.3f mrad ± %.3f%s: tilt %.2f deg or %.2f mm",
                r.lens_to_rim1_px.norm(), r.rim1_offset_mm, r.rim1_flagged ? ", flagged" : "",
                r.lens_to_rim2_px.norm(), r.rim2_offset_mm, r.rim2_flagged ? ", flagged" : "",
                r.rim1.centre_sigma_px, r.rim2.centre_sigma_px, r.lens.centre_sigma_px,
                1e3 * r.once_per_turn_amplitude, 1e3 * r.amplitude_sigma,
                r.invariance_flagged ? ", flagged" : "", r.implied_tilt_deg, r.implied_lateral_mm);
  return {r, text};
}

TEST(AlignmentCheckTest, TheDesignPassesBothChecks) {
  const Checked c = Check({});
  RecordProperty("design", c.summary);
  std::printf("design: %s\n", c.summary.c_str());
  EXPECT_FALSE(c.report.rim1_flagged);
  EXPECT_FALSE(c.report.rim2_flagged);
  EXPECT_FALSE(c.report.invariance_flagged);
  EXPECT_LT(c.report.rim2_offset_mm, 0.1);
}

TEST(AlignmentCheckTest, HalfADegreeOfTiltOrAMillimetreOfShiftShows) {
  optics::AsBuilt tilted;
  tilted.mirror2.tilt = DegToRad(0.5);
  tilted.mirror2.tilt_azimuth = DegToRad(60.0);
  const Checked tilt = Check(tilted);
  std::printf("mirror2 tilt 0.5 deg: %s\n", tilt.summary.c_str());
  RecordProperty("tilt", tilt.summary);
  EXPECT_TRUE(tilt.report.invariance_flagged);
  EXPECT_NEAR(tilt.report.implied_tilt_deg, 0.5, 0.1);

  optics::AsBuilt shifted2;
  shifted2.mirror2.lateral_offset = {0.0, 0.001};
  const Checked shift2 = Check(shifted2);
  std::printf("mirror2 shift 1 mm: %s\n", shift2.summary.c_str());
  RecordProperty("shift2", shift2.summary);
  // Mirror 2 carries the lens's reflection with it (its rim and the disc stay concentric):
  // the shift shows against Mirror 1's rim and, sized, in the invariance test.
  EXPECT_TRUE(shift2.report.rim1_flagged);
  EXPECT_TRUE(shift2.report.invariance_flagged);
  EXPECT_NEAR(shift2.report.implied_lateral_mm, 1.0, 0.2);

  optics::AsBuilt shifted1;
  shifted1.mirror1.lateral_offset = {0.001, 0.0};
  const Checked shift1 = Check(shifted1);
  std::printf("mirror1 shift 1 mm: %s\n", shift1.summary.c_str());
  RecordProperty("shift1", shift1.summary);
  EXPECT_TRUE(shift1.report.rim1_flagged);
  EXPECT_NEAR(shift1.report.rim1_offset_mm, 1.0, 0.2);
  EXPECT_TRUE(shift1.report.invariance_flagged);

  const Checked built = Check(testing::AsBuiltThesisConfig().as_built);
  std::printf("acceptance camera: %s\n", built.summary.c_str());
  RecordProperty("as_built", built.summary);
  EXPECT_TRUE(built.report.rim1_flagged);
  EXPECT_TRUE(built.report.invariance_flagged);
}

}  // namespace
}  // namespace omniguide::calib
