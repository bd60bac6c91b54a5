#include "omniguide/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "omniguide/core/hot_path.h"
#include "omniguide/core/units.h"
#include "omniguide/robot/interfaces.h"

namespace omniguide::sim {
namespace {

// Bounding-sphere rejection: whether the ray can come within `radius` of `centre` in
// (t_min, t_best).
inline bool MayHitSphere(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                         const Eigen::Vector3f& centre, float radius, float t_min, float t_best) {
  const Eigen::Vector3f v = centre - o;
  const float tc = v.dot(d);
  if (tc + radius < t_min || tc - radius > t_best) return false;
  return v.squaredNorm() - tc * tc <= radius * radius;
}

inline bool HitSphere(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Sphere& sphere,
                      float t_min, float& t_best, Eigen::Vector3f& normal) {
  const Eigen::Vector3f v = o - sphere.centre;
  const float b = v.dot(d);
  const float c = v.squaredNorm() - sphere.radius * sphere.radius;
  const float discriminant = b * b - c;
  if (discriminant < 0.0f) return false;
  const float root = std::sqrt(discriminant);
  float t = -b - root;
  if (t <= t_min) t = -b + root;
  if (t <= t_min || t >= t_best) return false;
  t_best = t;
  normal = (v + t * d) / sphere.radius;
  return true;
}

inline bool HitBox(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const OrientedBox& box,
                   float t_min, float& t_best, Eigen::Vector3f& normal) {
  if (!MayHitSphere(o, d, box.centre, box.bound_radius, t_min, t_best)) return false;
  const Eigen::Vector3f rel = o - box.centre;
  // Into the box frame (rotate by −yaw).
  const Eigen::Vector3f p(box.cos_yaw * rel.x() + box.sin_yaw * rel.y(),
                          -box.sin_yaw * rel.x() + box.cos_yaw * rel.y(), rel.z());
  const Eigen::Vector3f q(box.cos_yaw * d.x() + box.sin_yaw * d.y(),
                          -box.sin_yaw * d.x() + box.cos_yaw * d.y(), d.z());
  float t_near = -std::numeric_limits<float>::infinity(), t_far = t_best;
  int axis_near = -1;
  float sign_near = 0.0f;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(q(axis)) < 1e-12f) {
      if (std::abs(p(axis)) > box.half(axis)) return false;
      continue;
    }
    const float inv = 1.0f / q(axis);
    float t0 = (-box.half(axis) - p(axis)) * inv, t1 = (box.half(axis) - p(axis)) * inv;
    float sign = -1.0f;  // entering through the −axis face
    if (t0 > t1) {
      std::swap(t0, t1);
      sign = 1.0f;
    }
    if (t0 > t_near) {
      t_near = t0;
      axis_near = axis;
      sign_near = sign;
    }
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return false;
  }
  if (axis_near < 0 || t_near <= t_min || t_near >= t_best) return false;
  t_best = t_near;
  Eigen::Vector3f n_box = Eigen::Vector3f::Zero();
  n_box(axis_near) = sign_near;
  normal = Eigen::Vector3f(box.cos_yaw * n_box.x() - box.sin_yaw * n_box.y(),
                           box.sin_yaw * n_box.x() + box.cos_yaw * n_box.y(), n_box.z());
  return true;
}

// Cyrus–Beck clipping against the prism's 4 side planes, top and bottom.
inline bool HitPrism(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const QuadPrism& prism,
                     float t_min, float& t_best, Eigen::Vector3f& normal) {
  const Eigen::Vector3f centre(prism.centre.x(), prism.centre.y(), 0.5f * prism.height);
  if (!MayHitSphere(o, d, centre, prism.bound_radius, t_min, t_best)) return false;
  float t_near = -std::numeric_limits<float>::infinity(), t_far = t_best;
  Eigen::Vector3f n_near = Eigen::Vector3f::Zero();
  const auto clip = [&](const Eigen::Vector3f& n, float offset) {
    // Inside: n·x ≤ offset.
    const float denominator = n.dot(d), distance = offset - n.dot(o);
    if (std::abs(denominator) < 1e-12f) return distance >= 0.0f;
    const float t = distance / denominator;
    if (denominator < 0.0f) {  // entering
      if (t > t_near) {
        t_near = t;
        n_near = n;
      }
    } else {
      t_far = std::min(t_far, t);
    }
    return t_near <= t_far;
  };
  for (int i = 0; i < 4; ++i) {
    if (!clip(Eigen::Vector3f(prism.outward[i].x(), prism.outward[i].y(), 0.0f), prism.offset[i])) {
      return false;
    }
  }
  if (!clip(Eigen::Vector3f::UnitZ(), prism.height)) return false;
  if (!clip(-Eigen::Vector3f::UnitZ(), 0.0f)) return false;
  if (t_near <= t_min || t_near >= t_best) return false;
  t_best = t_near;
  normal = n_near;
  return true;
}

inline bool HitCylinder(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                        const VerticalCylinder& cylinder, float t_min, float& t_best,
                        Eigen::Vector3f& normal) {
  const float half_height = 0.5f * (cylinder.z_max - cylinder.z_min);
  const Eigen::Vector3f middle(cylinder.centre.x(), cylinder.centre.y(),
                               cylinder.z_min + half_height);
  const float bound = std::sqrt(cylinder.radius * cylinder.radius + half_height * half_height);
  if (!MayHitSphere(o, d, middle, bound, t_min, t_best)) {
    return false;
  }
  const Eigen::Vector2f rel = o.head<2>() - cylinder.centre;
  const Eigen::Vector2f dxy = d.head<2>();
  const float a = dxy.squaredNorm();
  bool hit = false;
  if (a > 1e-12f) {
    const float b = rel.dot(dxy), c = rel.squaredNorm() - cylinder.radius * cylinder.radius;
    const float discriminant = b * b - a * c;
    if (discriminant >= 0.0f) {
      const float t = (-b - std::sqrt(discriminant)) / a;
      const float z = o.z() + t * d.z();
      if (t > t_min && t < t_best && z >= cylinder.z_min && z <= cylinder.z_max) {
        t_best = t;
        const Eigen::Vector2f n = (rel + t * dxy) / cylinder.radius;
        normal = Eigen::Vector3f(n.x(), n.y(), 0.0f);
        hit = true;
      }
    }
  }
  if (d.z() < 0.0f && o.z() > cylinder.z_max) {  // the top cap, seen from above
    const float t = (cylinder.z_max - o.z()) / d.z();
    if (t > t_min && t < t_best &&
        (rel + t * dxy).squaredNorm() <= cylinder.radius * cylinder.radius) {
      t_best = t;
      normal = Eigen::Vector3f::UnitZ();
      hit = true;
    }
  }
  return hit;
}

