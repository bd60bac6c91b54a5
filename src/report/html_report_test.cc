#include "omniguide/report/html_report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "omniguide/core/text_io.h"

namespace omniguide::report {
namespace {

namespace fs = std::filesystem;

class HtmlReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("omniguide_html_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(HtmlReportTest, EmbedsFiguresAndExplainsEveryField) {
  // A real PNG and a file of three bytes, whose base64 is known ("abc" -> "YWJj").
  const cv::Mat image(4, 6, CV_8UC3, cv::Scalar(10, 200, 30));
  ASSERT_TRUE(cv::imwrite((dir_ / "map_planned.png").string(), image));
  ASSERT_TRUE(WriteFileAtomically(dir_ / "avoidance_1.png", "abc").ok());
  ReportInputs inputs;
  inputs.world_path = "w.yaml";
  inputs.world_yaml = "name: <script>alert(1)</script> & more\n";
  inputs.camera_path = "c.yaml";
  inputs.camera_yaml = "version: 1\n";
  inputs.phases.push_back({"Teach",
                           R"({"completed": true, "reason": "", "distance_m": 16.2,
                               "curb_contacts": 0, "min_obstacle_clearance_m": null,
                               "log": ["   0.00 s  calibrated", "  37.00 s  hand <done>"]})",
                           {dir_ / "map_planned.png", dir_ / "avoidance_1.png"}});
  inputs.phases.push_back({"Guide",
                           R"({"completed": false, "reason": "person lost", "obstacles":
                               [{"type": "box", "robot_clearance_m": 0.41}], "frobs": 3})",
                           {}});
  const Expected<std::string> html = RenderHtmlReport(inputs);
  ASSERT_TRUE(html) << html.error().message;
  // Self-contained: the figures are data URIs, nothing else is referred to.
  EXPECT_NE(html->find("src=\"data:image/png;base64,YWJj\""), std::string::npos);
  EXPECT_EQ(html->find("src=\"http"), std::string::npos);
  EXPECT_EQ(html->find("href=\"http"), std::string::npos);
  // Text from files is escaped, never markup.
  EXPECT_EQ(html->find("<script>alert"), std::string::npos);
  EXPECT_NE(html->find("&lt;script&gt;alert(1)&lt;/script&gt; &amp; more"), std::string::npos);
  EXPECT_NE(html->find("hand &lt;done&gt;"), std::string::npos);
  // Values as people read them, each with its meaning; a field the page does not know is
  // marked, so the page test catches a mission writing a field nobody explained.
  EXPECT_NE(html->find("16.200"), std::string::npos);
  EXPECT_NE(html->find(FieldMeaning("curb_contacts")), std::string::npos);
  EXPECT_NE(html->find("stopped: person lost"), std::string::npos);
  EXPECT_NE(html->find("<th>robot_clearance_m</th>"), std::string::npos);
  EXPECT_NE(html->find("0.410"), std::string::npos);
  const std::size_t frobs = html->find("<code>frobs</code>");
  ASSERT_NE(frobs, std::string::npos);
  EXPECT_LT(html->find("unexplained\">not explained", frobs) - frobs, 200u);
  EXPECT_EQ(html->find("unexplained"), html->find("unexplained", frobs)) << "only frobs";
  EXPECT_NE(html->find(FigureCaption("avoidance_1.png")), std::string::npos);
  // The verdict row comes first, whatever order the file has.
  EXPECT_LT(html->find("<code>completed</code>"), html->find("<code>distance_m</code>"));
}

TEST_F(HtmlReportTest, NamesWhatItCannotRead) {
  ReportInputs inputs;
  inputs.phases.push_back({"Teach", "{not json", {}});
  Expected<std::string> html = RenderHtmlReport(inputs);
  ASSERT_FALSE(html);
  EXPECT_NE(html.error().message.find("Teach: the summary is not JSON"), std::string::npos);
  inputs.phases[0] = {"Guide", "{}", {dir_ / "gone.png"}};
  html = RenderHtmlReport(inputs);
  ASSERT_FALSE(html);
  EXPECT_NE(html.error().message.find("gone.png"), std::string::npos);
}

TEST(HtmlReportCaptionsTest, EveryFigureTheMissionsWriteHasACaption) {
  for (const char* name : {"map_recorded.png", "map_planned.png", "map_uncorrected.png",
                           "map_model_only.png", "map_errors.png", "guide_path.png",
                           "guide_gap.png", "guide_speed.png", "avoidance_12.png"}) {
    EXPECT_FALSE(FigureCaption(name).empty()) << name;
  }
  EXPECT_TRUE(FigureCaption("holiday.png").empty());
  EXPECT_TRUE(FieldMeaning("frobs").empty());
}

}  // namespace
}  // namespace omniguide::report
