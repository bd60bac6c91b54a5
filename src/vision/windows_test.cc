#include "omniguide/vision/windows.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "omniguide/core/pose.h"
#include "omniguide/core/units.h"
#include "omniguide/optics/camera_io.h"
#include "testing/test_support.h"

namespace omniguide::vision {
namespace {

optics::TwoMirrorCamera Camera() {
  return *optics::LoadCameraYaml(testing::SourcePath("config/thesis_camera.yaml"));
}

TEST(WindowsTest, MaskPixelsLieInsideTheAngles) {
  // Every pixel of a window's mask back-projects to an azimuth and elevation inside it.
  const optics::TwoMirrorCamera camera = Camera();
  AngularWindow window;
  window.azimuth_begin = DegToRad(150.0);
  window.azimuth_end = DegToRad(215.0);  // passes ±180°
  window.elevation = {std::pair{DegToRad(-30.0), DegToRad(-10.0)},
                      std::pair{DegToRad(-30.0), DegToRad(-10.0)}};
  const std::array<PixelWindow, 2> pixels = ToPixelWindows(window, camera);
  for (const PixelWindow& w : pixels) {
    ASSERT_GT(w.pixel_count, 100);
    int checked = 0;
    for (int v = 0; v < w.bounds.height; v += 3) {
      for (int u = 0; u < w.bounds.width; u += 3) {
        if (!w.mask.at<uchar>(v, u)) continue;
        const std::optional<optics::MirrorRay> ray =
            camera.BackProject(Eigen::Vector2d(w.bounds.x + u, w.bounds.y + v), w.mirror);
        ASSERT_TRUE(ray.has_value());
        const double elevation = ray->elevation;
        EXPECT_GE(elevation, DegToRad(-30.0) - 1e-3);
        EXPECT_LE(elevation, DegToRad(-10.0) + 1e-3);
        EXPECT_TRUE(window.ContainsAzimuth(ray->azimuth) ||
                    std::abs(WrapAngle(ray->azimuth - window.azimuth_begin)) < 1e-2 ||
                    std::abs(WrapAngle(ray->azimuth - window.azimuth_end)) < 1e-2);
        ++checked;
      }
    }
    EXPECT_GT(checked, 10);
  }
  // An elevation range a mirror does not show gives that mirror an empty window.
  AngularWindow sky = window;
  sky.elevation = {std::pair{DegToRad(60.0), DegToRad(70.0)},
                   std::pair{DegToRad(60.0), DegToRad(70.0)}};
  for (const PixelWindow& w : ToPixelWindows(sky, camera)) EXPECT_EQ(w.pixel_count, 0);
}

TEST(WindowsTest, GroundWindowContainsTheGround) {
  // Ground points inside the rectangle project into the window's masks in both mirrors.
  const optics::TwoMirrorCamera camera = Camera();
  const GroundRectangle ground{-0.5, 1.0, -2.0, -0.6};
  const std::array<PixelWindow, 2> pixels =
      ToPixelWindows(WindowOverGround(ground, camera), camera);
  const Pose3 T_cam_base = camera.T_base_cam().inverse();
  int inside = 0, total = 0;
  for (double x = ground.x_min; x <= ground.x_max; x += 0.1) {
    for (double y = ground.y_min; y <= ground.y_max; y += 0.1) {
      for (const PixelWindow& w : pixels) {
        const std::optional<Eigen::Vector2d> q =
            camera.Project(T_cam_base * Eigen::Vector3d(x, y, 0.0), w.mirror);
        if (!q) continue;
        ++total;
        const cv::Point p(static_cast<int>(std::lround(q->x())) - w.bounds.x,
                          static_cast<int>(std::lround(q->y())) - w.bounds.y);
        if (p.x >= 0 && p.y >= 0 && p.x < w.bounds.width && p.y < w.bounds.height &&
            w.mask.at<uchar>(p)) {
          ++inside;
        }
      }
    }
  }
  ASSERT_GT(total, 50);
  EXPECT_GE(inside, total - 2);  // rounding at the rim
}

TEST(WindowsTest, ThesisRectanglesLoadAndBadFilesAreRefused) {
  const Expected<std::vector<ThesisWindow>> windows =
      LoadThesisWindows(testing::SourcePath("config/thesis_windows.yaml"));
  ASSERT_TRUE(windows) << windows.error().message;
  ASSERT_EQ(windows->size(), 3u);
  EXPECT_EQ((*windows)[0].name, "lateral");
  EXPECT_EQ((*windows)[0].small, cv::Rect(701, 713, 54, 46));
  EXPECT_EQ((*windows)[0].big, cv::Rect(463, 932, 222, 184));
  const std::string bad = ::testing::TempDir() + "/bad_windows.yaml";
  std::ofstream(bad) << "version: 1\nwindows:\n  - {name: x, azimuth_deg: [0, 10], small: [10, 10, "
                        "5, 20], big: [0, 0, 10, 10]}\n";
  const Expected<std::vector<ThesisWindow>> refused = LoadThesisWindows(bad);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("small"), std::string::npos) << refused.error().message;
  std::ofstream(bad) << "version: 1\nwindow: []\n";
  EXPECT_FALSE(LoadThesisWindows(bad));
}

}  // namespace
}  // namespace omniguide::vision
