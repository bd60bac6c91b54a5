// The simulated scene as geometry: ground regions along the route, the curb as raised boxes,
// obstacles, markers, and the moving things (follower's legs, the robot's body, a hand on the
// enclosure), with one ray query shared by the renderer and the sonar model.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "omniguide/core/pose.h"
#include "omniguide/sim/world.h"

namespace omniguide::sim {

/// Where a ground point lies relative to the route.
struct RouteLocation {
  double s = 0.0;        ///< arc length along the centreline of the nearest point (m)
  double lateral = 0.0;  ///< signed offset, left of the direction of travel positive (m)
  int segment = 0;
};

/// The sidewalk centreline with arc lengths. Locate looks only at the segments that can be
/// nearest, from a fine grid over the route and its surroundings and a coarse one out to the
/// renderer's horizon (beyond both: all segments).
class RouteGeometry {
 public:
  explicit RouteGeometry(const std::vector<Eigen::Vector2d>& centerline);
  RouteLocation Locate(const Eigen::Vector2d& point) const {
    // Most points a camera sees lie in a fine cell where one segment can be nearest: that case
    // inline (a renderer asks once per ground pixel), the rest through the general lookup.
    const int cell = near_grid_.CellOf(point);
    if (cell >= 0) {
      const int sole = near_grid_.sole_segment[static_cast<std::size_t>(cell)];
      if (sole >= 0 && (sole & 1) != 0) {
        // Every point of the cell lies beside its segment, between its ends: OnSegment's
        // answer without the clamps (+ 0.0 turns a −0 offset into the +0 it gives).
        const Span& span = spans_[static_cast<std::size_t>(sole >> 1)];
        const Projection on = Project(span, point);
        return {span.s_start + on.along, on.cross + 0.0, sole >> 1};
      }
      if (sole >= 0) {
        RouteLocation location;
        const double distance2 = OnSegment(sole >> 1, point, location);
        return distance2 < std::numeric_limits<double>::infinity() ? location : RouteLocation{};
      }
    }
    return LocateInGrids(point);
  }
  /// The point at arc length s (clamped to the route) offset `lateral` to the left.
  Eigen::Vector2d PointAt(double s, double lateral) const;
  /// Direction of travel at arc length s (rad).
  double HeadingAt(double s) const;
  double length() const { return cumulative_.back(); }
  int segment_count() const { return static_cast<int>(points_.size()) - 1; }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  /// Distance (m) and squared distance (m²) from `point` to segment i
  /// (0 ≤ i < segment_count()).
  double SegmentDistance(int i, const Eigen::Vector2d& point) const;
  /// Signed offset (m, left positive) of `point` from segment i's line.
  double LineOffset(int i, const Eigen::Vector2d& point) const {
    return Project(spans_[static_cast<std::size_t>(i)], point).cross;
  }
  double SegmentDistanceSquared(int i, const Eigen::Vector2d& point) const;
  /// The fine lookup grid's cells, for indexes of one's own over the same cells: the cell
  /// holding `point` (−1 outside the grid or without one), their count, a cell's centre (m)
  /// and side (m).
  int NearCellOf(const Eigen::Vector2d& point) const;
  int near_cell_count() const { return near_grid_.cols * near_grid_.rows; }
  Eigen::Vector2d NearCellCentre(int cell) const;
  double near_cell_side() const { return near_grid_.cell; }
  /// The fine grid's cells whose centres lie in the box [lo, hi] (m), row-major (empty
  /// without a grid).
  std::vector<int> NearCellsCentredIn(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;

 private:
  int SegmentAt(double s) const;
  // One segment, what Locate needs of it in one place.
  struct Span {
    Eigen::Vector2d start = Eigen::Vector2d::Zero(), unit = Eigen::Vector2d::UnitX();
    double length = 0.0, s_start = 0.0;  // m; s_start: arc length at start
    bool first = false, last = false;    // the route's first or last segment
  };
  // Where `point` lies against a segment's line: along it from its start, and across it
  // (left positive), m.
  struct Projection {
    double along, cross;
  };
  static Projection Project(const Span& span, const Eigen::Vector2d& point) {
    const Eigen::Vector2d rel = point - span.start;
    return {rel.x() * span.unit.x() + rel.y() * span.unit.y(),
            span.unit.x() * rel.y() - span.unit.y() * rel.x()};
  }
  // Where `point` lies if segment i holds its nearest point (`location`); returns the squared
  // distance (m²) from the segment, by which Locate compares segments.
  double OnSegment(int i, const Eigen::Vector2d& point, RouteLocation& location) const {
    const Span& span = spans_[static_cast<std::size_t>(i)];
    const Projection on = Project(span, point);
    const double along_raw = on.along, cross = on.cross;
    const double along = std::clamp(along_raw, 0.0, span.length);
    const double gap = along_raw - along;  // beyond the segment's ends
    const double distance2 = cross * cross + gap * gap;
    // Beyond the route's ends, the perpendicular offset of the end segment's line.
    if ((span.first && gap < 0.0) || (span.last && gap > 0.0)) {
      location = {span.s_start + along_raw, cross, i};
      return distance2;
    }
    // Within the segment's span the distance is |cross| (sqrt of an exact square is exact):
    // the common case, without the square root.
    const double distance = gap == 0.0 ? std::abs(cross) : std::sqrt(distance2);
    location = {span.s_start + along, cross >= 0.0 ? distance : -distance, i};
    return distance2;
  }
  // Locate but the inline case.
  RouteLocation LocateInGrids(const Eigen::Vector2d& point) const;
  // The nearest-point test of segment i, as Locate compares them.
  void TrySegment(int i, const Eigen::Vector2d& point, double& best_distance2,
                  RouteLocation& best) const;
  std::vector<Eigen::Vector2d> points_;
  std::vector<Span> spans_;  // per segment
  std::vector<double> cumulative_;
  // A grid: cells of `cell` m from `origin`, cols × rows; per cell the segments (in index
  // order) that can hold the nearest point of any point in it.
  struct Grid {
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();
    double cell = 1.0;
    double inverse_cell = 1.0;  ///< 1 / cell, exactly: cell is a power of two
    int cols = 0, rows = 0;
    double cols_limit = 0.0, rows_limit = 0.0;  // the same as doubles, for CellOf's bounds
    std::vector<std::uint32_t> cell_start;      // cols × rows + 1 offsets into cell_segments
    std::vector<std::uint16_t> cell_segments;
    // Per cell, when one segment can be nearest: segment · 2, + 1 if the whole cell lies beside
    // it between its ends (−1: more than one).
    std::vector<std::int32_t> sole_segment;
    /// Row-major; −1 outside (or no grid).
    int CellOf(const Eigen::Vector2d& point) const {
      if (cols == 0) return -1;
      const double gx = (point.x() - origin.x()) * inverse_cell,
                   gy = (point.y() - origin.y()) * inverse_cell;
      if (!(gx >= 0.0 && gy >= 0.0 && gx < cols_limit && gy < rows_limit)) return -1;
      return static_cast<int>(gy) * cols + static_cast<int>(gx);
    }
    Eigen::Vector2d Centre(int cell) const;
  };
  // The grid over the route's box widened by `margin` (m), cells from `cell` m doubled until
  // there are at most `max_cells`.
  Grid BuildGrid(double margin, double cell, std::size_t max_cells) const;
  // The least and the greatest distance (m) from segment i of a point in the box [lo, hi].
  struct BoxDistances {
    double nearest = std::numeric_limits<double>::infinity();
    double farthest = 0.0;
  };
  BoxDistances DistancesFromBox(int i, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;
  // Locate within `grid`; false when the point lies outside it.
  bool LocateIn(const Grid& grid, const Eigen::Vector2d& point, RouteLocation& best) const;
  Grid near_grid_;  // where the camera sees the street: metre cells
  Grid far_grid_;   // out to the horizon, for distant ground: coarse cells
};

/// Material classes, for shading and for ground truth in tests.
enum class SurfaceKind : std::uint8_t {
  kSky,
  kSidewalk,
  kCurbTop,
  kCurbSide,
  kRoad,
  kPlanting,
  kObstacle,
  kMarker,
  kLeg,
  kRobotBody,
  kHand,
  kBoard,
  kPedestrian,
};

struct Hit {
  float t = 0.0f;                                     ///< ray parameter (m for unit directions)
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  ///< unit, facing the ray
  SurfaceKind kind = SurfaceKind::kSky;
  int index = -1;  ///< obstacle / marker / leg index where relevant
  /// For ground and curb hits: where the hit lies along the route (valid when has_route).
  RouteLocation route;
  bool has_route = false;
};

/// An oriented box: centre, half extents, yaw about z (it rests on the ground, or floats for
/// the robot body's use with z given).
struct OrientedBox {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  Eigen::Vector3f half = Eigen::Vector3f::Ones();
  float cos_yaw = 1.0f, sin_yaw = 0.0f;
  float bound_radius = 0.0f;  ///< of the bounding sphere, for a cheap rejection
  static OrientedBox Make(const Eigen::Vector3f& centre, const Eigen::Vector3f& half, float yaw);
};

/// A vertical prism over a convex quadrilateral (counter-clockwise XY vertices), z ∈ [0, h]:
/// one piece of curb between two mitred joints.
struct QuadPrism {
  Eigen::Vector2f vertices[4];
  Eigen::Vector2f outward[4];  ///< unit outward normal of edge i (vertex i → i + 1)
  float offset[4];             ///< outward[i] · vertices[i]
  float height = 0.1f;
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  float bound_radius = 0.0f;
  static QuadPrism Make(const Eigen::Vector2f (&counter_clockwise)[4], float height);
};

struct VerticalCylinder {
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  float radius = 0.05f;
  float z_min = 0.0f, z_max = 1.0f;
};

struct Sphere {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  float radius = 0.01f;
};

/// What moves: set per frame by the simulator.
struct DynamicState {
  Pose2 T_world_base;                  ///< the robot
  OrientedBox robot_body;              ///< Scene::RobotBody(T_world_base), computed once
  std::vector<VerticalCylinder> legs;  ///< the follower's, in the world frame
  std::vector<Sphere> hand;            ///< in the world frame (empty: no hand)
  /// Per world obstacle, whether it is there now; empty: all are (a static world).
  std::vector<std::uint8_t> obstacle_present;
  /// The pedestrians' solids (legs and body) in the world frame, and whose each is.
  std::vector<VerticalCylinder> pedestrians;
  std::vector<int> pedestrian_of;
  bool ObstaclePresent(int index) const {
    return obstacle_present.empty() || obstacle_present[static_cast<std::size_t>(index)] != 0;
  }
};

/// Per azimuth sector around the camera, which of a frame's bounded solids a ray may meet
/// (Scene::CullByAzimuth): bit i of masks[s] clear means no ray leaving within `spread` of the
/// eye at an azimuth in sector s can reach solid i. Exact culling: it only skips solids a
/// ray cannot hit, so the image is the same with and without it.
struct AzimuthCull {
  static constexpr int kSectors = 128;
  /// Sector s covers base-frame azimuths atan2(y, x) in [−π + s·w, −π + (s + 1)·w), w =
  /// 2π/kSectors; masks[kSectors] (all solids) is for rays too steep to have an azimuth.
  std::array<std::uint64_t, kSectors + 1> masks{};
  /// The solids again by how near a ray's origin they come (horizontally, m; a centimetre
  /// less for rounding), nearest first: reach_masks[k] holds the bits of the k + 1 nearest,
  /// the last of them reach_distances[k] away. A ray can meet a solid only where it is, so
  /// one whose path runs at most r horizontally (a descending ray stops at the ground) meets
  /// only solids of ReachableWithin(r).
  std::array<float, 64> reach_distances{};
  std::array<std::uint64_t, 64> reach_masks{};
  int reach_count = 0;
  std::uint64_t ReachableWithin(float run) const {
    std::uint64_t mask = 0;
    for (int k = 0; k < reach_count && reach_distances[k] <= run; ++k) mask = reach_masks[k];
    return mask;
  }
  /// The sector of a base-frame direction (kSectors: near vertical).
  static int SectorOf(const Eigen::Vector3f& direction_base);
};

/// What stays the same for a ray that moves with the robot in the plane (Scene::ConstantsOf):
/// its origin's height and its direction's rise do not change, nor where it meets the robot's
/// own body. A renderer whose rays are fixed on the robot works them out once per ray instead
/// of in every frame.
struct RayConstants {
  float t_ground = -1.0f;   ///< ray parameter at z = 0; < 0: the ray does not descend
  float t_curb_top = 0.0f;  ///< where it comes down to the curb's top height (0: it starts below)
  float curb_reach = 0.0f;  ///< m of horizontal run from the curb's top height to the ground
  /// Where it meets the robot's body (+∞: it does not), and through which face: axis·2 + (1 if
  /// the +axis face), in the body's frame.
  float t_body = std::numeric_limits<float>::infinity();
  std::int8_t body_face = -1;
  /// Whether t_body and body_face hold for the frame: its DynamicState::robot_body is the
  /// robot's own, Scene::RobotBody(T_world_base). A frame with the body elsewhere (the
  /// calibration rig's) clears it, and Intersect then tests the body as without constants.
  bool body_known = true;
};

class Scene {
 public:
  explicit Scene(const World& world);

  const World& world() const { return world_; }
  const RouteGeometry& route() const { return route_; }
  /// Lateral offset (left positive) of the curb's sidewalk-side edge and its road-side edge.
  double curb_inner_lateral() const { return curb_inner_; }
  double curb_outer_lateral() const { return curb_outer_; }

  /// Closest hit along origin + t·direction, t in (t_min, t_max); nullopt for the sky.
  /// `direction` must be unit length.
  /// `solids`: the bounded solids to test (AzimuthCull's bit order); the others are skipped.
  /// `every_curb_piece`: test each piece of curb, not only those near the ray's ground hit
  /// (the same hit; for showing that).
  /// `constants`: ConstantsOf the ray in the base frame with the same t_min (the same hit,
  /// fewer steps: the robot's body needs no test, nor the ground behind it), or null.
  std::optional<Hit> Intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                               const DynamicState& dynamic, float t_min, float t_max,
                               std::uint64_t solids = ~std::uint64_t{0},
                               bool every_curb_piece = false,
                               const RayConstants* constants = nullptr) const;
  /// Intersect restricted to the ground and the curb: its hit for a ray that can meet nothing
  /// else (no bounded solid, board or body before the street), with fewer steps. `ground`:
  /// route_.Locate of the ray's ground hit (origin + t_ground·direction, as floats) when the
  /// caller has it, or null.
  std::optional<Hit> IntersectStreet(const Eigen::Vector3f& origin,
                                     const Eigen::Vector3f& direction,
                                     const RayConstants& constants, float t_min, float t_max,
                                     const RouteLocation* ground = nullptr) const;
  /// Whether a descending ray whose ground hit lies at `ground` cannot meet the curb: the
  /// hit lies farther across than `curb_reach` (RayConstants::curb_reach, m) from the curb's
  /// band. Such a ray, if nothing else is in its way, meets the ground there.
  bool GroundHitMissesCurb(const RouteLocation& ground, float curb_reach) const {
    return ground.lateral < curb_band_low_ - curb_reach ||
           ground.lateral > curb_band_high_ + curb_reach;
  }
  /// Whether a descending ray (origin `o`, unit direction `d`, its `constants`) whose ground
  /// hit lies at `ground` (world, m) meets no piece of curb before the ground: between its
  /// curb-top height and the ground its path stays on one side of each nearby piece's band.
  /// Exact where it says so (a margin covers rounding); false when it cannot tell.
  bool RayMissesCurb(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                     const RayConstants& constants, const Eigen::Vector2d& ground) const;
  /// The robot body's bit in AzimuthCull's order for a frame (the hand's is the next); a bit
  /// of 64 or more is never culled.
  std::size_t BodyBit(const DynamicState& dynamic) const {
    return obstacle_boxes_.size() + obstacle_cylinders_.size() + markers_.size() +
           dynamic.legs.size() + dynamic.pedestrians.size();
  }
  /// Whether any checkerboard stands in the scene (they are never culled).
  bool has_boards() const { return !boards_.empty(); }
  /// The RayConstants of a ray given in the base frame (hits from t_min on).
  RayConstants ConstantsOf(const Eigen::Vector3f& origin_base,
                           const Eigen::Vector3f& direction_base, float t_min) const;

  /// The culling masks for rays leaving within `spread` m (horizontally) of `eye` (world,
  /// m) for a robot heading `yaw` (rad): sectors are in the base frame. Solids in order:
  /// obstacle boxes, obstacle cylinders, markers, the follower's legs, pedestrians, the robot
  /// body, the hand (one). More than 64: every sector tests every solid.
  AzimuthCull CullByAzimuth(const DynamicState& dynamic, const Eigen::Vector2d& eye, double yaw,
                            double spread) const;

  /// Ground class of a point on z = 0 (or of the curb top above it).
  SurfaceKind GroundKindAt(const Eigen::Vector2d& point, RouteLocation* location = nullptr) const;
  SurfaceKind GroundKindOf(const RouteLocation& location) const {
    const double half = 0.5 * world_.route.width;
    const double lateral =
        world_.curb.side == CurbSide::kRight ? location.lateral : -location.lateral;
    // In the curb-on-the-right picture: road | curb | sidewalk | planting, left to right.
    if (lateral > half) return SurfaceKind::kPlanting;
    if (lateral >= -half) return SurfaceKind::kSidewalk;
    if (lateral >= -half - world_.curb.width) return SurfaceKind::kCurbTop;
    return SurfaceKind::kRoad;
  }
  /// Whether the curb looks like the sidewalk at arc length s (a disguised stretch).
  bool CurbDisguisedAt(double s) const;

  /// The robot body's box in the world frame for a base pose (Pioneer 3-DX defaults).
  static OrientedBox RobotBody(const Pose2& T_world_base);
  /// The world-frame outward normal of `body`'s face `face` (RayConstants::body_face).
  static Eigen::Vector3f BodyFaceNormal(const OrientedBox& body, int face) {
    Eigen::Vector3f n_box = Eigen::Vector3f::Zero();
    n_box(face / 2) = face % 2 ? 1.0f : -1.0f;
    return {body.cos_yaw * n_box.x() - body.sin_yaw * n_box.y(),
            body.sin_yaw * n_box.x() + body.cos_yaw * n_box.y(), n_box.z()};
  }

 private:
  void IndexCurbPieces();
  // Calls visit(i) for each piece of curb i that a ray whose ground hit is `ground` and whose
  // reach is `reach` (m) may meet, as far as the grid's cells tell (every piece with
  // every_piece); visit returns false to stop, and then so does this.
  template <class Visit>
  bool ForCurbPieceCandidates(const Eigen::Vector2d& ground, double reach, bool every_piece,
                              const Visit& visit) const;
  // Whether piece i lies within `reach` (m) of a ground hit `ground` (world, m).
  bool PieceWithinReach(std::size_t i, const Eigen::Vector2d& ground, double reach) const;
  // Whether the ray's path from `top` (where it comes down to the curb's height) to `ground`
  // (world, m) stays on one side of piece i's band, so that it cannot meet the piece.
  bool PathClearOfPiece(std::size_t i, const Eigen::Vector2d& top,
                        const Eigen::Vector2d& ground) const;
  // The curb's nearest hit along o + t·d in (t_min, t_best) among the pieces within `reach`
  // (m) of the ray's ground hit `ground` whose band the path from `top` crosses (all of them
  // with every_piece); true if one is hit, and then t_best and hit are set.
  bool HitCurbNear(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                   const Eigen::Vector2d& ground, const Eigen::Vector2d& top, double reach,
                   bool every_piece, float t_min, float& t_best, Hit& hit) const;
  // Intersect's ground and curb (`constants` may be null): a nearer hit in (t_min, t_best)
  // sets t_best and hit, and a ground hit's route location (have_location). Entered with
  // have_location set, ground_location is taken as the ground hit's. True if a hit.
  bool HitStreet(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const RayConstants* constants,
                 float t_min, bool every_curb_piece, float& t_best, Hit& hit,
                 RouteLocation& ground_location, bool& have_location) const;
  // Intersect's obstacles, markers, legs and pedestrians (the solids before the robot's body
  // in AzimuthCull's order): a nearer hit in (t_min, t_best) sets t_best and hit; true if
  // there was one.
  bool HitSolidsBeforeBody(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                           const DynamicState& dynamic, float t_min, std::uint64_t solids,
                           float& t_best, Hit& hit) const;
  // The same for the checkerboards (never culled).
  bool HitBoards(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min, float& t_best,
                 Hit& hit) const;
  World world_;
  RouteGeometry route_;
  double curb_inner_ = 0.0, curb_outer_ = 0.0;
  double curb_band_low_ = 0.0, curb_band_high_ = 0.0;  // the lesser and greater of the two
  std::vector<QuadPrism> curb_pieces_;                 // one per route segment, in order
  // Per curb piece, the farthest any of its points lies from its segment (m): a ray that
  // meets the curb only within `reach` of a ground point cannot meet a piece whose segment
  // is farther than this plus reach from the point.
  std::vector<double> curb_piece_extent_;
  // Per cell of the route's fine grid, the curb pieces a ray whose ground hit lies in the cell
  // and whose reach is at most kCurbCellReach can meet (offsets, then piece indices).
  std::vector<std::uint32_t> curb_cell_start_;
  std::vector<std::uint16_t> curb_cell_pieces_;
  std::vector<OrientedBox> obstacle_boxes_;  // boxes and mats
  std::vector<int> obstacle_box_index_;      // → world.obstacles
  std::vector<VerticalCylinder> obstacle_cylinders_;
  std::vector<int> obstacle_cylinder_index_;
  std::vector<Sphere> markers_;
  struct BoardPlane {
    Eigen::Vector3f origin, x_axis, y_axis, normal;
    float width = 0.0f, height = 0.0f, margin = 0.0f;  // m
  };
  std::vector<BoardPlane> boards_;
};

}  // namespace omniguide::sim
