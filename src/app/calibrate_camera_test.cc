// `omniguide calibrate-camera` and calibration.yaml end to end.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>

#include "omniguide/app/cli.h"
#include "omniguide/calib/calibration_io.h"
#include "omniguide/core/text_io.h"
#include "testing/cli_runner.h"
#include "testing/test_support.h"

namespace omniguide::app {
namespace {

using Result = testing::CliResult;
using testing::RunVerb;

std::string TempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("omniguide_calib_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

const std::string kAsBuilt = testing::SourcePath("config/as_built_camera.yaml");

TEST(CalibrateCameraCliTest, DefaultRunIsTheTable44CaseWithItsFigures) {
  const std::string dir = TempDir("default");
  const Result r = RunVerb({"calibrate-camera", "--json", "--report", dir + "/report", "--out",
                            dir + "/calibration.yaml", "--trials", "5"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "model");
  EXPECT_EQ(j["points_used"]["mirror1"], 26);
  EXPECT_EQ(j["points_used"]["mirror2"], 26);
  EXPECT_EQ(j["holdout"]["rig"], "table44");
  EXPECT_GT(j["mean_3d_error_m"].get<double>(),
            j["noise_floor"]["mean_3d_error_m"].get<double>() * 0.9);
  EXPECT_LT(j["mean_3d_error_m"].get<double>(), 0.03);
  EXPECT_GE(j["max_3d_error_m"].get<double>(), j["mean_3d_error_m"].get<double>());
  for (const char* file : {"landmarks.csv", "residuals.png", "elevation.png", "f_r.png",
                           "invariance.csv", "omnidir_mirror1.yml", "omnidir_mirror2.yml"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/report/" + file)) << file;
  }
  // The Mei export loads in OpenCV as cv::omnidir's own results do.
  cv::FileStorage mei(dir + "/report/omnidir_mirror2.yml", cv::FileStorage::READ);
  ASSERT_TRUE(mei.isOpened());
  cv::Mat K;
  double xi = 0.0;
  mei["camera_matrix"] >> K;
  mei["xi"] >> xi;
  ASSERT_EQ(K.rows, 3);
  EXPECT_NEAR(xi, j["mei_export"]["mirror2"]["xi"].get<double>(), 1e-9);
  EXPECT_NEAR(K.at<double>(0, 0), j["mei_export"]["mirror2"]["fx"].get<double>(), 1e-6);
  EXPECT_LT(j["mei_export"]["mirror2"]["opencv_vs_model_max_px"].get<double>(), 0.1);
  std::ifstream csv(dir + "/report/landmarks.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "x_m,y_m,z_m,est_x_m,est_y_m,est_z_m,err_x_pct,err_y_pct,err_z_pct,err_3d_m");
  const Expected<calib::CameraCalibration> saved =
      calib::LoadCalibrationYaml(dir + "/calibration.yaml");
  ASSERT_TRUE(saved) << saved.error().message;
  EXPECT_EQ(saved->method, calib::CalibrationMethod::kModel);
  EXPECT_TRUE(saved->model_sigma);
}

TEST(CalibrateCameraCliTest, AsBuiltRingCalibrationRecoversTheCameraAndPerceiveUsesIt) {
  const std::string dir = TempDir("asbuilt");
  const std::string out = dir + "/calibration.yaml";
  const Result r = RunVerb({"calibrate-camera", "--camera", kAsBuilt, "--rig", "ring", "--json",
                            "--out", out, "--trials", "5"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["parameters_within_2_sigma"].get<int>(), 12);
  EXPECT_LT(j["chi2_to_truth"].get<double>(), 27.7);  // χ²(13) at 99 %
  EXPECT_LT(j["ratio_to_noise_floor"].get<double>(), 1.2);
  EXPECT_GT(j["uncalibrated"]["mean_3d_error_m"].get<double>(), 0.2);
  // The calibrated camera round-trips through the file to within its printed digits.
  const Expected<calib::CameraCalibration> saved = calib::LoadCalibrationYaml(out);
  ASSERT_TRUE(saved) << saved.error().message;
  const Expected<optics::TwoMirrorCamera> applied =
      calib::ApplyCalibration(testing::ThesisCamera(), *saved, out);
  ASSERT_TRUE(applied) << applied.error().message;
  EXPECT_NEAR(applied->focal_length_px(), j["parameters"][0]["value"].get<double>(), 1e-6);
  // Without the calibration the design cannot even train the curb colour on this camera; with
  // it the teach perception runs.
  const std::vector<std::string> perceive = {
      "perceive", "--world", testing::SourcePath("config/worlds/straight_short.yaml"),
      "--camera", kAsBuilt,  "--pose",
      "3,0,0",    "--json"};
  const Result uncalibrated = RunVerb(perceive);
  EXPECT_EQ(uncalibrated.code, 2);
  std::vector<std::string> with = perceive;
  with.insert(with.end(), {"--calibration", out});
  const Result calibrated = RunVerb(with);
  ASSERT_EQ(calibrated.code, 0) << calibrated.err;
  EXPECT_TRUE(nlohmann::json::parse(calibrated.out)["guide_line"]["found"].get<bool>());
}

TEST(CalibrateCameraCliTest, MarkersFoundInARenderedRigCalibrateToTheNoiseFloor) {
  const std::string dir = TempDir("detect");
  const Result r = RunVerb({"calibrate-camera", "--camera", kAsBuilt, "--rig", "ring", "--detect",
                            "--json", "--trials", "5", "--report", dir});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["detection"]["source"], "rendered");
  EXPECT_GT(j["detection"]["matched"]["mirror1"].get<int>(), 150);
  EXPECT_GT(j["detection"]["matched"]["mirror2"].get<int>(), 130);
  // The built camera moves Mirror 2's image ≈ 22 px (1 mm across) and the whole image 5 px.
  EXPECT_NEAR(j["detection"]["image_shift_px"]["mirror2"][1].get<double>(), 21.3, 2.0);
  EXPECT_LT(j["rms_reprojection_px"]["mirror2"].get<double>(), 0.3);
  EXPECT_LT(j["ratio_to_noise_floor"].get<double>(), 1.2);
  ASSERT_TRUE(std::filesystem::exists(dir + "/rig.png"));
  // The same frame from disk: no truth to compare with, the landmarks' own positions instead,
  // and the alignment checks on the rig's frame itself.
  const Result disk = RunVerb({"calibrate-camera", "--camera", kAsBuilt, "--rig", "ring",
                               "--rig-image", dir + "/rig.png", "--json"});
  ASSERT_EQ(disk.code, 0) << disk.err;
  const nlohmann::json d = nlohmann::json::parse(disk.out);
  EXPECT_FALSE(d.contains("parameters_within_2_sigma"));
  EXPECT_FALSE(d.contains("holdout"));
  EXPECT_LT(d["mean_3d_error_m"].get<double>(), 0.02);
  EXPECT_TRUE(d["alignment"]["invariance_flagged"].get<bool>());
}

TEST(CalibrateCameraCliTest, CheckerboardFramesCalibrateTheAsBuiltCamera) {
  const std::string dir = TempDir("boards");
  // Rendered frames of four boards each: two here (the default is four), one under the
  // sanitizers, where a frame's render and finder take tens of seconds.
#ifdef OMNIGUIDE_SANITIZED
  const int frames = 1;
#else
  const int frames = 2;
#endif
  const Result r =
      RunVerb({"calibrate-camera", "--camera", kAsBuilt, "--rig", "checkerboard", "--board-frames",
               std::to_string(frames), "--holdout", "ring", "--trials", "1", "--json", "--report",
               dir, "--out", dir + "/calibration.yaml"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["source"]["rig"], "checkerboard");
  EXPECT_EQ(j["boards"]["sightings"], 4 * frames);
  EXPECT_EQ(j["boards"]["fitted"], 4 * frames);
  // Mirror 1 sees every board whole; Mirror 2 the farther ones (the nearer reach past its rim).
  EXPECT_EQ(j["points_used"]["mirror1"].get<int>(), 4 * frames * 48);
  EXPECT_GT(j["points_used"]["mirror2"].get<int>(), 4 * frames * 48 / 3);
  EXPECT_LT(j["rms_reprojection_px"]["mirror1"].get<double>(), 0.6);
  EXPECT_GT(j["uncalibrated"]["mean_3d_error_m"].get<double>(), 0.2);
#ifndef OMNIGUIDE_SANITIZED  // one frame's four boards leave the camera less well pinned
  EXPECT_GE(j["parameters_within_2_sigma"].get<int>(), 12);
  EXPECT_LT(j["ratio_to_noise_floor"].get<double>(), 1.2);
#endif
  ASSERT_TRUE(std::filesystem::exists(dir + "/boards.png"));
  ASSERT_TRUE(calib::LoadCalibrationYaml(dir + "/calibration.yaml"));
  // The frame from disk: the same board found, no truth to hold the result against.
  const Result disk = RunVerb(
      {"calibrate-camera", "--camera", kAsBuilt, "--board-images", dir + "/boards.png", "--json"});
  ASSERT_EQ(disk.code, 0) << disk.err;
  const nlohmann::json d = nlohmann::json::parse(disk.out);
  EXPECT_EQ(d["boards"]["sightings"], 4);
  EXPECT_FALSE(d.contains("mean_3d_error_m"));
  EXPECT_FALSE(d.contains("parameters_within_2_sigma"));
  EXPECT_EQ(d["source"]["board_images"][0], dir + "/boards.png");
  // Bad input: exit 2 and the reason.
  const auto refused = [](const std::vector<std::string>& args, const std::string& reason) {
    const Result bad = RunVerb(args);
    EXPECT_EQ(bad.code, 2) << bad.err;
    EXPECT_NE(bad.err.find(reason), std::string::npos) << bad.err;
  };
  refused({"calibrate-camera", "--rig", "checkerboard", "--method", "pano-mapping"},
          "pano-mapping needs landmarks");
  refused({"calibrate-camera", "--rig", "checkerboard", "--board", "7x7x0.05"}, "--board");
  refused({"calibrate-camera", "--rig", "checkerboard", "--board-frames", "0"}, "--board-frames");
  // A frame with a board the flag does not describe: nothing found, said so.
  refused({"calibrate-camera", "--camera", kAsBuilt, "--board-images", dir + "/boards.png",
           "--board", "8x6x0.06"},
          "no 8x6-square checkerboard found");
}

TEST(CalibrateCameraCliTest, PanoMappingReportsTable43Coefficients) {
  const Result r =
      RunVerb({"calibrate-camera", "--method", "pano-mapping", "--json", "--trials", "5"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["pano_mapping"]["mirror1"]["f_r"].size(), 6u);
  EXPECT_LE(j["mean_3d_error_m"].get<double>(), 0.025);
}

TEST(CalibrateCameraCliTest, DetectionsFromDiskAndBadInputs) {
  const std::string dir = TempDir("bad");
  // A detections file written from the simulated grid calibrates like the simulated run.
  std::string csv = "x_m,y_m,z_m,u1_px,v1_px,u2_px,v2_px\n";
  const optics::TwoMirrorCamera camera = testing::ThesisCamera();
  for (const calib::LandmarkDetection& d :
       calib::DetectLandmarksExactly(camera, calib::RingRigLandmarks(), 0.3, 4)) {
    std::ostringstream row;
    row.precision(10);
    row << d.position.x() << "," << d.position.y() << "," << d.position.z();
    for (int m = 0; m < 2; ++m) {
      if (d.pixel[m]) {
        row << "," << d.pixel[m]->x() << "," << d.pixel[m]->y();
      } else {
        row << ",nan,nan";
      }
    }
    csv += row.str() + "\n";
  }
  ASSERT_TRUE(WriteFileAtomically(dir + "/good.csv", csv));
  const Result good = RunVerb({"calibrate-camera", "--detections", dir + "/good.csv", "--json"});
  ASSERT_EQ(good.code, 0) << good.err;
  EXPECT_LT(nlohmann::json::parse(good.out)["mean_3d_error_m"].get<double>(), 0.03);

  const auto expect_refused = [&](const std::vector<std::string>& args, const std::string& what) {
    const Result r = RunVerb(args);
    EXPECT_EQ(r.code, 2) << what << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  };
  ASSERT_TRUE(WriteFileAtomically(dir + "/few.csv", "1,0,-0.5,1100,600,950,600\n"));
  expect_refused({"calibrate-camera", "--detections", dir + "/few.csv"}, "landmarks seen");
  ASSERT_TRUE(WriteFileAtomically(dir + "/blind.csv",
                                  "1,0,-0.5,nan,nan,nan,nan\n2,0,-0.5,nan,nan,nan,nan\n"));
  expect_refused({"calibrate-camera", "--detections", dir + "/blind.csv"}, "0 landmarks seen");
  ASSERT_TRUE(WriteFileAtomically(dir + "/broken.csv", "1,0,-0.5,1100,600,950\n"));
  expect_refused({"calibrate-camera", "--detections", dir + "/broken.csv"}, "broken.csv");
  ASSERT_TRUE(WriteFileAtomically(dir + "/half.csv", "1,0,-0.5,1100,nan,950,600\n"));
  expect_refused({"calibrate-camera", "--detections", dir + "/half.csv"}, "mirror1 pixel");
  // One landmark seen twenty times is no rig: the fit cannot separate the parameters.
  std::string same;
  for (int k = 0; k < 20; ++k) same += "1.2,0.3,-0.5,1400.1,700.2,1000.3,650.4\n";
  ASSERT_TRUE(WriteFileAtomically(dir + "/same.csv", same));
  expect_refused({"calibrate-camera", "--detections", dir + "/same.csv"},
                 "20 detections of only 1 distinct landmarks");
  expect_refused({"calibrate-camera", "--method", "magic"}, "--method");
  expect_refused({"calibrate-camera", "--rig", "square"}, "--rig");
  expect_refused({"calibrate-camera", "--noise", "-1"}, "--noise");

  // A broken calibration.yaml, or one for another image size, is refused where it is used.
  const std::string world = testing::SourcePath("config/worlds/straight_short.yaml");
  ASSERT_TRUE(WriteFileAtomically(dir + "/broken.yaml",
                                  "version: 1\nmethod: model\nimage: {width: 1600}\n"));
  expect_refused({"perceive", "--world", world, "--calibration", dir + "/broken.yaml"},
                 "image.height");
  calib::CameraCalibration other;
  other.width = 1280;
  other.height = 960;
  other.mirror1 = camera.config().mirror1;
  other.mirror2 = camera.config().mirror2;
  other.model = camera.config();
  other.model->width = 1280;
  other.model->height = 960;
  other.model->principal_point = {639.5, 479.5};
  ASSERT_TRUE(calib::SaveCalibrationYaml(dir + "/other.yaml", other));
  expect_refused({"perceive", "--world", world, "--calibration", dir + "/other.yaml"},
                 "1280x960 images");
  const Result pano = RunVerb({"calibrate-camera", "--method", "pano-mapping", "--out",
                               dir + "/pano.yaml", "--trials", "1"});
  ASSERT_EQ(pano.code, 0) << pano.err;
  expect_refused(
      {"learn", "--world", world, "--out", dir + "/map.json", "--calibration", dir + "/pano.yaml"},
      "--method model");
}

TEST(CalibrationIoTest, RoundTripsAndRefusesBrokenFiles) {
  calib::CameraCalibration c;
  c.width = 1600;
  c.height = 1200;
  const optics::TwoMirrorCameraConfig built = testing::AsBuiltThesisConfig();
  c.mirror1 = built.mirror1;
  c.mirror2 = built.mirror2;
  c.model = built;
  const Expected<calib::CameraCalibration> back =
      calib::ParseCalibrationYaml(calib::ToCalibrationYaml(c), "c.yaml");
  ASSERT_TRUE(back) << back.error().message;
  const Expected<optics::TwoMirrorCamera> applied =
      calib::ApplyCalibration(testing::ThesisCamera(), *back, "c.yaml");
  ASSERT_TRUE(applied) << applied.error().message;
  const optics::TwoMirrorCamera truth = testing::AsBuiltThesisCamera();
  EXPECT_NEAR(applied->focal_length_px(), truth.focal_length_px(), 1e-6);
  for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
    EXPECT_TRUE(applied->T_cam_mirror(id).isApprox(truth.T_cam_mirror(id), 1e-9));
  }
  const std::string good = calib::ToCalibrationYaml(c);
  const auto refused = [&](const std::string& text, const std::string& what) {
    const Expected<calib::CameraCalibration> r = calib::ParseCalibrationYaml(text, "c.yaml");
    if (r) return ::testing::AssertionFailure() << "accepted";
    if (r.error().message.find(what) == std::string::npos)
      return ::testing::AssertionFailure() << r.error().message;
    return ::testing::AssertionSuccess();
  };
  const auto replace = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  EXPECT_TRUE(refused(replace("version: 1", "version: 2"), "version"));
  // Found by fuzz_calibration (fuzz/regressions/calibration/huge_f_r_coefficient.yaml): an
  // f_r coefficient of 1.2e13 overflowed the elevation table's size.
  EXPECT_TRUE(refused(
      *ReadFile(testing::SourcePath("fuzz/regressions/calibration/huge_f_r_coefficient.yaml")),
      "f_r gives radii of"));
  // Found by fuzz_calibration (fuzz/regressions/calibration): a key that is a list threw.
  EXPECT_TRUE(
      refused(replace("version: 1", "version: 1\n[a, b]: 1"), "a key must be a plain name"));
  EXPECT_TRUE(refused(replace("method: model", "method: guess"), "method"));
  EXPECT_TRUE(refused(good + "colour: red\n", "unknown key"));
  EXPECT_TRUE(refused(replace("tilt_deg: 0.5", "tilt_deg: 9"), "model.mirror2.tilt_deg"));
  EXPECT_TRUE(refused(replace("focal_length_px: ", "focal_length_px: -"), "focal_length_px"));
}

}  // namespace
}  // namespace omniguide::app