// A curb piece's hit: its top or its side, by the normal.
inline bool HitCurbPiece(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const QuadPrism& piece,
                         float t_min, float& t_best, Hit& hit) {
  Eigen::Vector3f normal;
  if (!HitPrism(o, d, piece, t_min, t_best, normal)) return false;
  hit.normal = normal;
  hit.kind = normal.z() > 0.5f ? SurfaceKind::kCurbTop : SurfaceKind::kCurbSide;
  return true;
}

inline Hit MakeHit(float t, const Eigen::Vector3f& normal, SurfaceKind kind, int index) {
  Hit hit;
  hit.t = t;
  hit.normal = normal;
  hit.kind = kind;
  hit.index = index;
  return hit;
}

}  // namespace

// ---- RouteGeometry ----------------------------------------------------------------------

namespace {
// The near grid covers the route's bounding box widened by this (m): the sidewalk, curb, road
// and planting the camera sees near the route. The far grid reaches the renderer's horizon
// (200 m) and a little more; farther ground tests every segment.
constexpr double kNearGridMargin = 30.0;
constexpr double kNearGridCell = 1.0;  // m; a power of two, as its doublings: 1 / cell is exact
constexpr std::size_t kNearGridMaxCells = 1 << 20;  // a 1 km route box at 1 m cells
constexpr double kFarGridMargin = 260.0;
constexpr double kFarGridCell = 8.0;
constexpr std::size_t kFarGridMaxCells = 1 << 16;
// A ray meets the curb only within its reach of its ground hit (the horizontal run between
// the curb's top and the ground). Per grid cell the pieces within this reach are listed;
// flatter rays test every piece.
constexpr double kCurbCellReach = 3.0;  // m
}  // namespace

RouteGeometry::RouteGeometry(const std::vector<Eigen::Vector2d>& centerline) : points_(centerline) {
  cumulative_.push_back(0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const Eigen::Vector2d ab = points_[i] - points_[i - 1];
    Span span;
    span.start = points_[i - 1];
    span.length = ab.norm();
    span.unit = ab / span.length;
    span.s_start = cumulative_.back();
    span.first = i == 1;
    span.last = i + 1 == points_.size();
    spans_.push_back(span);
    cumulative_.push_back(cumulative_.back() + span.length);
  }
  const int segments = segment_count();
  if (segments < 2 || segments > 0xFFFF) return;  // one segment: nothing to choose
  near_grid_ = BuildGrid(kNearGridMargin, kNearGridCell, kNearGridMaxCells);
  far_grid_ = BuildGrid(kFarGridMargin, kFarGridCell, kFarGridMaxCells);
}

RouteGeometry::Grid RouteGeometry::BuildGrid(double margin, double cell,
                                             std::size_t max_cells) const {
  const int segments = segment_count();
  Eigen::Vector2d lo = points_.front(), hi = points_.front();
  for (const Eigen::Vector2d& p : points_) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  lo.array() -= margin;
  hi.array() += margin;
  Grid grid;
  grid.cell = cell;
  while (std::ceil((hi.x() - lo.x()) / grid.cell) * std::ceil((hi.y() - lo.y()) / grid.cell) >
         static_cast<double>(max_cells)) {
    grid.cell *= 2.0;
  }
  grid.origin = lo;
  // A multiplication in the lookup instead of a division (half its cost), the same bits.
  grid.inverse_cell = 1.0 / grid.cell;
  grid.cols = static_cast<int>(std::ceil((hi.x() - lo.x()) / grid.cell));
  grid.rows = static_cast<int>(std::ceil((hi.y() - lo.y()) / grid.cell));
  grid.cols_limit = grid.cols;
  grid.rows_limit = grid.rows;
  // A segment can be nearest somewhere in a cell only if its distance from the cell's centre
  // is within a cell diagonal of the nearest segment's (each point is within half a diagonal
  // of the centre); a millimetre more covers rounding. Those that pass are then held to the
  // exact bound: segment i can be nearest in the cell only if its least distance from the
  // cell is at most the greatest distance from the cell of some segment j, which lies at a
  // corner (the distance to a segment is convex). Fewer segments to try per lookup, the same
  // nearest one (a tie keeps both, as it keeps them in index order).
  const double diagonal = std::sqrt(2.0) * grid.cell + 1e-3;
  grid.cell_start.reserve(static_cast<std::size_t>(grid.cols) * grid.rows + 1);
  std::vector<double> distance(segments);
  std::vector<int> loose;
  std::vector<BoxDistances> from_cell;
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      grid.cell_start.push_back(static_cast<std::uint32_t>(grid.cell_segments.size()));
      const Eigen::Vector2d centre = grid.Centre(r * grid.cols + c);
      double nearest = std::numeric_limits<double>::infinity();
      for (int i = 0; i < segments; ++i) {
        distance[i] = SegmentDistance(i, centre);
        nearest = std::min(nearest, distance[i]);
      }
      loose.clear();
      for (int i = 0; i < segments; ++i) {
        if (distance[i] <= nearest + diagonal) loose.push_back(i);
      }
      const Eigen::Vector2d lo_corner = centre.array() - 0.5 * grid.cell,
                            hi_corner = centre.array() + 0.5 * grid.cell;
      double farthest_of_best = std::numeric_limits<double>::infinity();
      from_cell.clear();
      for (const int i : loose) {
        from_cell.push_back(DistancesFromBox(i, lo_corner, hi_corner));
        farthest_of_best = std::min(farthest_of_best, from_cell.back().farthest);
      }
      for (std::size_t k = 0; k < loose.size(); ++k) {
        if (from_cell[k].nearest <= farthest_of_best + 1e-3) {
          grid.cell_segments.push_back(static_cast<std::uint16_t>(loose[k]));
        }
      }
      const std::size_t listed = grid.cell_segments.size() - grid.cell_start.back();
      std::int32_t sole = -1;
      if (listed == 1) {
        const int i = grid.cell_segments.back();
        // Beside the segment between its ends at every corner, by more than rounding, so at
        // every point of the cell (the position along it is linear).
        constexpr double kInside = 1e-6;  // m
        bool beside = true;
        for (const Eigen::Vector2d& corner :
             {lo_corner, hi_corner, Eigen::Vector2d(lo_corner.x(), hi_corner.y()),
              Eigen::Vector2d(hi_corner.x(), lo_corner.y())}) {
          const Span& span = spans_[static_cast<std::size_t>(i)];
          const double along = Project(span, corner).along;
          beside = beside && along > kInside && along < span.length - kInside;
        }
        sole = 2 * i + (beside ? 1 : 0);
      }
      grid.sole_segment.push_back(sole);
    }
  }
  grid.cell_start.push_back(static_cast<std::uint32_t>(grid.cell_segments.size()));
  return grid;
}

