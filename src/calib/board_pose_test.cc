#include "omniguide/calib/board_pose.h"

#include <gtest/gtest.h>

#include <random>

#include "omniguide/calib/mei_camera.h"
#include "testing/test_support.h"

namespace omniguide::calib {
namespace {

std::vector<Eigen::Vector3d> Board(int rows = 6, int cols = 9, double square = 0.05) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) points.emplace_back(square * j, square * i, 0.0);
  }
  return points;
}

Eigen::Isometry3d RandomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Anywhere around the camera, 0.4–1.5 m away, facing it roughly: an omni camera's views.
  // One draw per statement, in the order the tests were tuned in (testing::Draw3).
  const double range = 0.95 + 0.55 * u(rng);
  const Eigen::Vector3d centre = testing::Draw3(u, rng).normalized() * range;
  const Eigen::Matrix3d facing =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), centre).toRotationMatrix();
  const Eigen::Vector2d tilt_axis = testing::Draw2(u, rng);
  const double tilt_angle = 0.5 * u(rng);
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(tilt_angle, Eigen::Vector3d(tilt_axis.x(), tilt_axis.y(), 0.0).normalized())
          .toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = facing * tilt;
  // The board's centre (0.2, 0.125) at `centre`.
  T.translation() = centre - T.linear() * Eigen::Vector3d(0.2, 0.125, 0.0);
  return T;
}

double RotationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

TEST(BoardPoseTest, ExactRaysGiveThePoseWhereverTheBoardIs) {
  std::mt19937_64 rng(4242);
  const std::vector<Eigen::Vector3d> board = Board();
  double worst_rotation = 0.0, worst_translation = 0.0;
  int behind = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Isometry3d truth = RandomPose(rng);
    std::vector<Eigen::Vector3d> rays;
    for (const Eigen::Vector3d& p : board) {
      const Eigen::Vector3d x = truth * p;
      rays.push_back(x.normalized() * (0.5 + trial % 3));  // any length
      if (x.z() < 0.0) ++behind;
    }
    const std::optional<Eigen::Isometry3d> pose = BoardPoseFromRays(board, rays);
    ASSERT_TRUE(pose.has_value()) << trial;
    worst_rotation = std::max(worst_rotation, RotationError(*pose, truth));
    worst_translation =
        std::max(worst_translation, (pose->translation() - truth.translation()).norm());
  }
  EXPECT_GT(behind, 1000);  // many views lie behind the image plane, as omni views do
  EXPECT_LT(worst_rotation, 1e-9);
  EXPECT_LT(worst_translation, 1e-9);
}

TEST(BoardPoseTest, NoisyCornersThroughARealCameraGiveAStartingPose) {
  // OpenCV's sample camera with distortion; corners with 0.5 px noise, unprojected through the
  // true intrinsics: what a calibrator's first guess sees.
  const MeiIntrinsics camera = testing::SampleLikeMeiCamera();
  std::mt19937_64 rng(77);
  std::normal_distribution<double> noise(0.0, 0.5);
  const std::vector<Eigen::Vector3d> board = Board();
  double worst_rotation = 0.0, worst_translation = 0.0;
  int used = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d truth = RandomPose(rng);
    std::vector<Eigen::Vector3d> rays;
    for (const Eigen::Vector3d& p : board) {
      const std::optional<Eigen::Vector2d> px = ProjectMei(camera, truth, p);
      // Seen only inside the sample camera's 1280×960 image.
      if (!px || px->x() < 0.0 || px->y() < 0.0 || px->x() >= 1280.0 || px->y() >= 960.0) break;
      const std::optional<Eigen::Vector3d> ray =
          UnprojectMei(camera, *px + testing::Draw2(noise, rng));
      if (!ray) break;
      rays.push_back(*ray);
    }
    if (rays.size() != board.size()) continue;  // partly outside this camera's field
    ++used;
    const std::optional<Eigen::Isometry3d> pose = BoardPoseFromRays(board, rays);
    ASSERT_TRUE(pose.has_value()) << trial;
    worst_rotation = std::max(worst_rotation, RotationError(*pose, truth));
    worst_translation =
        std::max(worst_translation, (pose->translation() - truth.translation()).norm());
  }
  EXPECT_GT(used, 30);
  RecordProperty("views", used);
  RecordProperty("worst_rotation_rad", std::to_string(worst_rotation));
  RecordProperty("worst_translation_m", std::to_string(worst_translation));
  // 0.5 px at ≈ 400 px per radian is ≈ 1.2 mrad a corner; the DLT minimises an algebraic
  // error, not the angles, so a small board 1.5 m out comes back a few degrees off (measured
  // 0.083 rad and 0.025 m at worst over 69 views): a start within 6° and 5 cm is what a
  // refinement needs, and a wrong sign or scale would be far outside it.
  EXPECT_LT(worst_rotation, 0.1);
  EXPECT_LT(worst_translation, 0.05);
}

TEST(BoardPoseTest, TooFewCollinearOrBrokenInputGivesNothing) {
  const std::vector<Eigen::Vector3d> board = Board();
  std::mt19937_64 rng(5);
  const Eigen::Isometry3d truth = RandomPose(rng);
  std::vector<Eigen::Vector3d> rays;
  for (const Eigen::Vector3d& p : board) rays.push_back(truth * p);
  ASSERT_TRUE(BoardPoseFromRays(board, rays));
  const std::vector<Eigen::Vector3d> three(board.begin(), board.begin() + 3);
  EXPECT_FALSE(BoardPoseFromRays(three, {rays.begin(), rays.begin() + 3}));
  // One row of the board: a line fixes no plane.
  const std::vector<Eigen::Vector3d> row(board.begin(), board.begin() + 9);
  EXPECT_FALSE(BoardPoseFromRays(row, {rays.begin(), rays.begin() + 9}));
  std::vector<Eigen::Vector3d> broken = rays;
  broken[4].x() = std::nan("");
  EXPECT_FALSE(BoardPoseFromRays(board, broken));
  broken = rays;
  broken[4] = Eigen::Vector3d::Zero();
  EXPECT_FALSE(BoardPoseFromRays(board, broken));
  EXPECT_FALSE(BoardPoseFromRays(board, {rays.begin(), rays.end() - 1}));  // counts differ
}

}  // namespace
}  // namespace omniguide::calib
