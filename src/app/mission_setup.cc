#include "omniguide/app/mission_setup.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "app/verbs.h"
#include "omniguide/app/support.h"
#include "omniguide/calib/calibration_io.h"
#include "omniguide/core/text_io.h"
#include "omniguide/optics/camera_io.h"

namespace omniguide::app {

Expected<RobotInputs> LoadRobotInputs(const std::string& camera_path,
                                      const std::string& odometer_data,
                                      const std::string& calibration_path) {
  std::string camera_file = camera_path;
  if (camera_file.empty()) {
    Expected<std::string> found = support::DefaultCameraPath();
    if (!found) return found.error();
    camera_file = *found;
  }
  Expected<optics::TwoMirrorCamera> camera = optics::LoadCameraYaml(camera_file);
  if (!camera) return camera.error();
  Expected<std::string> camera_text = ReadFile(camera_file);
  if (!camera_text) return camera_text.error();
  std::string odometer_path = odometer_data;
  if (odometer_path.empty()) {
    Expected<std::string> found =
        support::ShippedFile("data/thesis/odometer_table_4_1.csv", "--odometer-data");
    if (!found) return found.error();
    odometer_path = *found;
  }
  Expected<calib::OdometerSamples> samples = calib::ReadOdometerCsv(odometer_path);
  if (!samples) return samples.error();
  Expected<calib::OdometerCalibration> odometer = calib::CalibrateOdometer(*samples, {});
  if (!odometer) return odometer.error();
  optics::TwoMirrorCamera design = camera->Nominal();
  if (!calibration_path.empty()) {
    OMNIGUIDE_ASSIGN_OR_RETURN(const calib::CameraCalibration calibration,
                               calib::LoadCalibrationYaml(calibration_path));
    OMNIGUIDE_ASSIGN_OR_RETURN(design,
                               calib::ApplyCalibration(design, calibration, calibration_path));
  }
  return RobotInputs{camera_file, std::move(*camera_text), std::move(*camera), std::move(design),
                     std::move(*odometer)};
}

Expected<MissionInputs> LoadMissionInputs(const std::string& world_path,
                                          const std::string& camera_path,
                                          const std::string& odometer_data,
                                          const std::string& calibration_path) {
  Expected<sim::World> world = sim::LoadWorldYaml(world_path);
  if (!world) return world.error();
  OMNIGUIDE_ASSIGN_OR_RETURN(RobotInputs robot,
                             LoadRobotInputs(camera_path, odometer_data, calibration_path));
  return MissionInputs{world_path,
                       std::move(*world),
                       std::move(robot.camera_path),
                       std::move(robot.camera_yaml),
                       std::move(robot.camera),
                       std::move(robot.perception_camera),
                       std::move(robot.odometer)};
}

double DistanceToPath(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& p,
                      std::size_t& hint) {
  // Search near the last match first (the run moves along the path), then widen.
  double best = 1e18;
  std::size_t best_i = hint;
  const std::size_t window = 400;
  const std::size_t lo = hint > window ? hint - window : 0;
  const std::size_t hi = std::min(path.size() - 1, hint + window);
  for (std::size_t i = lo; i < hi; ++i) {
    const Eigen::Vector2d a = path[i], b = path[i + 1];
    const Eigen::Vector2d ab = b - a;
    const double t =
        ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    const double d = (a + t * ab - p).norm();
    if (d < best) {
      best = d;
      best_i = i;
    }
  }
  hint = best_i;
  return best;
}

int FailMission(std::ostream& err, const Error& error) {
  err << "omniguide: error: " << error.message << "\n";
  return error.code == ErrorCode::kInvalidInput ? 2 : 1;
}

Status MakeDirectory(const std::string& directory) {
  return directory.empty() ? Status::Ok() : EnsureDirectory(directory);
}

RouteTruth::RouteTruth(const sim::Scene& scene, const sim::World& world)
    : scene_(scene), width_(world.route.width), side_(SideSign(world.curb.side)) {}

void RouteTruth::ObserveBody(const Pose2& pose) {
  // The body's corners (Pioneer 3-DX, docs/reference/pioneer3dx.md) in the world frame: the
  // smallest lateral distance of a corner to the curb edge is the clearance.
  const sim::OrientedBox box = sim::Scene::RobotBody(pose);
  bool touching = false;
  curb_clearance_ = 1e9;
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const double hx = sx * box.half.x(), hy = sy * box.half.y();
      const Eigen::Vector2d corner(box.centre.x() + hx * box.cos_yaw - hy * box.sin_yaw,
                                   box.centre.y() + hx * box.sin_yaw + hy * box.cos_yaw);
      const sim::RouteLocation at = scene_.route().Locate(corner);
      const double clearance = side_ * (at.lateral - scene_.curb_inner_lateral());
      curb_clearance_ = std::min(curb_clearance_, clearance);
      min_curb_clearance_ = std::min(min_curb_clearance_, clearance);
      if (std::abs(at.lateral) > 0.5 * width_ + 0.05) left_sidewalk_ = true;
      touching = touching || clearance <= 0.0;
    }
  }
  if (touching && !touching_) ++curb_contacts_;
  touching_ = touching;
}

