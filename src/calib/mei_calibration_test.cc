#include "omniguide/calib/mei_calibration.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <opencv2/ccalib/omnidir.hpp>
#include <random>

#include "testing/test_support.h"

namespace omniguide::calib {
namespace {

// A camera like OpenCV's sample (ξ ≈ 1.05, f ≈ 410 px on 1280×960) with distortion, seeing a
// 6×9 board (0.05 m squares) in `count` poses around it that stay inside the image; corners
// with `noise_px` Gaussian noise. Fixed seed.
CheckerboardViews SimulatedViews(const MeiIntrinsics& camera, int count, double noise_px,
                                 unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px);
  CheckerboardViews views;
  views.image_size = {1280, 960};
  std::vector<Eigen::Vector3d> board;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 9; ++j) board.emplace_back(0.05 * j, 0.05 * i, 0.0);
  }
  while (static_cast<int>(views.object_points.size()) < count) {
    // One draw per statement, in the order the test was tuned in (testing::Draw3).
    const double range = 0.5 + 0.3 * u(rng);
    Eigen::Vector3d direction = testing::Draw3(u, rng);
    direction.z() = 0.3 + 0.7 * std::abs(direction.z());
    const Eigen::Vector3d centre = direction.normalized() * range;
    const Eigen::Vector2d tilt_axis = testing::Draw2(u, rng);
    const double tilt_angle = 0.6 * u(rng);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), centre).toRotationMatrix() *
        Eigen::AngleAxisd(tilt_angle, Eigen::Vector3d(tilt_axis.x(), tilt_axis.y(), 0).normalized())
            .matrix();
    T.translation() = centre - T.linear() * Eigen::Vector3d(0.2, 0.125, 0.0);
    std::vector<Eigen::Vector2d> image;
    for (const Eigen::Vector3d& p : board) {
      const std::optional<Eigen::Vector2d> px = ProjectMei(camera, T, p);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() >= 1280 || px->y() >= 960) break;
      image.push_back(*px + testing::Draw2(noise, rng));
    }
    if (image.size() != board.size()) continue;
    views.object_points.push_back(board);
    views.image_points.push_back(image);
  }
  return views;
}

MeiIntrinsics SampleLikeCamera() { return testing::SampleLikeMeiCamera(); }

TEST(MeiCalibrationTest, RecoversASimulatedCameraWithinItsReportedUncertainty) {
  const MeiIntrinsics truth = SampleLikeCamera();
  const CheckerboardViews views = SimulatedViews(truth, 15, 0.5, 9);
  const Expected<MeiCalibrationSummary> fit = CalibrateMei(views);
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_EQ(fit->used_views.size(), 15u);
  EXPECT_TRUE(fit->converged);
  // The residual is the noise: 0.5 px per axis is 0.71 px per corner (the RMS is of the
  // corner's 2-D error, as cv::omnidir reports it), less the fitted parameters' share.
  EXPECT_NEAR(fit->rms_px, 0.5 * std::sqrt(2.0), 0.03);
  double truth_array[kMeiParameterCount], fitted[kMeiParameterCount];
  ToArray(truth, truth_array);
  ToArray(fit->intrinsics, fitted);
  // The uncertainty is informative (15 views of 54 corners at 0.5 px): a focal length to
  // well under 1 %, ξ to under 0.01.
  EXPECT_LT(fit->sigma[kFx], 0.01 * truth.fx);
  EXPECT_LT(fit->sigma[kXi], 0.01);
  for (int k = 0; k < kMeiParameterCount; ++k) {
    RecordProperty("sigma_" + std::to_string(k), fmt::format("{:.3e}", fit->sigma[k]));
    RecordProperty("error_" + std::to_string(k), fmt::format("{:.3e}", fitted[k] - truth_array[k]));
    ASSERT_TRUE(std::isfinite(fit->sigma[k])) << k;
    EXPECT_GT(fit->sigma[k], 0.0) << k;
    EXPECT_LT(std::abs(fitted[k] - truth_array[k]), 3.0 * fit->sigma[k])
        << "parameter " << k << ": " << fitted[k] << " vs " << truth_array[k] << " ± "
        << fit->sigma[k];
  }
}

std::vector<cv::Mat> ToCv3(const std::vector<std::vector<Eigen::Vector3d>>& views) {
  std::vector<cv::Mat> out;
  for (const auto& view : views) {
    cv::Mat m(static_cast<int>(view.size()), 1, CV_64FC3);
    for (int k = 0; k < m.rows; ++k)
      m.at<cv::Vec3d>(k) = cv::Vec3d(view[k].x(), view[k].y(), view[k].z());
    out.push_back(m);
  }
  return out;
}

std::vector<cv::Mat> ToCv2(const std::vector<std::vector<Eigen::Vector2d>>& views) {
  std::vector<cv::Mat> out;
  for (const auto& view : views) {
    cv::Mat m(static_cast<int>(view.size()), 1, CV_64FC2);
    for (int k = 0; k < m.rows; ++k) m.at<cv::Vec2d>(k) = cv::Vec2d(view[k].x(), view[k].y());
    out.push_back(m);
  }
  return out;
}