RouteGeometry::BoxDistances RouteGeometry::DistancesFromBox(int i, const Eigen::Vector2d& lo,
                                                            const Eigen::Vector2d& hi) const {
  // The greatest lies at a corner (the distance to a segment is convex); the corners are also
  // candidates for the least.
  BoxDistances distances;
  for (const Eigen::Vector2d& corner :
       {lo, hi, Eigen::Vector2d(lo.x(), hi.y()), Eigen::Vector2d(hi.x(), lo.y())}) {
    const double distance = SegmentDistance(i, corner);
    distances.farthest = std::max(distances.farthest, distance);
    distances.nearest = std::min(distances.nearest, distance);
  }
  const Eigen::Vector2d a = points_[i], b = points_[i + 1];
  // Zero if the segment enters the box (Liang–Barsky: clip its parameter range to each slab).
  double t0 = 0.0, t1 = 1.0;
  bool enters = true;
  for (int axis = 0; axis < 2 && enters; ++axis) {
    const double delta = b(axis) - a(axis);
    if (delta == 0.0) {
      enters = a(axis) >= lo(axis) && a(axis) <= hi(axis);
    } else {
      double enter = (lo(axis) - a(axis)) / delta, leave = (hi(axis) - a(axis)) / delta;
      if (enter > leave) std::swap(enter, leave);
      t0 = std::max(t0, enter);
      t1 = std::min(t1, leave);
      enters = t0 <= t1;
    }
  }
  if (enters) {
    distances.nearest = 0.0;
    return distances;
  }
  // Apart, two convex shapes are nearest at a vertex of one: the box's corners against the
  // segment (above), the segment's ends against the box.
  const auto from_box = [&](const Eigen::Vector2d& p) {
    return (p - p.cwiseMax(lo).cwiseMin(hi)).norm();
  };
  distances.nearest = std::min({distances.nearest, from_box(a), from_box(b)});
  return distances;
}

double RouteGeometry::SegmentDistance(int i, const Eigen::Vector2d& point) const {
  return std::sqrt(SegmentDistanceSquared(i, point));
}

double RouteGeometry::SegmentDistanceSquared(int i, const Eigen::Vector2d& point) const {
  const Span& span = spans_[static_cast<std::size_t>(i)];
  const Eigen::Vector2d rel = point - span.start;
  const double along = std::clamp(rel.dot(span.unit), 0.0, span.length);
  return (rel - along * span.unit).squaredNorm();
}

inline void RouteGeometry::TrySegment(int i, const Eigen::Vector2d& point, double& best_distance2,
                                      RouteLocation& best) const {
  RouteLocation location;
  const double distance2 = OnSegment(i, point, location);
  if (distance2 < best_distance2) {
    best_distance2 = distance2;
    best = location;
  }
}

Eigen::Vector2d RouteGeometry::Grid::Centre(int cell_index) const {
  return origin + cell * Eigen::Vector2d(cell_index % cols + 0.5, cell_index / cols + 0.5);
}

int RouteGeometry::NearCellOf(const Eigen::Vector2d& point) const {
  return near_grid_.CellOf(point);
}

Eigen::Vector2d RouteGeometry::NearCellCentre(int cell) const { return near_grid_.Centre(cell); }

std::vector<int> RouteGeometry::NearCellsCentredIn(const Eigen::Vector2d& lo,
                                                   const Eigen::Vector2d& hi) const {
  const Grid& g = near_grid_;
  std::vector<int> cells;
  if (g.cols == 0) return cells;
  // Column c's centre is origin + (c + 0.5)·cell: from the first column whose centre can be at
  // or above lo to the last whose centre can be at or below hi; each centre, as Centre gives
  // it, is then checked.
  const auto first = [&](double value, double origin, int count) {
    return std::clamp(static_cast<int>(std::floor((value - origin) * g.inverse_cell - 0.5)), 0,
                      count);
  };
  const auto last = [&](double value, double origin, int count) {
    return std::clamp(static_cast<int>(std::ceil((value - origin) * g.inverse_cell - 0.5)), -1,
                      count - 1);
  };
  const int c0 = first(lo.x(), g.origin.x(), g.cols), c1 = last(hi.x(), g.origin.x(), g.cols);
  const int r0 = first(lo.y(), g.origin.y(), g.rows), r1 = last(hi.y(), g.origin.y(), g.rows);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const int cell = r * g.cols + c;
      const Eigen::Vector2d centre = g.Centre(cell);
      if ((centre.array() >= lo.array()).all() && (centre.array() <= hi.array()).all()) {
        cells.push_back(cell);
      }
    }
  }
  return cells;
}