double RouteTruth::ToCorner(double s) const {
  double nearest = std::min(s, scene_.route().length() - s);
  const std::vector<Eigen::Vector2d>& pts = scene_.route().points();
  double s_vertex = 0.0;
  for (std::size_t i = 0; i + 2 < pts.size(); ++i) {
    s_vertex += (pts[i + 1] - pts[i]).norm();
    nearest = std::min(nearest, std::abs(s - s_vertex));
  }
  return nearest;
}

bool RouteTruth::StraightCurbAt(double s, double margin) const {
  return ToCorner(s) > margin && !scene_.CurbDisguisedAt(s) && !scene_.CurbDisguisedAt(s + 2.0) &&
         !scene_.CurbDisguisedAt(s - 2.0);
}

double RouteTruth::CurbDistance(const Eigen::Vector2d& position) const {
  return side_ * (scene_.route().Locate(position).lateral - scene_.curb_inner_lateral());
}

report::MapFigureScene RouteTruth::FigureScene() const {
  report::MapFigureScene picture;
  // Per route segment, its edges and the curb's edge offset along the segment's normal,
  // extended at inner joins by the offset so that corners close (mitred).
  const std::vector<Eigen::Vector2d>& pts = scene_.route().points();
  double s0 = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Eigen::Vector2d u = (pts[i + 1] - pts[i]).normalized();
    const Eigen::Vector2d n(-u.y(), u.x());  // left
    const double length = (pts[i + 1] - pts[i]).norm();
    // Mitred joins: at a turn of angle φ an offset line on the outside of the turn runs on by
    // |lateral|·tan(φ/2), one on the inside stops that much short.
    const auto join = [&](std::size_t k, double lateral) {  // at pts[k], 0 < k < n − 1
      const Eigen::Vector2d a = (pts[k] - pts[k - 1]).normalized();
      const Eigen::Vector2d b = (pts[k + 1] - pts[k]).normalized();
      const double turn = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));  // left > 0
      return -lateral * std::tan(0.5 * turn);
    };
    const auto offset = [&](double lateral, double a, double b) {
      const double ea = i > 0 ? join(i, lateral) : 0.0;
      const double eb = i + 2 < pts.size() ? join(i + 1, lateral) : 0.0;
      return std::vector<Eigen::Vector2d>{pts[i] + (a - ea) * u + lateral * n,
                                          pts[i] + (b + eb) * u + lateral * n};
    };
    picture.outlines.push_back(offset(-0.5 * width_, 0.0, length));
    picture.outlines.push_back(offset(0.5 * width_, 0.0, length));
    // The curb, where it shows its colour.
    double start = -1.0;
    for (double t = 0.0; t <= length + 1e-9; t += 0.25) {
      const bool shown = !scene_.CurbDisguisedAt(s0 + t);
      if (shown && start < 0.0) start = t;
      if ((!shown || t + 0.25 > length + 1e-9) && start >= 0.0) {
        std::vector<Eigen::Vector2d> piece = offset(scene_.curb_inner_lateral(), start, t);
        if (start > 0.0) piece.front() = pts[i] + start * u + scene_.curb_inner_lateral() * n;
        if (!shown) piece.back() = pts[i] + t * u + scene_.curb_inner_lateral() * n;
        picture.curbs.push_back(piece);
        start = -1.0;
      }
    }
    s0 += length;
  }
  return picture;
}

}  // namespace omniguide::app