TEST(MeiCalibrationTest, OpenCvsRealSampleFitsAtLeastAsWellAsOmnidirCalibrate) {
  const Expected<CheckerboardViews> views =
      ReadCheckerboardViews(testing::SourcePath("data/opencv_omnidir/omni_calib_data.xml"));
  ASSERT_TRUE(views) << views.error().message;
  const Expected<MeiCalibrationSummary> ours = CalibrateMei(*views);
  ASSERT_TRUE(ours) << ours.error().message;

  // The peer, in the same process: cv::omnidir::calibrate, flags 0 (all intrinsics free),
  // as data/opencv_omnidir/NOTICE.md measured it.
  std::vector<cv::Mat> object = ToCv3(views->object_points), image = ToCv2(views->image_points);
  cv::Mat K, D, xi, idx;
  std::vector<cv::Mat> rvecs, tvecs;
  const auto start = std::chrono::steady_clock::now();
  const double opencv_rms = cv::omnidir::calibrate(
      object, image, cv::Size(views->image_size.width, views->image_size.height), K, xi, D, rvecs,
      tvecs, 0, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-8), idx);
  const double opencv_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("ours_rms_px", fmt::format("{:.4f}", ours->rms_px));
  RecordProperty("ours_views", static_cast<int>(ours->used_views.size()));
  RecordProperty("ours_seconds", fmt::format("{:.3f}", ours->seconds));
  RecordProperty("opencv_rms_px", fmt::format("{:.4f}", opencv_rms));
  RecordProperty("opencv_views", static_cast<int>(idx.total()));
  RecordProperty("opencv_seconds", fmt::format("{:.3f}", opencv_seconds));
  RecordProperty("ours_xi", fmt::format("{:.4f}", ours->intrinsics.xi));
  RecordProperty("opencv_xi", fmt::format("{:.4f}", xi.at<double>(0)));
  EXPECT_EQ(ours->used_views.size(), views->object_points.size());
  EXPECT_LE(ours->rms_px, opencv_rms + 1e-6);
  EXPECT_NEAR(opencv_rms, 0.8118, 0.01);  // NOTICE.md's figure: the peer ran as documented
}

TEST(MeiCalibrationTest, OpenCvsRealStereoSampleFitsAtLeastAsWellAsOmnidirStereoCalibrate) {
  const Expected<StereoCheckerboardViews> views = ReadStereoCheckerboardViews(
      testing::SourcePath("data/opencv_omnidir/omni_stereocalib_data.xml"));
  ASSERT_TRUE(views) << views.error().message;
  const Expected<MeiStereoCalibrationSummary> ours = CalibrateMeiStereo(*views);
  ASSERT_TRUE(ours) << ours.error().message;
  RecordProperty("ours_rms_px", fmt::format("{:.4f}", ours->rms_px));
  RecordProperty("ours_rms1_px", fmt::format("{:.4f}", ours->rms1_px));
  RecordProperty("ours_rms2_px", fmt::format("{:.4f}", ours->rms2_px));
  RecordProperty("ours_views", static_cast<int>(ours->used_views.size()));
  RecordProperty("ours_seconds", fmt::format("{:.3f}", ours->seconds));
  RecordProperty("ours_baseline_board_units",
                 fmt::format("{:.4f}", ours->T_camera2_camera1.translation().norm()));
  double opencv_rms = 0.4463;  // data/opencv_omnidir/NOTICE.md, 35 of 39 views
#ifndef OMNIGUIDE_SANITIZED
  // The peer in the same process (≈ 50 s: run in the release build; the sanitizer build checks
  // memory and UB, and holds ours against the figure NOTICE.md measured).
  std::vector<cv::Mat> object = ToCv3(views->object_points), image1 = ToCv2(views->image_points1),
                       image2 = ToCv2(views->image_points2);
  cv::Mat K1, D1, xi1, K2, D2, xi2, rvec, tvec, idx;
  std::vector<cv::Mat> rvecs, tvecs;
  const auto start = std::chrono::steady_clock::now();
  opencv_rms = cv::omnidir::stereoCalibrate(
      object, image1, image2, cv::Size(views->image_size1.width, views->image_size1.height),
      cv::Size(views->image_size2.width, views->image_size2.height), K1, xi1, D1, K2, xi2, D2, rvec,
      tvec, rvecs, tvecs, 0,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-8), idx);
  RecordProperty(
      "opencv_seconds",
      fmt::format("{:.3f}",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()));
  RecordProperty("opencv_views", static_cast<int>(idx.total()));
  RecordProperty("opencv_baseline_board_units", fmt::format("{:.4f}", cv::norm(tvec)));
  EXPECT_NEAR(opencv_rms, 0.4463, 0.01);  // the peer ran as documented
#endif
  RecordProperty("opencv_rms_px", fmt::format("{:.4f}", opencv_rms));
  EXPECT_LE(ours->rms_px, opencv_rms + 1e-6);
  EXPECT_GE(ours->used_views.size(), 35u);
}

TEST(MeiCalibrationTest, TooFewViewsAndBadOptionsAreRefused) {
  CheckerboardViews two = SimulatedViews(SampleLikeCamera(), 2, 0.0, 3);
  const Expected<MeiCalibrationSummary> few = CalibrateMei(two);
  ASSERT_FALSE(few);
  EXPECT_EQ(few.error().code, ErrorCode::kInvalidInput);
  EXPECT_NE(few.error().message.find("at least 3"), std::string::npos);
  MeiCalibrationOptions bad;
  bad.focal_candidates = 1;
  const Expected<MeiCalibrationSummary> refused =
      CalibrateMei(SimulatedViews(SampleLikeCamera(), 5, 0.0, 3), bad);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("focal"), std::string::npos);
  // Views whose corners are scrambled get no first pose.
  CheckerboardViews scrambled = SimulatedViews(SampleLikeCamera(), 5, 0.0, 4);
  std::mt19937_64 rng(1);
  for (auto& view : scrambled.image_points) std::shuffle(view.begin(), view.end(), rng);
  const Expected<MeiCalibrationSummary> hopeless = CalibrateMei(scrambled);
  ASSERT_FALSE(hopeless);
  EXPECT_NE(hopeless.error().message.find("first pose"), std::string::npos);
}

}  // namespace
}  // namespace omniguide::calib