bool RouteGeometry::LocateIn(const Grid& grid, const Eigen::Vector2d& point,
                             RouteLocation& best) const {
  const int cell = grid.CellOf(point);
  if (cell < 0) return false;
  double best_distance2 = std::numeric_limits<double>::infinity();
  for (std::uint32_t k = grid.cell_start[cell]; k < grid.cell_start[cell + 1]; ++k) {
    TrySegment(grid.cell_segments[k], point, best_distance2, best);
  }
  return true;
}

RouteLocation RouteGeometry::LocateInGrids(const Eigen::Vector2d& point) const {
  RouteLocation best;
  if (LocateIn(near_grid_, point, best) || LocateIn(far_grid_, point, best)) return best;
  double best_distance2 = std::numeric_limits<double>::infinity();
  const int segments = segment_count();
  for (int i = 0; i < segments; ++i) TrySegment(i, point, best_distance2, best);
  return best;
}

int RouteGeometry::SegmentAt(double s) const {
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const int index = static_cast<int>(it - cumulative_.begin()) - 1;
  return std::clamp(index, 0, segment_count() - 1);
}

Eigen::Vector2d RouteGeometry::PointAt(double s, double lateral) const {
  const int i = SegmentAt(s);
  const Eigen::Vector2d u = (points_[i + 1] - points_[i]).normalized();
  const Eigen::Vector2d left(-u.y(), u.x());
  return points_[i] + (s - cumulative_[i]) * u + lateral * left;
}

double RouteGeometry::HeadingAt(double s) const {
  const int i = SegmentAt(s);
  const Eigen::Vector2d u = points_[i + 1] - points_[i];
  return std::atan2(u.y(), u.x());
}

// ---- shapes -----------------------------------------------------------------------------

OrientedBox OrientedBox::Make(const Eigen::Vector3f& centre, const Eigen::Vector3f& half,
                              float yaw) {
  OrientedBox box;
  box.centre = centre;
  box.half = half;
  box.cos_yaw = std::cos(yaw);
  box.sin_yaw = std::sin(yaw);
  box.bound_radius = half.norm();
  return box;
}

QuadPrism QuadPrism::Make(const Eigen::Vector2f (&v)[4], float height) {
  QuadPrism prism;
  prism.height = height;
  prism.centre = Eigen::Vector2f::Zero();
  for (int i = 0; i < 4; ++i) {
    prism.vertices[i] = v[i];
    prism.centre += 0.25f * v[i];
    const Eigen::Vector2f edge = v[(i + 1) % 4] - v[i];
    prism.outward[i] = Eigen::Vector2f(edge.y(), -edge.x()).normalized();  // right of a CCW edge
    prism.offset[i] = prism.outward[i].dot(v[i]);
  }
  float radius = 0.0f;
  for (const Eigen::Vector2f& vertex : v) radius = std::max(radius, (vertex - prism.centre).norm());
  prism.bound_radius = std::hypot(radius, 0.5f * height);
  return prism;
}

// ---- Scene ------------------------------------------------------------------------------

Scene::Scene(const World& world) : world_(world), route_(world.route.centerline) {
  const double half = 0.5 * world.route.width;
  const double sign = world.curb.side == CurbSide::kRight ? -1.0 : 1.0;
  curb_inner_ = sign * half;
  curb_outer_ = sign * (half + world.curb.width);
  curb_band_low_ = std::min(curb_inner_, curb_outer_);
  curb_band_high_ = std::max(curb_inner_, curb_outer_);

  // Curb pieces between mitred joints of the offset polylines.
  const std::vector<Eigen::Vector2d>& p = route_.points();
  const int n = static_cast<int>(p.size());
  std::vector<Eigen::Vector2d> normals;  // left normals per segment
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d u = (p[i + 1] - p[i]).normalized();
    normals.emplace_back(-u.y(), u.x());
  }
  const auto mitre = [&](int vertex) {
    if (vertex == 0) return normals.front();
    if (vertex == n - 1) return normals.back();
    const Eigen::Vector2d a = normals[vertex - 1], b = normals[vertex];
    return Eigen::Vector2d((a + b) / (1.0 + a.dot(b)));
  };
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d m0 = mitre(i), m1 = mitre(i + 1);
    Eigen::Vector2f quad[4] = {
        (p[i] + curb_inner_ * m0).cast<float>(), (p[i + 1] + curb_inner_ * m1).cast<float>(),
        (p[i + 1] + curb_outer_ * m1).cast<float>(), (p[i] + curb_outer_ * m0).cast<float>()};
    // Make the order counter-clockwise.
    const auto area2 = [&]() {
      float a = 0.0f;
      for (int k = 0; k < 4; ++k) {
        a += quad[k].x() * quad[(k + 1) % 4].y() - quad[(k + 1) % 4].x() * quad[k].y();
      }
      return a;
    };
    if (area2() < 0.0f) std::swap(quad[1], quad[3]);
    curb_pieces_.push_back(QuadPrism::Make(quad, static_cast<float>(world.curb.height)));
    // The distance to a segment is convex, so over the convex quad it peaks at a vertex; a
    // millimetre more covers the float vertices.
    double extent = 0.0;
    for (const Eigen::Vector2f& vertex : quad) {
      extent = std::max(extent, route_.SegmentDistance(i, vertex.cast<double>()));
    }
    curb_piece_extent_.push_back(extent + 1e-3);
  }
  IndexCurbPieces();

  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const Obstacle& o = world.obstacles[i];
    if (o.type == ObstacleType::kCylinder) {
      obstacle_cylinders_.push_back({o.position.cast<float>(), static_cast<float>(0.5 * o.size.x()),
                                     0.0f, static_cast<float>(o.size.z())});
      obstacle_cylinder_index_.push_back(static_cast<int>(i));
    } else {
      const Eigen::Vector3f centre(o.position.x(), o.position.y(), o.bottom + 0.5 * o.size.z());
      obstacle_boxes_.push_back(
          OrientedBox::Make(centre, (0.5 * o.size).cast<float>(), static_cast<float>(o.yaw)));
      obstacle_box_index_.push_back(static_cast<int>(i));
    }
  }
  for (const Marker& marker : world.markers) {
    markers_.push_back({marker.position.cast<float>(), static_cast<float>(marker.radius)});
  }
  for (const Checkerboard& board : world.boards) {
    const Eigen::Matrix3d r = board.T_world_board.linear();
    boards_.push_back({board.T_world_board.translation().cast<float>(), r.col(0).cast<float>(),
                       r.col(1).cast<float>(), r.col(2).cast<float>(),
                       static_cast<float>(board.cols * board.square),
                       static_cast<float>(board.rows * board.square),
                       static_cast<float>(board.square)});
  }
}

