#include "omniguide/report/perception_figure.h"

#include <gtest/gtest.h>

#include "testing/perception_rig.h"

namespace omniguide::report {
namespace {

TEST(PerceptionFigureTest, DrawsWhatPerceptionFound) {
  const testing::PerceptionRig rig("campus_loop");
  const vision::TeachPerception perception = rig.Calibrate();
  const testing::CurbPose truth = rig.PoseAt(6.0, 1.0, 0.1);
  const cv::Mat frame = rig.RenderWithHands(truth.pose, {sim::HandRegion::kUp}, {}, 1.0, 3);
  const vision::PerceptionResult result = perception.Perceive(frame, 1.0);
  ASSERT_TRUE(result.guide_line.found);
  const std::vector<vision::ThesisWindow> thesis =
      *vision::LoadThesisWindows(testing::SourcePath("config/thesis_windows.yaml"));
  const cv::Mat figure = RenderPerceptionFigure(frame, perception, result, thesis);
  ASSERT_EQ(figure.size(), frame.size());
  ASSERT_EQ(figure.type(), CV_8UC3);
  // The guide-line points are drawn in red (Mirror 1) where perception found them.
  const Eigen::Vector2d p1 = result.guide_line.points.front().pixel1;
  const cv::Vec3b at = figure.at<cv::Vec3b>(static_cast<int>(std::lround(p1.y())),
                                            static_cast<int>(std::lround(p1.x())));
  EXPECT_GT(at[2], 200);
  EXPECT_LT(at[1], 60);
  // The thesis rectangles' corners are white, the hand's blob is marked.
  // (They belong to the thesis's 1600×1200 image; on a smaller sensor they may fall outside.)
  const cv::Point corner = thesis.front().big.tl();
  if (cv::Rect(0, 0, figure.cols, figure.rows).contains(corner)) {
    EXPECT_EQ(figure.at<cv::Vec3b>(corner), cv::Vec3b(255, 255, 255));
  }
  const vision::RegionDetection& up =
      result.hand.regions[static_cast<int>(vision::EnclosureRegion::kUp)];
  ASSERT_TRUE(up.hand);
  EXPECT_NE(figure.at<cv::Vec3b>(up.blob_pixels.front()),
            frame.at<cv::Vec3b>(up.blob_pixels.front()));
  // A frame of the wrong size still gives a figure (the summary says why nothing was found).
  const cv::Mat small(100, 120, CV_8UC3, cv::Scalar(50, 50, 50));
  const cv::Mat figure_small =
      RenderPerceptionFigure(small, perception, perception.Perceive(small, 1.0));
  EXPECT_EQ(figure_small.size(), small.size());
}

}  // namespace
}  // namespace omniguide::report
