// Each mirror exported as an OpenCV omnidir (Mei) camera.
#include "omniguide/calib/mei_export.h"

#include <gtest/gtest.h>

#include "testing/test_support.h"

namespace omniguide::calib {
namespace {

using optics::MirrorId;

TEST(MeiExportTest, TheDesignIsExactlyAUnifiedCamera) {
  // Aligned, each mirror is Mei's model with no distortion (TwoMirrorCamera::Unified), and
  // cv::omnidir::projectPoints with the exported parameters reproduces the exact model.
  const optics::TwoMirrorCamera design = testing::ThesisCamera();
  for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
    const Expected<MeiExport> mei = ExportMei(design, id);
    ASSERT_TRUE(mei) << mei.error().message;
    const optics::UnifiedModel unified = design.Unified(id);
    EXPECT_NEAR(mei->intrinsics.xi, unified.xi, 1e-6);
    EXPECT_NEAR(mei->intrinsics.fx, unified.gamma, 1e-3);
    EXPECT_NEAR(mei->intrinsics.k1, 0.0, 1e-6);
    EXPECT_LT(mei->opencv_max_px, 1e-4);
    EXPECT_GT(mei->points, 500);
  }
}

TEST(MeiExportTest, AsBuiltMirrorsAreCloseToAMeiCamera) {
  const optics::TwoMirrorCamera built = testing::AsBuiltThesisCamera();
  for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
    const Expected<MeiExport> mei = ExportMei(built, id);
    ASSERT_TRUE(mei) << mei.error().message;
    const std::string name = id == MirrorId::kMirror1 ? "mirror1" : "mirror2";
    RecordProperty(name + "_opencv_rms_px", std::to_string(mei->opencv_rms_px));
    RecordProperty(name + "_opencv_max_px", std::to_string(mei->opencv_max_px));
    std::printf("%s: Mei fit rms %.4f px, max %.4f px; cv::omnidir rms %.4f max %.4f px\n",
                name.c_str(), mei->rms_px, mei->max_px, mei->opencv_rms_px, mei->opencv_max_px);
    // OpenCV's projection agrees with ours on the same parameters…
    EXPECT_NEAR(mei->opencv_rms_px, mei->rms_px, 1e-6);
    // …and the slightly non-central view is within a tenth of a pixel of a Mei camera.
    EXPECT_LT(mei->opencv_max_px, 0.1);
  }
}

}  // namespace
}  // namespace omniguide::calib