void Scene::IndexCurbPieces() {
  const int cells = route_.near_cell_count();
  if (cells == 0 || curb_pieces_.size() > 0xFFFF) return;
  const double half_diagonal = std::sqrt(0.5) * route_.near_cell_side();
  // Per piece only the cells whose centres lie in its segment's box widened by the limit (any
  // centre within the limit of the segment lies there), not every cell of the grid: the index
  // is built in time that grows with the route's length, not with the grid's area times the
  // pieces. Pieces go in in index order, so each cell's list is in index order.
  const std::vector<Eigen::Vector2d>& points = route_.points();
  std::vector<std::vector<int>> cells_of(curb_pieces_.size());
  std::vector<std::uint32_t> count(static_cast<std::size_t>(cells) + 1, 0);
  for (std::size_t i = 0; i < curb_pieces_.size(); ++i) {
    const double limit = curb_piece_extent_[i] + kCurbCellReach + half_diagonal;
    const Eigen::Vector2d lo = points[i].cwiseMin(points[i + 1]).array() - limit;
    const Eigen::Vector2d hi = points[i].cwiseMax(points[i + 1]).array() + limit;
    for (const int cell : route_.NearCellsCentredIn(lo, hi)) {
      if (route_.SegmentDistanceSquared(static_cast<int>(i), route_.NearCellCentre(cell)) <=
          limit * limit) {
        cells_of[i].push_back(cell);
        ++count[static_cast<std::size_t>(cell) + 1];
      }
    }
  }
  curb_cell_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
  for (int cell = 0; cell < cells; ++cell) {
    curb_cell_start_[cell + 1] = curb_cell_start_[cell] + count[cell + 1];
  }
  curb_cell_pieces_.resize(curb_cell_start_.back());
  std::vector<std::uint32_t> next(curb_cell_start_.begin(), curb_cell_start_.end() - 1);
  for (std::size_t i = 0; i < curb_pieces_.size(); ++i) {
    for (const int cell : cells_of[i]) {
      curb_cell_pieces_[next[cell]++] = static_cast<std::uint16_t>(i);
    }
  }
}

std::vector<Eigen::Vector3d> Checkerboard::InnerCorners() const {
  std::vector<Eigen::Vector3d> corners;
  for (int row = 1; row < rows; ++row) {
    for (int col = 1; col < cols; ++col) corners.emplace_back(col * square, row * square, 0.0);
  }
  return corners;
}

OrientedBox Scene::RobotBody(const Pose2& T_world_base) {
  constexpr robot::Footprint kBody = robot::kPioneerFootprint;
  constexpr float kFront = static_cast<float>(kBody.front), kRear = static_cast<float>(kBody.rear),
                  kHalfWidth = static_cast<float>(kBody.half_width),
                  kHeight = static_cast<float>(kBody.height);
  const Eigen::Vector2d centre_base(0.5 * (kFront - kRear), 0.0);
  const Eigen::Vector2d centre = T_world_base * centre_base;
  return OrientedBox::Make(Eigen::Vector3f(centre.x(), centre.y(), 0.5f * kHeight),
                           Eigen::Vector3f(0.5f * (kFront + kRear), kHalfWidth, 0.5f * kHeight),
                           static_cast<float>(T_world_base.yaw));
}

bool Scene::CurbDisguisedAt(double s) const {
  for (const auto& [s0, s1] : world_.curb.disguised) {
    if (s >= s0 && s <= s1) return true;
  }
  return false;
}

SurfaceKind Scene::GroundKindAt(const Eigen::Vector2d& point, RouteLocation* location) const {
  const RouteLocation at = route_.Locate(point);
  if (location) *location = at;
  return GroundKindOf(at);
}

int AzimuthCull::SectorOf(const Eigen::Vector3f& d) {
  // Below 1e-4 of horizontal travel per metre the azimuth means nothing.
  if (d.head<2>().squaredNorm() < 1e-8f) return kSectors;
  const double azimuth = std::atan2(static_cast<double>(d.y()), static_cast<double>(d.x()));
  const int sector = static_cast<int>(std::floor((azimuth + kPi) / (2.0 * kPi) * kSectors));
  return std::clamp(sector, 0, kSectors - 1);
}

