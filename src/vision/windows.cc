#include "omniguide/vision/windows.h"

#include <algorithm>
#include <cmath>

#include "core/strict_yaml.h"
#include "omniguide/core/pose.h"
#include "omniguide/core/text_io.h"
#include "omniguide/core/units.h"

namespace omniguide::vision {
namespace {

int MirrorIndex(optics::MirrorId id) { return id == optics::MirrorId::kMirror1 ? 0 : 1; }

// Elevation (rad) of a CCS point seen from O_k.
double ElevationFrom(const Eigen::Vector3d& focus, const Eigen::Vector3d& p_ccs) {
  const Eigen::Vector3d q = p_ccs - focus;
  return std::atan2(q.z(), q.head<2>().norm());
}

}  // namespace

bool AngularWindow::IsValid(std::string* error) const {
  const auto fail = [&](const char* reason) {
    if (error) *error = reason;
    return false;
  };
  if (!std::isfinite(azimuth_begin) || !std::isfinite(azimuth_end) ||
      !(azimuth_end > azimuth_begin) || azimuth_end - azimuth_begin > 2.0 * kPi) {
    return fail("window azimuths: need begin < end within one turn");
  }
  for (const auto& [low, high] : elevation) {
    if (!std::isfinite(low) || !std::isfinite(high) || low > high) {
      return fail("window elevations: need low <= high");
    }
  }
  return true;
}

bool AngularWindow::ContainsAzimuth(double azimuth) const {
  // Offset from the window's start, counter-clockwise, in [0, 2π).
  double offset = std::fmod(azimuth - azimuth_begin, 2.0 * kPi);
  if (offset < 0.0) offset += 2.0 * kPi;
  return offset <= azimuth_end - azimuth_begin;
}

std::array<PixelWindow, 2> ToPixelWindows(const AngularWindow& window,
                                          const optics::TwoMirrorCamera& camera) {
  std::array<PixelWindow, 2> out;
  if (!window.IsValid(nullptr)) return out;
  const Eigen::Vector2d centre = camera.principal_point();
  const double f = camera.focal_length_px();
  const cv::Rect image(0, 0, camera.config().width, camera.config().height);
  for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
    PixelWindow& pw = out[MirrorIndex(id)];
    pw.mirror = id;
    const optics::HyperbolicMirror& mirror = camera.mirror(id);
    const auto [visible_low, visible_high] = camera.visible_elevation_range(id);
    const double low = std::max(window.elevation[MirrorIndex(id)].first, visible_low);
    const double high = std::min(window.elevation[MirrorIndex(id)].second, visible_high);
    if (!(low < high)) continue;
    double r_inner = f * mirror.ImageTangentFromElevation(low);
    double r_outer = f * mirror.ImageTangentFromElevation(high);
    if (r_inner > r_outer) std::swap(r_inner, r_outer);
    // Bounds: the annular sector's extreme points (corners and axis crossings).
    double u_min = 1e18, u_max = -1e18, v_min = 1e18, v_max = -1e18;
    const int steps = 64;
    for (int k = 0; k <= steps; ++k) {
      const double theta =
          window.azimuth_begin + (window.azimuth_end - window.azimuth_begin) * k / steps;
      for (const double r : {r_inner, r_outer}) {
        const double u = centre.x() + r * std::sin(theta), v = centre.y() + r * std::cos(theta);
        u_min = std::min(u_min, u), u_max = std::max(u_max, u);
        v_min = std::min(v_min, v), v_max = std::max(v_max, v);
      }
    }
    cv::Rect bounds(static_cast<int>(std::floor(u_min)), static_cast<int>(std::floor(v_min)),
                    static_cast<int>(std::ceil(u_max) - std::floor(u_min)) + 1,
                    static_cast<int>(std::ceil(v_max) - std::floor(v_min)) + 1);
    bounds &= image;
    if (bounds.area() == 0) continue;
    pw.bounds = bounds;
    pw.mask = cv::Mat::zeros(bounds.size(), CV_8UC1);
    const double r_inner2 = r_inner * r_inner, r_outer2 = r_outer * r_outer;
    for (int row = 0; row < bounds.height; ++row) {
      const double dv = bounds.y + row - centre.y();
      uchar* m = pw.mask.ptr<uchar>(row);
      for (int col = 0; col < bounds.width; ++col) {
        const double du = bounds.x + col - centre.x();
        const double r2 = du * du + dv * dv;
        if (r2 < r_inner2 || r2 > r_outer2) continue;
        if (!window.ContainsAzimuth(std::atan2(du, dv))) continue;
        m[col] = 255;
        ++pw.pixel_count;
      }
    }
    if (pw.pixel_count == 0) pw = PixelWindow{id, {}, {}, 0};
  }
  return out;
}

