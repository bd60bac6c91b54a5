// Checkerboard calibration of the two-mirror camera: the corners
// found per mirror on rendered frames, and the physical model fitted with the boards' poses.
#include "omniguide/calib/board_detection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "omniguide/calib/landmark_rig.h"
#include "omniguide/calib/two_mirror_fit.h"
#include "omniguide/sim/calibration_scene.h"
#include "testing/test_support.h"

namespace omniguide::calib {
namespace {

using optics::MirrorId;

// The session the CLI simulates (calibrate-camera --rig checkerboard): 9 × 7 boards of 6 cm
// squares 1.4 m out, four a frame, within both mirrors' bands; the CLI's also moves them 30 %
// nearer and farther in turn.
constexpr double kRange = 1.4, kElevation = -0.37, kSpread = 0.06;
const BoardLayout kLayout{9, 7, 0.06};

std::vector<std::vector<sim::Checkerboard>> Session(int frames, double range_share = 0.0) {
  return sim::CheckerboardSession(frames, 4, kLayout.squares_x, kLayout.squares_y, kLayout.square,
                                  kRange, kElevation, kSpread, range_share);
}

struct CornerErrors {
  double rms = 0.0, worst = 0.0;
  int count = 0;
};

// The sighting's corners against the exact model's image of one true board, numbered as the
// sighting numbers them, in both mirrors with the same numbering.
CornerErrors ErrorsAgainst(const optics::TwoMirrorCamera& camera, const BoardSighting& s,
                           const sim::Checkerboard& board, bool turned) {
  const std::vector<Eigen::Vector3d> corners = board.InnerCorners();
  const int n = static_cast<int>(corners.size());
  CornerErrors e;
  double sum = 0.0;
  for (int m = 0; m < 2; ++m) {
    for (int i = 0; i < n; ++i) {
      if (!s.pixel[m][i]) continue;
      const Eigen::Vector3d p = board.T_world_board * corners[turned ? n - 1 - i : i];
      const std::optional<Eigen::Vector2d> q =
          camera.ProjectExact(p, m == 0 ? MirrorId::kMirror1 : MirrorId::kMirror2);
      const double d = q ? (*q - *s.pixel[m][i]).norm() : 1e9;
      sum += d * d;
      e.worst = std::max(e.worst, d);
      ++e.count;
    }
  }
  e.rms = e.count ? std::sqrt(sum / e.count) : 1e9;
  return e;
}

TEST(BoardLayoutTest, ParsesAndRefusesWithTheReason) {
  const Expected<BoardLayout> ok = ParseBoardLayout("9x7x0.06", "--board");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->corner_count(), 48);
  EXPECT_EQ(ok->InnerCorners()[9], Eigen::Vector3d(0.12, 0.12, 0.0));  // row 2, column 2
  for (const char* bad : {"9x7", "9x7x0.06x", "ninexseven", "7x7x0.05", "9x2x0.06", "9x7x-1"}) {
    const Expected<BoardLayout> r = ParseBoardLayout(bad, "--board");
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().message.find("--board"), std::string::npos) << r.error().message;
  }
}