AzimuthCull Scene::CullByAzimuth(const DynamicState& dynamic, const Eigen::Vector2d& eye,
                                 double yaw, double spread) const {
  AzimuthCull cull;  // masks value-initialised: nothing tested yet
  constexpr int n = AzimuthCull::kSectors;
  cull.masks[n] = ~std::uint64_t{0};
  int bit = 0;
  bool overflow = false;
  std::array<std::pair<double, int>, 64> nearest;  // per solid: how near a ray's origin, bit
  // A ray whose xy track passes within r of c (the solid's footprint) and leaves within
  // `spread` of the eye has its direction within asin((r + spread) / |c − eye|) of c's
  // azimuth from the eye; nearer than r + spread, any direction may reach it.
  const auto add = [&](const Eigen::Vector2d& centre, double radius) {
    if (bit >= 64) {
      overflow = true;
      return;
    }
    const std::uint64_t flag = std::uint64_t{1} << bit++;
    const Eigen::Vector2d rel = centre - eye;
    const double distance = rel.norm(), reach = radius + spread;
    nearest[static_cast<std::size_t>(bit - 1)] = {distance > reach ? distance - reach : 0.0,
                                                  bit - 1};
    if (!(distance > reach)) {
      for (int s = 0; s < n; ++s) cull.masks[s] |= flag;
      return;
    }
    // A milliradian more covers the float rays' rounding.
    const double half = std::asin(reach / distance) + 1e-3;
    const double middle = std::atan2(rel.y(), rel.x()) - yaw;
    const double width = 2.0 * kPi / n;
    const int first = static_cast<int>(std::floor((middle - half + kPi) / width));
    const int last = static_cast<int>(std::floor((middle + half + kPi) / width));
    for (int k = first; k <= last && k < first + n; ++k) cull.masks[((k % n) + n) % n] |= flag;
  };
  for (const OrientedBox& box : obstacle_boxes_) {
    add(box.centre.head<2>().cast<double>(), std::hypot(box.half.x(), box.half.y()));
  }
  for (const VerticalCylinder& c : obstacle_cylinders_) add(c.centre.cast<double>(), c.radius);
  for (const Sphere& m : markers_) add(m.centre.head<2>().cast<double>(), m.radius);
  for (const VerticalCylinder& c : dynamic.legs) add(c.centre.cast<double>(), c.radius);
  for (const VerticalCylinder& c : dynamic.pedestrians) add(c.centre.cast<double>(), c.radius);
  const OrientedBox& body = dynamic.robot_body;
  add(body.centre.head<2>().cast<double>(), std::hypot(body.half.x(), body.half.y()));
  // The hand's spheres as one: their bounding circle.
  Eigen::Vector2d hand_centre = Eigen::Vector2d::Zero();
  for (const Sphere& part : dynamic.hand) hand_centre += part.centre.head<2>().cast<double>();
  double hand_radius = 0.0;
  if (!dynamic.hand.empty()) hand_centre /= static_cast<double>(dynamic.hand.size());
  for (const Sphere& part : dynamic.hand) {
    hand_radius = std::max(
        hand_radius, (part.centre.head<2>().cast<double>() - hand_centre).norm() + part.radius);
  }
  add(hand_centre, hand_radius);
  if (overflow) {
    cull.masks.fill(~std::uint64_t{0});
    cull.reach_count = 1;  // every solid within any reach
    cull.reach_distances[0] = -std::numeric_limits<float>::infinity();
    cull.reach_masks[0] = ~std::uint64_t{0};
    return cull;
  }
  // The solids' distances as floats a centimetre less: the reach a ray's floats give may
  // round below the exact one.
  constexpr double kReachMargin = 1e-2;  // m
  std::sort(nearest.begin(), nearest.begin() + bit);
  std::uint64_t reachable = 0;
  for (int k = 0; k < bit; ++k) {
    reachable |= std::uint64_t{1} << nearest[static_cast<std::size_t>(k)].second;
    cull.reach_distances[static_cast<std::size_t>(k)] =
        static_cast<float>(nearest[static_cast<std::size_t>(k)].first - kReachMargin);
    cull.reach_masks[static_cast<std::size_t>(k)] = reachable;
  }
  cull.reach_count = bit;
  return cull;
}

namespace {
// Where a descending ray with these constants comes down to the curb's top height (xy, m).
Eigen::Vector2d CurbTopPoint(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                             const RayConstants& constants) {
  const Eigen::Vector3f top = o + constants.t_curb_top * d;
  return {top.x(), top.y()};
}
}  // namespace

template <class Visit>
bool Scene::ForCurbPieceCandidates(const Eigen::Vector2d& ground, double reach, bool every_piece,
                                   const Visit& visit) const {
  // The pieces the ground hit's cell lists (on a long route most are far from it), or every
  // piece.
  const int cell =
      curb_cell_start_.empty() || reach > kCurbCellReach ? -1 : route_.NearCellOf(ground);
  if (cell >= 0 && !every_piece) {
    for (std::uint32_t k = curb_cell_start_[cell]; k < curb_cell_start_[cell + 1]; ++k) {
      if (!visit(static_cast<std::size_t>(curb_cell_pieces_[k]))) return false;
    }
    return true;
  }
  for (std::size_t i = 0; i < curb_pieces_.size(); ++i) {
    if (!visit(i)) return false;
  }
  return true;
}

bool Scene::PieceWithinReach(std::size_t i, const Eigen::Vector2d& ground, double reach) const {
  const double limit = curb_piece_extent_[i] + reach;
  return route_.SegmentDistanceSquared(static_cast<int>(i), ground) <= limit * limit;
}

bool Scene::PathClearOfPiece(std::size_t i, const Eigen::Vector2d& top,
                             const Eigen::Vector2d& ground) const {
  // A piece lies between its segment's offset lines at the curb's two edges (its mitred ends
  // are on them), and a straight path's offset from a line is linear along it: both ends
  // beyond the same edge keep the whole path off the piece. The margin covers the pieces'
  // float corners and the ray's float points, far below a millimetre on a route of kilometres.
  constexpr double kMargin = 1e-2;  // m
  const int segment = static_cast<int>(i);
  const double from_top = route_.LineOffset(segment, top),
               from_ground = route_.LineOffset(segment, ground);
  const double low = curb_band_low_ - kMargin, high = curb_band_high_ + kMargin;
  return (from_top < low && from_ground < low) || (from_top > high && from_ground > high);
}

OMNIGUIDE_HOT_PATH bool Scene::RayMissesCurb(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                                             const RayConstants& constants,
                                             const Eigen::Vector2d& ground) const {
  if (!(d.z() < 0.0f)) return false;
  const Eigen::Vector2d top = CurbTopPoint(o, d, constants);
  // The cheaper test first: most rays here pass every piece.
  return ForCurbPieceCandidates(ground, constants.curb_reach, false, [&](std::size_t i) {
    return PathClearOfPiece(i, top, ground) || !PieceWithinReach(i, ground, constants.curb_reach);
  });
}

