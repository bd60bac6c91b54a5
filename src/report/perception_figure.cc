#include "omniguide/report/perception_figure.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>

#include "omniguide/core/units.h"

namespace omniguide::report {
namespace {

const cv::Scalar kLateral(255, 255, 0);   // cyan
const cv::Scalar kFrontal(0, 220, 255);   // yellow
const cv::Scalar kCurbTint(255, 0, 255);  // magenta
const cv::Scalar kPoint1(0, 0, 255);      // red: Mirror 1
const cv::Scalar kPoint2(0, 128, 255);    // orange: Mirror 2
const cv::Scalar kLine(0, 255, 0);        // green
const cv::Scalar kHand(255, 128, 0);      // blue-ish
const cv::Scalar kThesis(255, 255, 255);

void DrawWindow(cv::Mat& image, const vision::PixelWindow& w, const cv::Scalar& colour,
                int thickness) {
  if (w.pixel_count == 0) return;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(w.mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(image, contours, -1, colour, thickness, cv::LINE_AA, cv::noArray(), INT_MAX,
                   w.bounds.tl());
}

void TintCurb(cv::Mat& image, const cv::Mat& frame, const vision::PixelWindow& w,
              const vision::CurbColours& colours) {
  for (int v = 0; v < w.bounds.height; ++v) {
    for (int u = 0; u < w.bounds.width; ++u) {
      if (!w.mask.at<uchar>(v, u)) continue;
      const cv::Point p(w.bounds.x + u, w.bounds.y + v);
      if (!colours.IsCurb(vision::ToHsi(frame.at<cv::Vec3b>(p)))) continue;
      cv::Vec3b& out = image.at<cv::Vec3b>(p);
      for (int k = 0; k < 3; ++k) out[k] = static_cast<uchar>(0.5 * out[k] + 0.5 * kCurbTint[k]);
    }
  }
}

// The fitted line (base frame) projected into both mirrors as polylines.
void DrawLine(cv::Mat& image, const optics::TwoMirrorCamera& camera,
              const vision::LineMeasurement& m, double half_length, const cv::Scalar& colour) {
  if (!m.found || m.kept.empty()) return;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : m.kept) centre += p;
  centre /= static_cast<double>(m.kept.size());
  const Eigen::Vector2d direction(std::cos(m.gamma), std::sin(m.gamma));
  const Pose3 T_cam_base = camera.T_base_cam().inverse();
  for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
    std::vector<cv::Point> polyline;
    for (int k = -20; k <= 20; ++k) {
      const Eigen::Vector2d p = centre + (half_length * k / 20.0) * direction;
      const std::optional<Eigen::Vector2d> q =
          camera.Project(T_cam_base * Eigen::Vector3d(p.x(), p.y(), 0.0), id);
      if (q) {
        polyline.emplace_back(static_cast<int>(std::lround(q->x())),
                              static_cast<int>(std::lround(q->y())));
      } else if (!polyline.empty()) {
        cv::polylines(image, polyline, false, colour, 2, cv::LINE_AA);
        polyline.clear();
      }
    }
    if (polyline.size() > 1) cv::polylines(image, polyline, false, colour, 2, cv::LINE_AA);
  }
}

void DrawPoints(cv::Mat& image, const vision::LineMeasurement& m, int radius) {
  for (const vision::GuideLinePoint& p : m.points) {
    const cv::Point p1(static_cast<int>(std::lround(p.pixel1.x())),
                       static_cast<int>(std::lround(p.pixel1.y())));
    const cv::Point p2(static_cast<int>(std::lround(p.pixel2.x())),
                       static_cast<int>(std::lround(p.pixel2.y())));
    cv::line(image, p2, p1, cv::Scalar(200, 200, 200), 1, cv::LINE_AA);  // same azimuth
    cv::circle(image, p1, radius, kPoint1, -1, cv::LINE_AA);
    cv::circle(image, p2, radius, kPoint2, -1, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat RenderPerceptionFigure(const cv::Mat& frame, const vision::TeachPerception& perception,
                               const vision::PerceptionResult& result,
                               const std::vector<vision::ThesisWindow>& thesis_windows,
                               const PerceptionFigureOptions& options) {
  cv::Mat image = frame.clone();
  const optics::TwoMirrorCamera& camera = perception.camera();
  if (image.empty() || image.type() != CV_8UC3) return image;
  const bool fits = image.cols == camera.config().width && image.rows == camera.config().height;
  // Sizes scale with the image so the figure reads the same at any resolution.
  const double scale = image.rows / 1200.0;
  const int thick = std::max(1, static_cast<int>(std::lround(2 * scale)));
  const int dot = std::max(1, static_cast<int>(std::lround(3 * scale)));
  if (fits) {
    const vision::GuideLineOptions& gl = perception.options().guide_line;
    const auto lateral =
        vision::ToPixelWindows(vision::WindowOverGround(vision::LateralGround(gl), camera), camera);
    const auto frontal =
        vision::ToPixelWindows(vision::WindowOverGround(vision::FrontalGround(gl), camera), camera);
    if (options.show_classification) {
      for (const auto& w : lateral) TintCurb(image, frame, w, perception.colours());
    }
    for (const auto& w : lateral) DrawWindow(image, w, kLateral, thick);
    for (const auto& w : frontal) DrawWindow(image, w, kFrontal, thick);
    // Hand regions: their sample grid, faint; detected blobs, solid.
    for (int k = 0; k < vision::kEnclosureRegionCount; ++k) {
      const auto region = static_cast<vision::EnclosureRegion>(k);
      for (const cv::Point& p : perception.hand_detector().region_pixels(region)) {
        cv::Vec3b& out = image.at<cv::Vec3b>(p);
        for (int c = 0; c < 3; ++c) out[c] = static_cast<uchar>(0.6 * out[c] + 0.4 * kHand[c]);
      }
      const vision::RegionDetection& det = result.hand.regions[k];
      if (!det.hand) continue;
      for (const cv::Point& p : det.blob_pixels) cv::circle(image, p, dot, kHand, -1);
      // The fitted ellipse's extent in the image: the blob's bounding box.
      cv::rectangle(image, cv::boundingRect(det.blob_pixels), kHand, thick);
      cv::putText(image, vision::ToString(region), cv::boundingRect(det.blob_pixels).tl(),
                  cv::FONT_HERSHEY_SIMPLEX, 0.8 * scale, kHand, thick, cv::LINE_AA);
    }
    // Lines first, so the measured points stay visible on top of them.
    DrawLine(image, camera, result.guide_line, options.line_half_length, kLine);
    DrawLine(image, camera, result.guide_line.front, options.line_half_length, kFrontal);
    DrawPoints(image, result.guide_line, dot);
    DrawPoints(image, result.guide_line.front, dot);
  }
  for (const vision::ThesisWindow& w : thesis_windows) {
    for (const cv::Rect& r : {w.small, w.big}) {
      cv::rectangle(image, r, kThesis, 1, cv::LINE_8);
    }
    cv::putText(image, "thesis " + w.name, w.big.tl() + cv::Point(2, -4), cv::FONT_HERSHEY_PLAIN,
                1.0 * scale, kThesis, 1, cv::LINE_AA);
  }
  // Summary, top-left.
  std::vector<std::string> lines;
  char buffer[160];
  const vision::GuideLineResult& g = result.guide_line;
  if (g.found) {
    std::snprintf(buffer, sizeof buffer, "guide line: gamma %.2f deg, d %.3f m (%zu/%zu points)",
                  RadToDeg(g.gamma), g.distance, g.kept.size(), g.points.size());
  } else {
    std::snprintf(buffer, sizeof buffer, "no guide line: %s", g.reason.c_str());
  }
  lines.emplace_back(buffer);
  if (g.ahead) {
    std::snprintf(buffer, sizeof buffer, "curb ahead at %.2f m (corner)", g.ahead_distance);
    lines.emplace_back(buffer);
  }
  lines.push_back(std::string("hand: ") + vision::ToString(result.hand.sighting));
  std::snprintf(buffer, sizeof buffer, "window intensity %.1f (base %.1f)", result.intensity,
                perception.base_intensity());
  lines.emplace_back(buffer);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const cv::Point at(static_cast<int>(12 * scale), static_cast<int>((32 + 30 * i) * scale));
    cv::putText(image, lines[i], at, cv::FONT_HERSHEY_SIMPLEX, 0.75 * scale, cv::Scalar(0, 0, 0),
                thick + 2, cv::LINE_AA);
    cv::putText(image, lines[i], at, cv::FONT_HERSHEY_SIMPLEX, 0.75 * scale,
                cv::Scalar(255, 255, 255), thick, cv::LINE_AA);
  }
  return image;
}

void DrawObstacles(cv::Mat& figure, const vision::ObstacleDetectionResult& obstacles) {
  if (figure.empty() || figure.type() != CV_8UC3) return;
  const cv::Scalar kBottom(0, 255, 0), kTop(255, 0, 255), kOpen(160, 160, 160);
  const double scale = figure.rows / 1200.0;
  const int dot = std::max(1, static_cast<int>(std::lround(2 * scale)));
  for (const vision::DetectedObstacle& d : obstacles.obstacles) {
    cv::Point label(0, 0);
    for (const vision::OutlineScan& s : d.scans) {
      for (int m = 0; m < 2; ++m) {
        const cv::Point bottom(static_cast<int>(std::lround(s.bottom_pixel[m].x())),
                               static_cast<int>(std::lround(s.bottom_pixel[m].y())));
        const cv::Point top(static_cast<int>(std::lround(s.top_pixel[m].x())),
                            static_cast<int>(std::lround(s.top_pixel[m].y())));
        cv::circle(figure, bottom, dot, kBottom, cv::FILLED, cv::LINE_AA);
        cv::circle(figure, top, dot, s.top ? kTop : kOpen, cv::FILLED, cv::LINE_AA);
        if (m == 0 && (label == cv::Point(0, 0) || bottom.y > label.y)) label = bottom;
      }
    }
    const vision::ObstacleMeasurement& o = d.measurement;
    const std::string text =
        fmt::format("D0 {:.2f} m  y {:+.2f}..{:+.2f}  h {}{:.2f}{}", o.nearest_distance, o.y_right,
                    o.y_left, d.height_open ? ">=" : "", o.height,
                    o.flat       ? " flat"
                    : d.blocking ? " BLOCKING"
                                 : "");
    cv::putText(figure, text, label + cv::Point(10, static_cast<int>(30 * scale)),
                cv::FONT_HERSHEY_SIMPLEX, 0.6 * scale, cv::Scalar(0, 0, 0),
                std::max(2, static_cast<int>(4 * scale)), cv::LINE_AA);
    cv::putText(figure, text, label + cv::Point(10, static_cast<int>(30 * scale)),
                cv::FONT_HERSHEY_SIMPLEX, 0.6 * scale, d.blocking ? cv::Scalar(0, 0, 255) : kBottom,
                std::max(1, static_cast<int>(2 * scale)), cv::LINE_AA);
  }
}

}  // namespace omniguide::report
