// What the simulator missions (`learn`, `guide`, `demo`) load and check, in one place: the
// world, the camera (and its camera.yaml text, which a map keeps), the odometer model; and the
// ground-truth checks and route pictures they share.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "omniguide/calib/odometer_model.h"
#include "omniguide/core/expected.h"
#include "omniguide/core/pose.h"
#include "omniguide/core/statistics.h"
#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/report/map_figure.h"
#include "omniguide/sim/scene.h"
#include "omniguide/sim/world.h"

namespace omniguide::app {

struct MissionInputs {
  std::string world_path;
  sim::World world;
  std::string camera_path;
  std::string camera_yaml;         ///< the camera file's text
  optics::TwoMirrorCamera camera;  ///< as built: what the simulator renders
  /// What the software under test is given: the design (the file without its `as_built`
  /// block) unless a calibration replaces it.
  optics::TwoMirrorCamera perception_camera;
  calib::OdometerCalibration odometer;
};

/// What a mission on any robot (simulated or real) is given: the camera and the odometer.
struct RobotInputs {
  std::string camera_path;
  std::string camera_yaml;                    ///< the camera file's text
  optics::TwoMirrorCamera camera;             ///< as built
  optics::TwoMirrorCamera perception_camera;  ///< the design, or the calibration's
  calib::OdometerCalibration odometer;
};

/// The camera (empty path: the shipped one), the odometer data (empty: the thesis's Table 4.1,
/// fitted as Alg. 4.1) and an optional calibration.yaml (see LoadMissionInputs).
Expected<RobotInputs> LoadRobotInputs(const std::string& camera_path,
                                      const std::string& odometer_data,
                                      const std::string& calibration_path = "");

/// Loads and validates the world, the camera (empty path: the shipped one) and the odometer
/// data (empty: data/thesis/odometer_table_4_1.csv, fitted as Alg. 4.1). Errors name the file.
/// A non-empty `calibration_path` (calibration.yaml from `calibrate-camera`) replaces the
/// design the software is given; it is refused when made for another image size or mirrors.
Expected<MissionInputs> LoadMissionInputs(const std::string& world_path,
                                          const std::string& camera_path,
                                          const std::string& odometer_data,
                                          const std::string& calibration_path = "");

/// Prints the error; returns the exit code (2 for bad input, 1 otherwise). Every verb's.
int FailMission(std::ostream& err, const Error& error);

/// Creates `directory` (and parents) if it is not empty (EnsureDirectory otherwise).
Status MakeDirectory(const std::string& directory);

/// Distance from p to the polyline `path` (m; at least two points). `hint` is the segment the
/// last call matched: the search runs 400 segments either side of it (a run moves along the
/// path), and leaves the new match there.
double DistanceToPath(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& p,
                      std::size_t& hint);

/// Ground truth of the robot's body against the simulated route: clearance to the curb,
/// contacts, leaving the sidewalk; and where the route is a straight curb stretch.
class RouteTruth {
 public:
  RouteTruth(const sim::Scene& scene, const sim::World& world);
  /// The body (Pioneer 3-DX outline) at the true pose.
  void ObserveBody(const Pose2& true_pose);
  /// m along the route to the nearest corner or end.
  double ToCorner(double s) const;
  /// A straight stretch with the curb in view: `margin` m from corners and the ends, and 2 m
  /// from any disguised stretch.
  bool StraightCurbAt(double s, double margin = 3.0) const;
  /// The axle's distance from the curb's sidewalk edge (m).
  double CurbDistance(const Eigen::Vector2d& position) const;
  /// The route's picture: sidewalk edges and the curb where it shows its colour.
  report::MapFigureScene FigureScene() const;

  bool left_sidewalk() const { return left_sidewalk_; }
  int curb_contacts() const { return curb_contacts_; }
  double min_curb_clearance() const { return min_curb_clearance_; }
  /// m, the body's clearance to the curb edge at the last ObserveBody.
  double curb_clearance() const { return curb_clearance_; }

 private:
  const sim::Scene& scene_;
  double width_ = 3.0;
  double side_ = 1.0;  // +1: curb on the right
  bool left_sidewalk_ = false;
  int curb_contacts_ = 0;
  bool touching_ = false;
  double min_curb_clearance_ = 1e9, curb_clearance_ = 1e9;
};

}  // namespace omniguide::app