bool Scene::HitCurbNear(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                        const Eigen::Vector2d& ground, const Eigen::Vector2d& top, double reach,
                        bool every_piece, float t_min, float& t_best, Hit& hit) const {
  bool found = false;
  ForCurbPieceCandidates(ground, reach, every_piece, [&](std::size_t i) {
    // Every piece is tested in full when asked for all of them (to show the rest is exact).
    if (every_piece || (!PathClearOfPiece(i, top, ground) && PieceWithinReach(i, ground, reach))) {
      found |= HitCurbPiece(o, d, curb_pieces_[i], t_min, t_best, hit);
    }
    return true;
  });
  return found;
}

namespace {
// RayConstants' heights part (the body not looked at) for curbs `curb_height` m high.
RayConstants HeightsOf(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float curb_height) {
  RayConstants constants;
  if (d.z() < 0.0f) {
    constants.t_ground = -o.z() / d.z();
    constants.t_curb_top = o.z() > curb_height ? (curb_height - o.z()) / d.z() : 0.0f;
    // A millimetre more covers the rounding of the ground hit's route lookup.
    constants.curb_reach = (constants.t_ground - constants.t_curb_top) * d.head<2>().norm() + 1e-3f;
  }
  return constants;
}
}  // namespace

RayConstants Scene::ConstantsOf(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                                float t_min) const {
  RayConstants constants = HeightsOf(o, d, static_cast<float>(world_.curb.height));
  // The body in the base frame: its box has no yaw there, so its face normals are its axes.
  const OrientedBox body = RobotBody(Pose2{});
  float t_body = std::numeric_limits<float>::infinity();
  Eigen::Vector3f normal;
  if ((d.z() < 0.0f || o.z() <= body.centre.z() + body.half.z()) &&
      HitBox(o, d, body, t_min, t_body, normal)) {
    constants.t_body = t_body;
    for (int axis = 0; axis < 3; ++axis) {
      if (normal(axis) != 0.0f) {
        constants.body_face = static_cast<std::int8_t>(2 * axis + (normal(axis) > 0.0f ? 1 : 0));
      }
    }
  }
  return constants;
}

namespace {
// Whether AzimuthCull's bit `b` of `solids` says the ray cannot reach that solid (past 64 none
// is culled).
inline bool Culled(std::uint64_t solids, std::size_t b) {
  return b < 64 && ((solids >> b) & 1u) == 0;
}
// Whether every one of `count` solids from bit `first` on is culled (a group skipped at once).
inline bool AllCulled(std::uint64_t solids, std::size_t first, std::size_t count) {
  if (count == 0) return true;
  if (first + count > 64) return false;
  const std::uint64_t ones = count == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << count) - 1;
  return (solids & (ones << first)) == 0;
}
}  // namespace

bool Scene::HitSolidsBeforeBody(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                                const DynamicState& dynamic, float t_min, std::uint64_t solids,
                                float& t_best, Hit& hit) const {
  bool found = false;
  Eigen::Vector3f normal;
  // One group of `count` solids from bit `first` on: skipped at once when the cull leaves none
  // of it, else each solid it leaves is tested (`hits`, which also says whether the solid is
  // there now) and a hit is marked `kind`, index `index_of`.
  std::size_t first = 0;
  const auto test_group = [&](std::size_t count, SurfaceKind kind, const auto& hits,
                              const auto& index_of) {
    if (!AllCulled(solids, first, count)) {
      for (std::size_t i = 0; i < count; ++i) {
        if (Culled(solids, first + i) || !hits(i)) continue;
        hit = MakeHit(t_best, normal, kind, index_of(i));
        found = true;
      }
    }
    first += count;
  };
  const auto own_index = [](std::size_t i) { return static_cast<int>(i); };
  test_group(
      obstacle_boxes_.size(), SurfaceKind::kObstacle,
      [&](std::size_t i) {
        return dynamic.ObstaclePresent(obstacle_box_index_[i]) &&
               HitBox(o, d, obstacle_boxes_[i], t_min, t_best, normal);
      },
      [&](std::size_t i) { return obstacle_box_index_[i]; });
  test_group(
      obstacle_cylinders_.size(), SurfaceKind::kObstacle,
      [&](std::size_t i) {
        return dynamic.ObstaclePresent(obstacle_cylinder_index_[i]) &&
               HitCylinder(o, d, obstacle_cylinders_[i], t_min, t_best, normal);
      },
      [&](std::size_t i) { return obstacle_cylinder_index_[i]; });
  test_group(
      markers_.size(), SurfaceKind::kMarker,
      [&](std::size_t i) { return HitSphere(o, d, markers_[i], t_min, t_best, normal); },
      own_index);
  test_group(
      dynamic.legs.size(), SurfaceKind::kLeg,
      [&](std::size_t i) { return HitCylinder(o, d, dynamic.legs[i], t_min, t_best, normal); },
      own_index);
  test_group(
      dynamic.pedestrians.size(), SurfaceKind::kPedestrian,
      [&](std::size_t i) {
        return HitCylinder(o, d, dynamic.pedestrians[i], t_min, t_best, normal);
      },
      [&](std::size_t i) { return dynamic.pedestrian_of[i]; });
  return found;
}

bool Scene::HitBoards(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
                      float& t_best, Hit& hit) const {
  bool found = false;
  for (std::size_t i = 0; i < boards_.size(); ++i) {
    const BoardPlane& b = boards_[i];
    const float facing = b.normal.dot(d);
    if (std::abs(facing) < 1e-9f) continue;
    const float t = b.normal.dot(b.origin - o) / facing;
    if (!(t > t_min && t < t_best)) continue;
    const Eigen::Vector3f q = o + t * d - b.origin;
    const float u = q.dot(b.x_axis), v = q.dot(b.y_axis);
    if (u < -b.margin || v < -b.margin || u > b.width + b.margin || v > b.height + b.margin)
      continue;
    t_best = t;
    const Eigen::Vector3f normal = facing < 0.0f ? b.normal : Eigen::Vector3f(-b.normal);
    hit = MakeHit(t_best, normal, SurfaceKind::kBoard, static_cast<int>(i));
    found = true;
  }
  return found;
}