AngularWindow WindowOverGround(const GroundRectangle& ground,
                               const optics::TwoMirrorCamera& camera) {
  const Pose3 T_cam_base = camera.T_base_cam().inverse();
  std::vector<Eigen::Vector3d> boundary;
  const int steps = 32;
  for (int k = 0; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    const double x = ground.x_min + s * (ground.x_max - ground.x_min);
    const double y = ground.y_min + s * (ground.y_max - ground.y_min);
    boundary.push_back(T_cam_base * Eigen::Vector3d(x, ground.y_min, 0.0));
    boundary.push_back(T_cam_base * Eigen::Vector3d(x, ground.y_max, 0.0));
    boundary.push_back(T_cam_base * Eigen::Vector3d(ground.x_min, y, 0.0));
    boundary.push_back(T_cam_base * Eigen::Vector3d(ground.x_max, y, 0.0));
  }
  // Azimuths unwrapped around the rectangle centre's azimuth.
  const Eigen::Vector3d mid =
      T_cam_base * Eigen::Vector3d(0.5 * (ground.x_min + ground.x_max),
                                   0.5 * (ground.y_min + ground.y_max), 0.0);
  const double azimuth_mid = std::atan2(mid.x(), mid.y());
  AngularWindow window;
  double offset_min = 0.0, offset_max = 0.0;
  std::array<std::pair<double, double>, 2> elevation{std::pair{1e9, -1e9}, std::pair{1e9, -1e9}};
  for (const Eigen::Vector3d& p : boundary) {
    const double offset = WrapAngle(std::atan2(p.x(), p.y()) - azimuth_mid);
    offset_min = std::min(offset_min, offset), offset_max = std::max(offset_max, offset);
    for (const optics::MirrorId id : {optics::MirrorId::kMirror1, optics::MirrorId::kMirror2}) {
      auto& [low, high] = elevation[MirrorIndex(id)];
      const double e = ElevationFrom(camera.focus(id), p);
      low = std::min(low, e), high = std::max(high, e);
    }
  }
  window.azimuth_begin = azimuth_mid + offset_min;
  window.azimuth_end = azimuth_mid + offset_max;
  window.elevation = elevation;
  return window;
}

Expected<std::vector<ThesisWindow>> LoadThesisWindows(const std::string& path) {
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  Expected<YAML::Node> node = yaml::Parse(*text, path);
  if (!node) return node.error();
  const yaml::Object root(*node, path, "");
  if (Status s = root.CheckKeys({"version", "windows"}); !s) return s.error();
  Expected<std::vector<yaml::Object>> children = root.Children("windows");
  if (!children) return children.error();
  std::vector<ThesisWindow> windows;
  for (const yaml::Object& child : *children) {
    if (Status s = child.CheckKeys({"name", "azimuth_deg", "small", "big"}); !s) return s.error();
    ThesisWindow w;
    Expected<std::string> name = child.String("name");
    if (!name) return name.error();
    w.name = *name;
    Expected<std::vector<double>> azimuth = child.Numbers("azimuth_deg", 2);
    if (!azimuth) return azimuth.error();
    w.azimuth_begin_deg = (*azimuth)[0];
    w.azimuth_end_deg = (*azimuth)[1];
    for (const char* key : {"small", "big"}) {
      Expected<std::vector<double>> corners = child.Numbers(key, 4);
      if (!corners) return corners.error();
      const std::vector<double>& c = *corners;
      if (!(c[2] > c[0] && c[3] > c[1]) || c[0] < 0 || c[1] < 0) {
        return child.Fail(key,
                          "corners must be [left, top, right, bottom] with right > left, "
                          "bottom > top, all >= 0");
      }
      const cv::Rect rect(static_cast<int>(c[0]), static_cast<int>(c[1]),
                          static_cast<int>(c[2] - c[0]), static_cast<int>(c[3] - c[1]));
      (std::string_view(key) == "small" ? w.small : w.big) = rect;
    }
    windows.push_back(w);
  }
  if (windows.empty()) return root.Fail("windows", "no windows listed");
  return windows;
}

}  // namespace omniguide::vision
