#include "omniguide/app/cli.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "omniguide/core/text_io.h"
#include "omniguide/optics/camera_io.h"
#include "testing/cli_runner.h"
#include "testing/test_support.h"

namespace omniguide::app {
namespace {

using Result = testing::CliResult;
using testing::RunVerb;

std::string FormatExact(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

const std::string kCamera = testing::SourcePath("config/thesis_camera.yaml");

TEST(CliTest, DesignJsonMatchesTable31) {
  const Result r =
      RunVerb({"design", "--focal", "0.006", "--rim-image-radius", "0.0015916", "--radius-ratio",
               "0.5", "--mirror2-rim", "0.013263", "--baseline", "0.20", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["mirror2"]["a"].get<double>() * 100, 2.41, 0.01);
  EXPECT_NEAR(j["mirror2"]["b"].get<double>() * 100, 4.38, 0.01);
  EXPECT_NEAR(j["mirror2"]["c"].get<double>() * 100, 5.00, 0.005);
  EXPECT_NEAR(j["mirror1"]["c"].get<double>() * 100, 15.00, 0.005);
  EXPECT_NEAR(j["mirror1"]["a"].get<double>() * 100, 9.68, 0.015 * 9.68);
  EXPECT_NEAR(j["mirror1"]["b"].get<double>() * 100, 11.46, 0.015 * 11.46);
}

TEST(CliTest, DesignTableAndCameraOut) {
  const Result table = RunVerb({"design"});
  ASSERT_EQ(table.code, 0);
  EXPECT_NE(table.out.find("Mirror 1"), std::string::npos);
  EXPECT_NE(table.out.find("transposed"), std::string::npos);
  const std::string path =
      (std::filesystem::temp_directory_path() / "omniguide_cli_test_camera.yaml").string();
  const Result written =
      RunVerb({"design", "--focal", "0.00875", "--rim-image-radius", "0.00232", "--camera-out",
               path, "--pixel-pitch", "4e-6", "--image", "1600x1200"});
  ASSERT_EQ(written.code, 0) << written.err;
  const Expected<optics::TwoMirrorCamera> camera = optics::LoadCameraYaml(path);
  ASSERT_TRUE(camera.has_value()) << camera.error().message;
  EXPECT_NEAR(camera->rim_image_radius_px(optics::MirrorId::kMirror1), 580.0, 0.5);
  std::filesystem::remove(path);
  EXPECT_EQ(RunVerb({"design", "--camera-out", path, "--image", "big"}).code, 2);
}

TEST(CliTest, ProjectTriangulateRoundTripThroughTheVerbs) {
  const optics::TwoMirrorCamera camera = *optics::LoadCameraYaml(kCamera);
  const std::vector<Eigen::Vector3d> points = testing::RandomStereoPoints(camera, 10000, 4242);
  std::string input = "X,Y,Z\n";
  for (const Eigen::Vector3d& p : points) {
    input += FormatExact(p.x()) + "," + FormatExact(p.y()) + "," + FormatExact(p.z()) + "\n";
  }
  const Result closed = RunVerb({"project", "--camera", kCamera}, input);
  ASSERT_EQ(closed.code, 0) << closed.err;
  const Result exact = RunVerb({"project", "--camera", kCamera, "--method", "exact"}, input);
  ASSERT_EQ(exact.code, 0) << exact.err;
  std::istringstream closed_rows(closed.out), exact_rows(exact.out);
  CsvReadOptions csv;
  csv.columns = 4;
  const CsvTable a = *ReadNumericCsv(closed_rows, "closed", csv);
  const CsvTable b = *ReadNumericCsv(exact_rows, "exact", csv);
  ASSERT_EQ(a.rows.size(), points.size());
  double worst_px = 0.0;
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    for (int k = 0; k < 4; ++k)
      worst_px = std::max(worst_px, std::abs(a.rows[i][k] - b.rows[i][k]));
  }
  EXPECT_LT(worst_px, 1e-6);

  // The verb's pixels agree with OpenCV's unified model for each mirror (docs/camera.md).
  double worst_omnidir_px = 0.0;
  for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
    const std::vector<Eigen::Vector2d> image = testing::ProjectWithOmnidir(camera, id, points);
    const int column = id == optics::MirrorId::kMirror1 ? 0 : 2;
    for (std::size_t i = 0; i < points.size(); ++i) {
      worst_omnidir_px = std::max({worst_omnidir_px, std::abs(a.rows[i][column] - image[i].x()),
                                   std::abs(a.rows[i][column + 1] - image[i].y())});
    }
  }
  EXPECT_LT(worst_omnidir_px, 1e-6);

  const Result back = RunVerb({"triangulate", "--camera", kCamera}, closed.out);
  ASSERT_EQ(back.code, 0) << back.err;
  std::istringstream back_rows(back.out);
  csv.columns = 3;
  const CsvTable xyz = *ReadNumericCsv(back_rows, "xyz", csv);
  ASSERT_EQ(xyz.rows.size(), points.size());
  double worst_relative = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d q(xyz.rows[i][0], xyz.rows[i][1], xyz.rows[i][2]);
    worst_relative = std::max(worst_relative, (q - points[i]).norm() / points[i].norm());
  }
  EXPECT_LT(worst_relative, 1e-9);
}

TEST(CliTest, TriangulateWithSigma) {
  const Result r = RunVerb({"triangulate", "--camera", kCamera, "--pixel-sigma", "0.5"},
                           "u1,v1,u2,v2\n799.5,1100,799.5,840\n");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("X,Y,Z,sigma\n", 0), 0u) << r.out;
  EXPECT_EQ(RunVerb({"triangulate", "--camera", kCamera, "--pixel-sigma", "-1"}, "").code, 2);
}

