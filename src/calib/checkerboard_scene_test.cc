// Checkerboards in the simulator's calibration scene: where OpenCV's corner
// finders work on the two-mirror image and where they do not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "omniguide/sim/calibration_scene.h"
#include "testing/test_support.h"

namespace omniguide::sim {
namespace {

using optics::MirrorId;

// A 9 × 7 board of 6 cm squares facing the axis, its centre `range` m out at azimuth 0, `z` m
// along the axis.
Checkerboard BoardAt(double range, double z) {
  Checkerboard board;
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(1.0, 0.0, 0.0);   // across, tangential
  r.col(1) = Eigen::Vector3d(0.0, 0.0, -1.0);  // down the axis
  r.col(2) = r.col(0).cross(r.col(1));
  board.T_world_board.linear() = r;
  board.T_world_board.translation() = Eigen::Vector3d(0.0, range, z) -
                                      0.5 * board.cols * board.square * r.col(0) -
                                      0.5 * board.rows * board.square * r.col(1);
  return board;
}

TEST(CheckerboardSceneTest, CornersAreWhereTheModelImagesThemAndWhereOpenCvFindsThem) {
  const optics::TwoMirrorCamera camera = testing::AsBuiltThesisCamera();
  const World world = *LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
  const Checkerboard board = BoardAt(0.9, -0.35);
  const Expected<cv::Mat> image = RenderCalibrationScene(camera, world, {}, {}, {board});
  ASSERT_TRUE(image) << image.error().message;
  if (std::getenv("OMNIGUIDE_DUMP")) cv::imwrite("/tmp/g/board.png", *image);
  cv::Mat grey;
  cv::cvtColor(*image, grey, cv::COLOR_BGR2GRAY);
  std::vector<Eigen::Vector2d> mirror1_exact, mirror2_exact;
  for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
    std::vector<cv::Point2f> predicted;
    std::vector<Eigen::Vector2d> exact;
    for (const Eigen::Vector3d& corner : board.InnerCorners()) {
      const std::optional<Eigen::Vector2d> q = camera.Project(board.T_world_board * corner, id);
      if (!q) continue;
      exact.push_back(*q);
      predicted.emplace_back(static_cast<float>(std::round(q->x())),
                             static_cast<float>(std::round(q->y())));
    }
    std::printf("mirror %d sees %zu of %zu corners\n", static_cast<int>(id), exact.size(),
                board.InnerCorners().size());
    if (exact.empty()) continue;
    std::vector<cv::Point2f> refined = predicted;
    cv::cornerSubPix(grey, refined, cv::Size(4, 4), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
    double sum = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < exact.size(); ++i) {
      const double e = (Eigen::Vector2d(refined[i].x, refined[i].y) - exact[i]).norm();
      sum += e * e;
      worst = std::max(worst, e);
    }
    const double rms = std::sqrt(sum / exact.size());
    std::printf("mirror %d: cornerSubPix from the nearest pixel: rms %.3f px, worst %.3f px\n",
                static_cast<int>(id), rms, worst);
    RecordProperty(id == MirrorId::kMirror1 ? "mirror1_subpix_rms_px" : "mirror2_subpix_rms_px",
                   std::to_string(rms));
    // The board is rendered where the exact model images it: OpenCV's sub-pixel corner finder
    // lands within half a pixel (one ray per pixel: the squares' edges are aliased).
    EXPECT_LT(rms, 0.5);
    EXPECT_LT(worst, 1.0);
    if (id == MirrorId::kMirror1) {
      EXPECT_EQ(exact.size(), board.InnerCorners().size());
      mirror1_exact = exact;
    } else {
      mirror2_exact = exact;
    }
  }
#ifndef OMNIGUIDE_SANITIZED  // OpenCV's finders, not ours: seconds a frame under the sanitizers
  // Where OpenCV's own finders work on the two-mirror image.
  std::vector<cv::Point2f> found;
  const bool sb =
      cv::findChessboardCornersSB(grey, cv::Size(board.cols - 1, board.rows - 1), found);
  std::vector<cv::Point2f> found_classic;
  const bool classic =
      cv::findChessboardCorners(grey, cv::Size(board.cols - 1, board.rows - 1), found_classic);
  std::printf("findChessboardCornersSB: %s (%zu), findChessboardCorners: %s (%zu)\n",
              sb ? "found" : "not found", found.size(), classic ? "found" : "not found",
              found_classic.size());
  RecordProperty("findChessboardCornersSB", sb ? "found" : "not found");
  RecordProperty("findChessboardCorners", classic ? "found" : "not found");
  EXPECT_FALSE(classic);
  int in_mirror1 = 0, in_mirror2 = 0, elsewhere = 0;
  for (const cv::Point2f& f : found) {
    const auto near = [&](const std::vector<Eigen::Vector2d>& corners) {
      for (const Eigen::Vector2d& e : corners) {
        if ((Eigen::Vector2d(f.x, f.y) - e).norm() < 1.0) return true;
      }
      return false;
    };
    if (near(mirror1_exact)) {
      ++in_mirror1;
    } else if (near(mirror2_exact)) {
      ++in_mirror2;
    } else {
      ++elsewhere;
    }
  }
  std::printf(
      "findChessboardCornersSB's corners: %d on Mirror 1's view, %d on Mirror 2's, %d elsewhere\n",
      in_mirror1, in_mirror2, elsewhere);
  RecordProperty("sb_corners", std::to_string(in_mirror1) + " mirror1, " +
                                   std::to_string(in_mirror2) + " mirror2, " +
                                   std::to_string(elsewhere) + " elsewhere");
#endif
}

}  // namespace
}  // namespace omniguide::sim
