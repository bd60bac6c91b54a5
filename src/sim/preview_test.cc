#include "omniguide/sim/preview.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "omniguide/optics/camera_io.h"
#include "testing/test_support.h"

namespace omniguide::sim {
namespace {

TEST(PreviewTest, RendersTheFig38Set) {
  const optics::TwoMirrorCamera camera =
      *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
  const PreviewImages images = RenderDesignPreview(camera, StandardPreviewWorld());
  for (const cv::Mat* image :
       {&images.perspective, &images.mirror1, &images.mirror2, &images.composite}) {
    ASSERT_EQ(image->size(), cv::Size(1600, 1200));
    EXPECT_GT(cv::mean(*image)[1], 20.0);
  }
  const Eigen::Vector2d c = camera.principal_point();
  const double r2 = camera.rim_image_radius_px(optics::MirrorId::kMirror2);
  const double r1 = camera.rim_image_radius_px(optics::MirrorId::kMirror1);
  // Mirror 2 alone is dark outside its disc; the composite shows Mirror 1 there.
  const cv::Point outside_m2(static_cast<int>(c.x() + 0.5 * (r1 + r2)), static_cast<int>(c.y()));
  EXPECT_LT(cv::norm(images.mirror2.at<cv::Vec3b>(outside_m2)), 30.0);
  EXPECT_EQ(images.composite.at<cv::Vec3b>(outside_m2), images.mirror1.at<cv::Vec3b>(outside_m2));
  // Inside Mirror 2's disc, Mirror 1 alone shows its own (normally hidden) centre.
  const cv::Point inside_m2(static_cast<int>(c.x() + 0.7 * r2), static_cast<int>(c.y()));
  EXPECT_EQ(images.composite.at<cv::Vec3b>(inside_m2), images.mirror2.at<cv::Vec3b>(inside_m2));
  EXPECT_NE(images.composite.at<cv::Vec3b>(inside_m2), images.mirror1.at<cv::Vec3b>(inside_m2));
  // The perspective view has sky at the top and ground at the bottom.
  const cv::Vec3b sky = images.perspective.at<cv::Vec3b>(10, 800),
                  ground = images.perspective.at<cv::Vec3b>(1190, 800);
  EXPECT_GT(sky[0], sky[2]);  // bluish
  EXPECT_NE(sky, ground);
}

}  // namespace
}  // namespace omniguide::sim