TEST(CliTest, BadInputExitsTwoWithAMessage) {
  Result r = RunVerb({"project", "--camera", kCamera}, "1,2,3\n1,2\n");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("stdin:2"), std::string::npos) << r.err;
  r = RunVerb({"project", "--camera", kCamera}, "1,2,nan\n");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("finite"), std::string::npos) << r.err;
  r = RunVerb({"design", "--bogus"});
  EXPECT_EQ(r.code, 2);
  r = RunVerb({"design", "--radius-ratio", "abc"});
  EXPECT_EQ(r.code, 2);
  r = RunVerb({});
  EXPECT_EQ(r.code, 2);
  r = RunVerb({"desing"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown verb 'desing'"), std::string::npos) << r.err;
  r = RunVerb({"project", "--camera", "/nonexistent.yaml"});
  EXPECT_EQ(r.code, 2);
  const std::string bad =
      (std::filesystem::temp_directory_path() / "omniguide_bad_cam.yaml").string();
  ASSERT_TRUE(WriteFileAtomically(bad, "version: 1\nimage: {width: 10}\n").ok());
  r = RunVerb({"coverage", "--camera", bad});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
  std::filesystem::remove(bad);
}

TEST(CliTest, HelpAndVersion) {
  Result r = RunVerb({"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("design"), std::string::npos);
  EXPECT_NE(r.out.find("coverage"), std::string::npos);
  r = RunVerb({"coverage", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--out"), std::string::npos);
}

TEST(CliTest, CalibrateOdometerJson) {
  const Result r = RunVerb({"calibrate-odometer", "--data",
                            testing::SourcePath("data/thesis/odometer_table_4_1.csv"), "--degree",
                            "2", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const std::vector<double> a = j["coefficients"].get<std::vector<double>>();
  ASSERT_EQ(a.size(), 3u);
  EXPECT_NEAR(a[0], -0.400, 0.002);
  EXPECT_NEAR(a[1], 9.589e-3, 0.005 * 9.589e-3);
  EXPECT_NEAR(a[2], 4.090e-5, 0.005 * 4.090e-5);
  EXPECT_GT(j["rms_residual"].get<double>(), 0.0);
}

TEST(CliTest, CoverageJsonAndPicture) {
  const std::string png = (std::filesystem::temp_directory_path() / "omniguide_cov.png").string();
  const Result r =
      RunVerb({"coverage", "--camera", kCamera, "--json", "--cell", "0.1", "--out", png});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_LE(j["stereo_from_side_m"].get<double>(), 0.85);
  EXPECT_LE(j["stereo_from_ahead_m"].get<double>(), 1.5);
  EXPECT_GE(j["lens_height_m"].get<double>(), 0.25);
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  std::filesystem::remove(png);
}

TEST(CliTest, RenderAndSonar) {
  const std::string world = testing::SourcePath("config/worlds/straight_short.yaml");
  const std::string png =
      (std::filesystem::temp_directory_path() / "omniguide_render.png").string();
  Result r =
      RunVerb({"render", "--world", world, "--camera", kCamera, "--pose", "1,0,5", "--out", png});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
  std::filesystem::remove(png);
  r = RunVerb(
      {"sonar", "--world", world, "--camera", kCamera, "--pose", "0,0,0", "--time", "1", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["ranges"].size(), 16u);
  ASSERT_EQ(j["stamps"].size(), 16u);
  // Same seed, same readings; another seed, other noise.
  const Result again = RunVerb(
      {"sonar", "--world", world, "--camera", kCamera, "--pose", "0,0,0", "--time", "1", "--json"});
  EXPECT_EQ(again.out, r.out);
  const Result other = RunVerb({"sonar", "--world", world, "--camera", kCamera, "--pose", "0,0,0",
                                "--time", "1", "--seed", "9", "--json"});
  EXPECT_NE(other.out, r.out);
  EXPECT_EQ(RunVerb({"sonar", "--world", world, "--pose", "0,0"}).code, 2);
  EXPECT_EQ(RunVerb({"render", "--world", world, "--pose", "0,0,0", "--out", "x.bmp"}).code, 2);
}

TEST(CliTest, BadWorldFilesExitTwoNamingKeyAndReason) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "omniguide_bad_world.yaml").string();
  const std::string route =
      "version: 1\nroute: {centerline: [[-2, 0.5], [20, 0.5]], width: 3.0, start_curb_distance: "
      "1.0}\n";
  const std::pair<std::string, std::string> cases[] = {
      {route + "weather: rain\n", "unknown key"},
      {route + "obstacles:\n  - {type: box, position: [3, 0], size: [1, -1, 1]}\n",
       "obstacles[0].size"},
      {"version: 1\nroute: {centerline: [[0, 0.5]], width: 3.0, start_curb_distance: 1.0}\n",
       "two points"},
      {route + "obstacles:\n  - {type: box, position: [3, 0, 1], size: [1, 1, 1]}\n",
       "off the ground"},
      {route + "curb: {height: 1O}\n", "curb.height"}};
  for (const auto& [text, fragment] : cases) {
    ASSERT_TRUE(WriteFileAtomically(path, text).ok());
    const Result r = RunVerb({"sonar", "--world", path, "--camera", kCamera});
    EXPECT_EQ(r.code, 2) << text;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
  }
  std::filesystem::remove(path);
}

TEST(CliTest, DesignPreviewAndProfile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "omniguide_design_out";
  std::filesystem::remove_all(dir);
  const Result r =
      RunVerb({"design", "--focal", "0.00875", "--rim-image-radius", "0.00232", "--preview",
               (dir / "preview").string(), "--profile", (dir / "profile").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* name : {"perspective", "mirror1", "mirror2", "composite"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "preview" / (std::string(name) + ".png"))) << name;
  }
  for (const char* name :
       {"mirror1.stl", "mirror2.stl", "mirror1_profile.csv", "mirror2_profile.csv"}) {
    EXPECT_GT(std::filesystem::file_size(dir / "profile" / name), 100u) << name;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace omniguide::app
