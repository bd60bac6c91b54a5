#include "omniguide/calib/checkerboard_views.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "testing/test_support.h"

namespace omniguide::calib {
namespace {

using testing::SourcePath;

// Writes `text` to a scratch file and returns its path.
std::filesystem::path Scratch(const std::string& name, const std::string& text) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("omniguide_views_" + name + ".xml");
  std::ofstream(path) << text;
  return path;
}

// A FileStorage file with one view of `object` (3-vectors) and `image` (2-vectors) points.
std::string OneView(const std::string& object_rows, const std::string& object_data,
                    const std::string& image_rows, const std::string& image_data,
                    const std::string& size = "640 480") {
  return "<?xml version=\"1.0\"?>\n<opencv_storage>\n<objectPoints>\n"
         "  <_ type_id=\"opencv-matrix\"><rows>" +
         object_rows + "</rows><cols>1</cols><dt>\"3d\"</dt><data>" + object_data +
         "</data></_></objectPoints>\n<imagePoints>\n"
         "  <_ type_id=\"opencv-matrix\"><rows>" +
         image_rows + "</rows><cols>1</cols><dt>\"2d\"</dt><data>" + image_data +
         "</data></_></imagePoints>\n<imageSize>" + size + "</imageSize>\n</opencv_storage>\n";
}

const char* kFourCorners3 = "0 0 0 0.1 0 0 0 0.1 0 0.1 0.1 0";
const char* kFourCorners2 = "10 10 20 10 10 20 20 20";

TEST(CheckerboardViewsTest, ReadsOpenCvsSingleCameraSample) {
  const Expected<CheckerboardViews> views =
      ReadCheckerboardViews(SourcePath("data/opencv_omnidir/omni_calib_data.xml"));
  ASSERT_TRUE(views) << views.error().message;
  EXPECT_EQ(views->image_size.width, 1280);
  EXPECT_EQ(views->image_size.height, 960);
  ASSERT_EQ(views->object_points.size(), 15u);  // NOTICE.md: 15 views of a 6×9 board
  ASSERT_EQ(views->image_points.size(), 15u);
  EXPECT_EQ(views->corner_count(), 15u * 54u);
  // The board lies in its z = 0 plane with 0.2 m squares; the detections inside the image.
  for (std::size_t v = 0; v < 15; ++v) {
    for (std::size_t i = 0; i < views->object_points[v].size(); ++i) {
      EXPECT_EQ(views->object_points[v][i].z(), 0.0);
      const Eigen::Vector2d& px = views->image_points[v][i];
      EXPECT_GE(px.x(), 0.0);
      EXPECT_LT(px.x(), 1280.0);
      EXPECT_GE(px.y(), 0.0);
      EXPECT_LT(px.y(), 960.0);
    }
  }
  EXPECT_NEAR((views->object_points[0][1] - views->object_points[0][0]).norm(), 0.2, 1e-12);
  // The file's first detection, as stored (float in the file, exact in double).
  EXPECT_NEAR(views->image_points[0][0].x(), 675.490112, 1e-4);
  EXPECT_NEAR(views->image_points[0][0].y(), 258.054169, 1e-4);
}

TEST(CheckerboardViewsTest, ReadsOpenCvsStereoSample) {
  const Expected<StereoCheckerboardViews> views =
      ReadStereoCheckerboardViews(SourcePath("data/opencv_omnidir/omni_stereocalib_data.xml"));
  ASSERT_TRUE(views) << views.error().message;
  EXPECT_EQ(views->image_size1.width, 704);
  EXPECT_EQ(views->image_size2.height, 576);
  EXPECT_EQ(views->object_points.size(), 39u);
  EXPECT_EQ(views->image_points1.size(), 39u);
  EXPECT_EQ(views->image_points2.size(), 39u);
  // Not a single-camera file: its image points have other keys.
  const Expected<CheckerboardViews> single =
      ReadCheckerboardViews(SourcePath("data/opencv_omnidir/omni_stereocalib_data.xml"));
  ASSERT_FALSE(single);
  EXPECT_NE(single.error().message.find("imageSize"), std::string::npos);
}

TEST(CheckerboardViewsTest, BadFilesAreRefusedNamingTheKeyAndTheView) {
  const auto refused = [](const std::filesystem::path& path, const std::string& expected) {
    const Expected<CheckerboardViews> views = ReadCheckerboardViews(path);
    ASSERT_FALSE(views) << path;
    EXPECT_EQ(views.error().code, ErrorCode::kInvalidInput);
    EXPECT_NE(views.error().message.find(expected), std::string::npos) << views.error().message;
    EXPECT_NE(views.error().message.find(path.string()), std::string::npos);
  };
  ASSERT_TRUE(
      ReadCheckerboardViews(Scratch("good", OneView("4", kFourCorners3, "4", kFourCorners2))));
  refused("/nonexistent/views.xml", "no such file");
  refused(Scratch("garbage", "<?xml version=\"1.0\"?>\n<opencv_storage><objectPoints>"),
          "not an OpenCV FileStorage file");
  refused(Scratch("counts", OneView("4", kFourCorners3, "5", "10 10 20 10 10 20 20 20 30 30")),
          "imagePoints[0]: 5 points, objectPoints[0] has 4");
  refused(Scratch("few", OneView("3", "0 0 0 0.1 0 0 0 0.1 0", "3", "10 10 20 10 10 20")),
          "objectPoints[0]: 3 corners, at least 4 needed");
  refused(Scratch("nan", OneView("4", kFourCorners3, "4", "10 10 20 10 .nan 20 20 20")),
          "imagePoints[0]: point 2 is not finite");
  refused(Scratch("size", OneView("4", kFourCorners3, "4", kFourCorners2, "0 480")),
          "imageSize: 0x480 px is not a positive image size");
  std::string no_size = OneView("4", kFourCorners3, "4", kFourCorners2);
  no_size.erase(no_size.find("<imageSize>"), std::string("<imageSize>640 480</imageSize>").size());
  refused(Scratch("nosize", no_size), "imageSize: missing");
}

}  // namespace
}  // namespace omniguide::calib
