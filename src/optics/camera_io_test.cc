#include "omniguide/optics/camera_io.h"

#include <gtest/gtest.h>

#include <regex>

#include "omniguide/core/units.h"
#include "testing/test_support.h"

namespace omniguide::optics {
namespace {

const char* const kGood = R"(version: 1
image: {width: 1600, height: 1200}
focal_length_px: 2187.5
principal_point: [799.5, 599.5]
mirror1: {a: 0.0958, b: 0.1154}
mirror2: {a: 0.0241, b: 0.0438}
)";

std::string Replace(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}

// Parses `text` and expects a refusal whose message contains every fragment.
void ExpectRefused(const std::string& text, std::initializer_list<std::string> fragments) {
  const Expected<TwoMirrorCamera> camera = ParseCameraYaml(text, "cam.yaml");
  ASSERT_FALSE(camera.has_value()) << text;
  EXPECT_EQ(camera.error().code, ErrorCode::kInvalidInput);
  for (const std::string& fragment : fragments) {
    EXPECT_NE(camera.error().message.find(fragment), std::string::npos)
        << "message '" << camera.error().message << "' lacks '" << fragment << "'";
  }
}

TEST(CameraIoTest, ReadsTheIssueExample) {
  const Expected<TwoMirrorCamera> camera = ParseCameraYaml(kGood, "cam.yaml");
  ASSERT_TRUE(camera.has_value()) << camera.error().message;
  EXPECT_DOUBLE_EQ(camera->focal_length_px(), 2187.5);
  EXPECT_DOUBLE_EQ(camera->mirror(MirrorId::kMirror2).a(), 0.0241);
  EXPECT_EQ(camera->config().width, 1600);
}

TEST(CameraIoTest, RoundTripsThroughTheWriter) {
  TwoMirrorCameraConfig config;
  config.mirror2.rim_radius = 0.012;
  config.mount.tilt = DegToRad(60.0);
  config.mount.position_base = {0.1, -0.02, 0.6};
  const Expected<TwoMirrorCamera> camera = ParseCameraYaml(ToCameraYaml(config, "test"), "x");
  ASSERT_TRUE(camera.has_value()) << camera.error().message;
  EXPECT_NEAR(*camera->config().mirror2.rim_radius, 0.012, 1e-12);
  EXPECT_NEAR(camera->config().mount.tilt, DegToRad(60.0), 1e-9);
  EXPECT_TRUE(camera->T_base_cam().isApprox(config.mount.T_base_cam(), 1e-9));
}

TEST(CameraIoTest, ShippedCameraLoads) {
  const Expected<TwoMirrorCamera> camera =
      LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  ASSERT_TRUE(camera.has_value()) << camera.error().message;
  EXPECT_NEAR(camera->rim_image_radius_px(MirrorId::kMirror1), 580.0, 1.0);
  EXPECT_NEAR(camera->focal_length_px() * 4e-6, 0.00875, 1e-6);
}

TEST(CameraIoTest, RefusesBadFilesNamingKeyAndLine) {
  ExpectRefused(Replace(kGood, "focal_length_px: 2187.5\n", ""), {"focal_length_px", "missing"});
  ExpectRefused(std::string(kGood) + "colour: red\n", {"colour", "unknown key", "line 7"});
  ExpectRefused(Replace(kGood, "{a: 0.0958,", "{a: 0.0958, c: 1,"), {"mirror1.c", "unknown key"});
  ExpectRefused(Replace(kGood, "2187.5", "big"), {"focal_length_px", "'big' is not a number"});
  ExpectRefused(Replace(kGood, "a: 0.0241", "a: 0"), {"mirror2.a", "> 0"});
  ExpectRefused(Replace(kGood, "b: 0.1154", "b: -0.1"), {"mirror1.b", "> 0"});
  ExpectRefused(Replace(kGood, "2187.5", "nan"), {"focal_length_px", "finite"});
  ExpectRefused(Replace(kGood, "2187.5", ".nan"), {"focal_length_px"});
  ExpectRefused(Replace(kGood, "[799.5, 599.5]", "[1799.5, 599.5]"),
                {"principal_point", "outside"});
  ExpectRefused(Replace(kGood, "[799.5, 599.5]", "[799.5]"), {"principal_point", "2 numbers"});
  ExpectRefused(Replace(kGood, "{a: 0.0241, b: 0.0438}", "{a: 0.07, b: 0.06}"),
                {"mirror2", "outside mirror1"});
  ExpectRefused(Replace(kGood, "version: 1", "version: 3"), {"version", "unsupported"});
  ExpectRefused(Replace(kGood, "width: 1600", "width: 1600.5"), {"image.width", "integer"});
  ExpectRefused("version: 1\nimage: [1, 2\n", {"cam.yaml", "YAML syntax error"});
  ExpectRefused(std::string(kGood) + "mount: {position: [0, 0, 0.5], tilt_deg: 120}\n",
                {"mount.tilt_deg", "[-90, 90]"});
  ExpectRefused(std::string(kGood) + "mount: {position: [0, 0, 0.5], tilt: 1}\n",
                {"mount.tilt", "unknown key"});
}

TEST(CameraIoTest, AsBuiltBlockRoundTripsAndIsChecked) {
  const TwoMirrorCameraConfig config = testing::AsBuiltThesisConfig();
  const Expected<TwoMirrorCamera> camera = ParseCameraYaml(ToCameraYaml(config), "x");
  ASSERT_TRUE(camera.has_value()) << camera.error().message;
  const AsBuilt& built = camera->config().as_built;
  EXPECT_FALSE(camera->is_nominal());
  EXPECT_NEAR((built.principal_point_offset - config.as_built.principal_point_offset).norm(), 0.0,
              1e-9);
  EXPECT_NEAR(built.focal_length_error, 0.01, 1e-12);
  EXPECT_NEAR(built.mirror1.axial_offset, 0.002, 1e-12);
  EXPECT_NEAR(built.mirror2.tilt, config.as_built.mirror2.tilt, 1e-12);
  EXPECT_NEAR(built.mirror2.tilt_azimuth, config.as_built.mirror2.tilt_azimuth, 1e-12);
  EXPECT_NEAR((built.mirror2.lateral_offset - config.as_built.mirror2.lateral_offset).norm(), 0.0,
              1e-12);
  // The design writes no block; missing keys inside one are zero.
  EXPECT_EQ(ToCameraYaml(TwoMirrorCameraConfig{}).find("as_built"), std::string::npos);
  const Expected<TwoMirrorCamera> partial =
      ParseCameraYaml(std::string(kGood) + "as_built: {mirror2: {tilt_deg: 0.5}}\n", "cam.yaml");
  ASSERT_TRUE(partial.has_value()) << partial.error().message;
  EXPECT_NEAR(partial->config().as_built.mirror2.tilt, DegToRad(0.5), 1e-12);
  EXPECT_EQ(partial->focal_length_px(), 2187.5);
  ExpectRefused(std::string(kGood) + "as_built: {mirror2: {tilt_deg: 7}}\n",
                {"as_built.mirror2.tilt_deg", "[0, 5]"});
  ExpectRefused(std::string(kGood) + "as_built: {mirror2: {tilt: 1}}\n",
                {"as_built.mirror2.tilt", "unknown key"});
  ExpectRefused(std::string(kGood) + "as_built: {focal_length_error: .nan}\n",
                {"as_built.focal_length_error"});
  ExpectRefused(std::string(kGood) + "as_built: {mirror2: {lateral_offset: [0.01, 0]}}\n",
                {"cam.yaml", "as_built.mirror2.lateral_offset", "rim radius"});
  ExpectRefused(std::string(kGood) + "as_built: {principal_point_offset_px: [5]}\n",
                {"as_built.principal_point_offset_px", "2 numbers"});
}

TEST(CameraIoTest, ShippedAsBuiltExampleIsTheAcceptanceCamera) {
  const Expected<TwoMirrorCamera> camera =
      LoadCameraYaml(testing::SourcePath("config/as_built_camera.yaml"));
  ASSERT_TRUE(camera.has_value()) << camera.error().message;
  const TwoMirrorCamera expected = testing::AsBuiltThesisCamera();
  EXPECT_NEAR(camera->focal_length_px(), expected.focal_length_px(), 1e-9);
  EXPECT_NEAR((camera->principal_point() - expected.principal_point()).norm(), 0.0, 1e-9);
  for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
    EXPECT_TRUE(camera->T_cam_mirror(id).isApprox(expected.T_cam_mirror(id), 1e-12));
  }
}

TEST(CameraIoTest, MissingFileIsAnIoError) {
  const Expected<TwoMirrorCamera> camera = LoadCameraYaml("/nonexistent/cam.yaml");
  ASSERT_FALSE(camera.has_value());
  EXPECT_EQ(camera.error().code, ErrorCode::kIo);
  EXPECT_NE(camera.error().message.find("/nonexistent/cam.yaml"), std::string::npos);
}

}  // namespace
}  // namespace omniguide::optics
