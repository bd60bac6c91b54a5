// The taught route as a map (thesis §5.5, Table 5.3) and its file, map.json (docs/design.md:
// machine output, versioned, validated on load, written atomically).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "omniguide/core/curb_side.h"
#include "omniguide/core/expected.h"

namespace omniguide::nav {

/// Table 5.3: the path node types (and their colours on the thesis's map figures).
enum class NodeType {
  kGeneral,   ///< blue: recorded at a set spacing from corrected odometry
  kStart,     ///< red
  kEnd,       ///< red
  kTurning,   ///< green: the frontal window saw the guide line ahead (a corner)
  kBlind,     ///< black: recorded while the user guided the robot by hand
  kInserted,  ///< yellow: added by path planning (Alg. 5.11)
};
std::string_view ToString(NodeType type);
std::optional<NodeType> NodeTypeFromString(std::string_view text);

struct PathNode {
  NodeType type = NodeType::kGeneral;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< world frame (m), odometer-corrected
  double heading = 0.0;                                ///< rad, world frame
  /// m from the axle centre to the guide line when recorded (Alg. 6.3 uses it); none in
  /// blind navigation.
  std::optional<double> guide_distance;
  CurbSide curb_side = CurbSide::kRight;
  double travelled = 0.0;  ///< m driven from the start when recorded
};

/// A guide-line measurement along the route, in the world frame.
struct GuideSample {
  Eigen::Vector2d robot = Eigen::Vector2d::Zero();  ///< where the robot was (m)
  double heading = 0.0;                             ///< its heading (rad)
  double gamma = 0.0;                               ///< rad, Eq. 5.11
  double distance = 0.0;                            ///< m, Eq. 5.12
};

struct PathMap {
  static constexpr int kVersion = 1;
  std::vector<PathNode> nodes;    ///< S: as recorded
  std::vector<PathNode> planned;  ///< T: after Alg. 5.11 (empty until planned)
  std::vector<GuideSample> guide_line;
  double set_distance = 1.0;                    ///< m the curb follower held
  std::string camera_yaml;                      ///< the camera model used (its camera.yaml text)
  std::vector<double> odometer_coefficients_m;  ///< drift y(x) = Σ c_i x^i, x and y in m
  std::string world;                            ///< simulation: the world file …
  std::optional<std::uint64_t> seed;            ///< … and its seed
  /// Simulation: where the teach run's robot truly went (m, world frame), every ≈ 0.1 m; for
  /// evaluating a guide run against the taught path only, never for navigation.
  std::vector<Eigen::Vector2d> truth_path;
  bool IsValid(std::string* error) const;
};

/// The map as JSON text (the map.json format).
std::string ToJson(const PathMap& map);
/// Parses and validates map.json text; errors name `source` and the field.
Expected<PathMap> ParseMapJson(const std::string& text, const std::string& source);
Expected<PathMap> LoadMap(const std::filesystem::path& path);
/// Writes to a temporary name and renames: an interrupted write leaves the old file intact.
Status SaveMap(const PathMap& map, const std::filesystem::path& path);

}  // namespace omniguide::nav