TEST(BoardDetectionTest, FindsEachBoardInBothMirrorsWhereTheExactModelImagesIt) {
  const optics::TwoMirrorCamera camera = testing::AsBuiltThesisCamera();
  const sim::World world =
      *sim::LoadWorldYaml(testing::SourcePath("config/worlds/straight_short.yaml"));
  const std::vector<sim::Checkerboard> boards = Session(1).front();
  const Expected<cv::Mat> frame = sim::RenderCalibrationScene(camera, world, {}, {}, boards);
  ASSERT_TRUE(frame) << frame.error().message;
  // The detector knows only the design.
  const Expected<BoardDetector> detector = BoardDetector::Create(camera.Nominal(), kLayout);
  ASSERT_TRUE(detector) << detector.error().message;
  const Expected<std::vector<BoardSighting>> found = detector->Detect(*frame, 3);
  ASSERT_TRUE(found) << found.error().message;
  if (std::getenv("OMNIGUIDE_DUMP")) {
    cv::imwrite("/tmp/g/boards.png", *frame);
    for (int k = 0; k < detector->view_count(); ++k) {
      cv::imwrite("/tmp/g/view" + std::to_string(k) + ".png", detector->Unwarp(*frame, k));
    }
  }
  for (const BoardSighting& s : *found) {
    std::printf("sighting: %d + %d corners\n", s.corners_seen(0), s.corners_seen(1));
  }
  ASSERT_EQ(found->size(), boards.size());
  std::vector<bool> matched(boards.size(), false);
  for (const BoardSighting& s : *found) {
    EXPECT_EQ(s.frame, 3);
    // Every board is whole in both mirrors at this elevation; a few corners near a rim may be
    // dropped, none invented.
    EXPECT_GE(s.corners_seen(0), kLayout.corner_count() - 4);
    EXPECT_GE(s.corners_seen(1), kLayout.corner_count() - 4);
    CornerErrors best;
    best.rms = 1e9;
    int which = -1;
    for (std::size_t b = 0; b < boards.size(); ++b) {
      for (const bool turned : {false, true}) {
        const CornerErrors e = ErrorsAgainst(camera, s, boards[b], turned);
        if (e.rms < best.rms) {
          best = e;
          which = static_cast<int>(b);
        }
      }
    }
    ASSERT_GE(which, 0);
    EXPECT_FALSE(matched[which]) << "two sightings of board " << which;
    matched[which] = true;
    // One numbering fits both mirrors: each corner is the right one in each.
    std::printf("board %d: %d + %d corners, %.3f px RMS, %.3f px worst from the exact model\n",
                which, s.corners_seen(0), s.corners_seen(1), best.rms, best.worst);
    EXPECT_LT(best.rms, 0.5);
    EXPECT_LT(best.worst, 1.5);
  }
  // A frame of another size, or of nothing, is told apart from a frame without boards.
  EXPECT_FALSE(detector->Detect(cv::Mat(10, 10, CV_8UC3)));
  const Expected<std::vector<BoardSighting>> empty =
      detector->Detect(cv::Mat(frame->size(), CV_8UC3, cv::Scalar(90, 90, 90)));
  ASSERT_TRUE(empty);
  EXPECT_TRUE(empty->empty());
}

TEST(BoardFitTest, RecoversTheAsBuiltCameraFromBoardsWithTheirPosesUnknown) {
  const optics::TwoMirrorCamera camera = testing::AsBuiltThesisCamera();
  std::vector<Eigen::Isometry3d> poses;
  // The CLI's session: boards 30 % nearer and farther in turn (the nearer ones reach past
  // Mirror 2's rim: their corners there are not seen).
  for (const std::vector<sim::Checkerboard>& frame : Session(4, 0.3)) {
    for (const sim::Checkerboard& b : frame) poses.push_back(b.T_world_board);
  }
  constexpr double kSigmaPx = 0.5;
  const std::vector<BoardSighting> sightings =
      ProjectBoardsExactly(camera, kLayout, poses, kSigmaPx, 11);
  const Expected<TwoMirrorFit> fit =
      FitTwoMirrorModelToBoards(sightings, kLayout, camera.Nominal());
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_EQ(fit->T_cam_board.size(), poses.size());
  std::printf("corners %d + %d, rejected %d + %d, rms %.3f / %.3f px, %d iterations, %.1f s\n",
              fit->points[0], fit->points[1], fit->rejected[0], fit->rejected[1], fit->rms_px[0],
              fit->rms_px[1], fit->iterations, fit->seconds);
  const Eigen::Matrix<double, kTwoMirrorParameterCount, 1> truth =
      ToParameterVector(camera.config());
  int within = 0;
  for (int k = 0; k < kTwoMirrorParameterCount; ++k) {
    const double z = (fit->parameters(k) - truth(k)) / fit->sigma(k);
    within += std::abs(z) <= 2.0;
    std::printf("%-20s %12.6g ± %10.3g (truth %12.6g, %+.2f sigma)\n",
                TwoMirrorParameters()[k].name, fit->parameters(k), fit->sigma(k), truth(k), z);
  }
  EXPECT_GE(within, 12);
  // rms_px is of the 2-D residual: σ√2 for the noise alone.
  for (int m = 0; m < 2; ++m) EXPECT_NEAR(fit->rms_px[m], kSigmaPx * std::sqrt(2.0), 0.05);
  // The focal length trades against the boards' distances (a board a little farther and a
  // lens a little longer image alike): the boards alone pin it to ≈ 17 px, the σ says so.
  EXPECT_GT(fit->sigma(0), 5.0);
  // The boards' poses come back, to what that trade leaves (1.4 m out: 0.75 % is 1 cm).
  for (std::size_t b = 0; b < poses.size(); ++b) {
    EXPECT_LT((fit->T_cam_board[b].translation() - poses[b].translation()).norm(), 0.03);
  }
  // On held-out landmarks the calibrated camera locates as well as the truth does.
  const optics::TwoMirrorCamera calibrated = *optics::TwoMirrorCamera::Create(fit->config);
  const std::vector<Eigen::Vector3d> ring = RingRigLandmarks();
  const LocationErrors floor =
      EvaluateLocator(camera, ring, TriangulationLocator(camera), kSigmaPx, 3, 99);
  const LocationErrors located =
      EvaluateLocator(camera, ring, TriangulationLocator(calibrated), kSigmaPx, 3, 99);
  const LocationErrors design =
      EvaluateLocator(camera, ring, TriangulationLocator(camera.Nominal()), kSigmaPx, 3, 99);
  std::printf("ring 3-D error: calibrated %.2f cm, noise floor %.2f cm, design %.2f cm\n",
              100.0 * located.mean, 100.0 * floor.mean, 100.0 * design.mean);
  RecordProperty("ratio_to_noise_floor", std::to_string(located.mean / floor.mean));
  EXPECT_LE(located.mean, 1.2 * floor.mean);
  EXPECT_GT(design.mean, 5.0 * floor.mean);
}