namespace {
// A query's answer: the hit at t_best if there was one (nullopt: the sky), with the ground
// hit's route location when the ground is what it met and the location is known.
std::optional<Hit> FinishedHit(bool found, float t_best, Hit hit, const RouteLocation* ground) {
  if (!found) return std::nullopt;
  hit.t = t_best;
  if (ground != nullptr && hit.kind == SurfaceKind::kRoad) {
    hit.route = *ground;
    hit.has_route = true;
  }
  return hit;
}
}  // namespace

OMNIGUIDE_HOT_PATH std::optional<Hit> Scene::Intersect(
    const Eigen::Vector3f& o, const Eigen::Vector3f& d, const DynamicState& dynamic, float t_min,
    float t_max, std::uint64_t solids, bool every_curb_piece, const RayConstants* constants) const {
  Hit hit;
  float t_best = t_max;
  bool found = false;
  // The bounded solids' bits (AzimuthCull's order): obstacle boxes, obstacle cylinders,
  // markers, the follower's legs, pedestrians, the robot body, the hand.
  const std::size_t body_bit = BodyBit(dynamic);
  const std::size_t hand_bit = body_bit + 1;
  const OrientedBox& body = dynamic.robot_body;
  // The body's hit, known from the constants: in the world its face's normal turns with the
  // robot, as HitBox turns it.
  const auto hit_body_at = [&](float t) {
    t_best = t;
    hit = MakeHit(t_best, BodyFaceNormal(body, constants->body_face), SurfaceKind::kRobotBody, -1);
    found = true;
  };
  const bool body_known =
      constants != nullptr && constants->body_known && !Culled(solids, body_bit);
  const bool body_ahead = body_known && constants->t_body > t_min && constants->t_body < t_best;
  // A ray that meets the robot's body before it comes down to the curb's height meets neither
  // the ground nor the curb.
  RouteLocation ground_location;
  bool have_location = false;
  if (body_ahead && constants->t_body <= constants->t_curb_top) {
    hit_body_at(constants->t_body);
  } else {
    found |= HitStreet(o, d, constants, t_min, every_curb_piece, t_best, hit, ground_location,
                       have_location);
  }
  // The bounded solids, each skipped when the cull says the ray cannot reach it; those before
  // the body all at once when none of them is left (most rays).
  if (body_bit >= 64 || (solids & ((std::uint64_t{1} << body_bit) - 1)) != 0) {
    found |= HitSolidsBeforeBody(o, d, dynamic, t_min, solids, t_best, hit);
  }
  found |= HitBoards(o, d, t_min, t_best, hit);
  // The robot's body lies below the camera: only descending rays (or rays from below its top
  // plate, as the sonar's) can meet it.
  Eigen::Vector3f normal;
  if (body_known) {
    // Taken above already when it comes first; otherwise if nothing met so far is nearer.
    if (constants->t_body > t_min && constants->t_body < t_best) hit_body_at(constants->t_body);
  } else if (!Culled(solids, body_bit) &&
             (d.z() < 0.0f || o.z() <= body.centre.z() + body.half.z()) &&
             HitBox(o, d, body, t_min, t_best, normal)) {
    hit = MakeHit(t_best, normal, SurfaceKind::kRobotBody, -1);
    found = true;
  }
  if (!Culled(solids, hand_bit)) {
    for (const Sphere& part : dynamic.hand) {
      if (HitSphere(o, d, part, t_min, t_best, normal)) {
        hit = MakeHit(t_best, normal, SurfaceKind::kHand, -1);
        found = true;
      }
    }
  }
  return FinishedHit(found, t_best, hit, have_location ? &ground_location : nullptr);
}

bool Scene::HitStreet(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                      const RayConstants* constants, float t_min, bool every_curb_piece,
                      float& t_best, Hit& hit, RouteLocation& ground_location,
                      bool& have_location) const {
  // The ground plane, and the curb only where the ray is low enough near the curb band: a ray
  // is within the curb's height only between t_top and t_ground, i.e. over a short stretch of
  // ground around its ground hit, so one route lookup there decides whether to test the curb.
  bool found = false;
  const auto test_curb = [&] {
    for (const QuadPrism& piece : curb_pieces_)
      found |= HitCurbPiece(o, d, piece, t_min, t_best, hit);
  };
  if (d.z() < 0.0f) {
    const RayConstants c =
        constants ? *constants : HeightsOf(o, d, static_cast<float>(world_.curb.height));
    const float t_ground = c.t_ground;
    if (t_ground >= t_best) {
      test_curb();  // the ground is out of range; the curb may not be
    } else if (t_ground > t_min) {
      t_best = t_ground;
      hit.normal = Eigen::Vector3f::UnitZ();
      hit.kind = SurfaceKind::kRoad;  // refined by GroundKindOf when shading
      found = true;
      const Eigen::Vector3f g = o + t_ground * d;
      if (!have_location) ground_location = route_.Locate(Eigen::Vector2d(g.x(), g.y()));
      have_location = true;
      if (!GroundHitMissesCurb(ground_location, c.curb_reach)) {
        found |= HitCurbNear(o, d, Eigen::Vector2d(g.x(), g.y()), CurbTopPoint(o, d, c),
                             c.curb_reach, every_curb_piece, t_min, t_best, hit);
      }
    }
  } else if (o.z() <= static_cast<float>(world_.curb.height)) {
    test_curb();  // a level or rising ray from below the curb's top
  }
  return found;
}

OMNIGUIDE_HOT_PATH std::optional<Hit> Scene::IntersectStreet(const Eigen::Vector3f& o,
                                                             const Eigen::Vector3f& d,
                                                             const RayConstants& constants,
                                                             float t_min, float t_max,
                                                             const RouteLocation* ground) const {
  Hit hit;
  float t_best = t_max;
  RouteLocation ground_location = ground ? *ground : RouteLocation{};
  bool have_location = ground != nullptr;
  const bool found =
      HitStreet(o, d, &constants, t_min, false, t_best, hit, ground_location, have_location);
  return FinishedHit(found, t_best, hit, have_location ? &ground_location : nullptr);
}

}  // namespace omniguide::sim