TEST(BoardFitTest, ACornerTheEstimateCannotImageIsDroppedNotFatal) {
  // Seed 1 of the CLI's session has Mirror 2 corners so near the rim that, partway, the
  // estimate images them beyond it: the solver stopped there ("Residual and Jacobian
  // evaluation failed"). The first stage now takes only corners the guess images with a
  // margin, the second what the first estimate images; the rest are counted as rejected.
  const optics::TwoMirrorCamera camera = testing::AsBuiltThesisCamera();
  std::vector<Eigen::Isometry3d> poses;
  for (const std::vector<sim::Checkerboard>& frame : Session(4, 0.3)) {
    for (const sim::Checkerboard& b : frame) poses.push_back(b.T_world_board);
  }
  const Expected<TwoMirrorFit> fit = FitTwoMirrorModelToBoards(
      ProjectBoardsExactly(camera, kLayout, poses, 0.5, 1), kLayout, camera.Nominal());
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_GT(fit->rejected[1], 0);
  EXPECT_LT(fit->rejected[1], 10);
  EXPECT_TRUE(fit->converged);
}

TEST(BoardFitTest, RefusesSightingsThatCannotCalibrate) {
  const optics::TwoMirrorCamera design = testing::ThesisCamera();
  EXPECT_FALSE(FitTwoMirrorModelToBoards({}, kLayout, design));
  BoardSighting blind;
  blind.pixel[0].assign(kLayout.corner_count(), std::nullopt);
  blind.pixel[1].assign(kLayout.corner_count(), std::nullopt);
  const Expected<TwoMirrorFit> none = FitTwoMirrorModelToBoards({blind}, kLayout, design);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("4 corners"), std::string::npos) << none.error().message;
  BoardSighting short_list;
  short_list.pixel[0].assign(5, Eigen::Vector2d(100.0, 100.0));
  short_list.pixel[1].assign(kLayout.corner_count(), std::nullopt);
  EXPECT_FALSE(FitTwoMirrorModelToBoards({short_list}, kLayout, design));
  // One board seen only by Mirror 1: Mirror 2 has no corners for its five parameters.
  const std::vector<Eigen::Isometry3d> one = {Session(1).front().front().T_world_board};
  std::vector<BoardSighting> s = ProjectBoardsExactly(design, kLayout, one, 0.5, 1);
  s[0].pixel[1].assign(kLayout.corner_count(), std::nullopt);
  const Expected<TwoMirrorFit> mirror1_only = FitTwoMirrorModelToBoards(s, kLayout, design);
  ASSERT_FALSE(mirror1_only);
  EXPECT_NE(mirror1_only.error().message.find("mirror2"), std::string::npos)
      << mirror1_only.error().message;
}

}  // namespace
}  // namespace omniguide::calib
