#include "omniguide/nav/route_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "omniguide/core/units.h"

namespace omniguide::nav {
namespace {

// m: a segment shorter than this has no direction of its own (a stop and a turn recorded at
// one place); it takes the next real segment's.
constexpr double kShortSegment = 0.05;

Eigen::Vector2d LeftOf(double direction) { return {-std::sin(direction), std::cos(direction)}; }

}  // namespace

const char* ToString(SegmentKind kind) { return kind == SegmentKind::kCurb ? "curb" : "blind"; }

bool RouteTrackerOptions::IsValid(std::string* error) const {
  if (!(lookahead > 0.0 && heading_gain > 0.0 && max_angular > 0.0 && max_approach > 0.0 &&
        max_approach < kPi / 2.0 && turn_threshold > 0.0 && turn_rate > 0.0 &&
        turn_tolerance > 0.0 && turn_tolerance < turn_threshold && corner_window >= 0.0)) {
    if (error) {
      *error = "route tracker: gains, rates and distances must be > 0, tolerance < threshold";
    }
    return false;
  }
  return true;
}

RouteTracker::RouteTracker(std::vector<PathNode> planned, const RouteTrackerOptions& options)
    : nodes_(std::move(planned)), options_(options) {
  arrived_ = nodes_.size() < 2;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].type == NodeType::kTurning || TurnsAt(static_cast<int>(i))) {
      corners_.push_back(nodes_[i].position);
    }
  }
}

bool RouteTracker::NearCorner(const Pose2& estimate, double radius) const {
  return std::any_of(corners_.begin(), corners_.end(), [&](const Eigen::Vector2d& corner) {
    return (corner - estimate.translation()).norm() < radius;
  });
}

bool RouteTracker::InCornerZone(const Pose2& estimate, double zone) const {
  return (from().type == NodeType::kTurning && Along(estimate) < zone) ||
         (to().type == NodeType::kTurning && Remaining(estimate) < zone);
}

SegmentKind RouteTracker::KindOf(int segment) const {
  const PathNode& a = nodes_[segment];
  const PathNode& b = nodes_[segment + 1];
  return a.guide_distance && b.guide_distance ? SegmentKind::kCurb : SegmentKind::kBlind;
}

double RouteTracker::Direction(int segment) const {
  const int last = static_cast<int>(nodes_.size()) - 2;
  for (int i = std::clamp(segment, 0, last); i <= last; ++i) {
    const Eigen::Vector2d v = nodes_[i + 1].position - nodes_[i].position;
    if (v.norm() >= kShortSegment) return std::atan2(v.y(), v.x());
  }
  return nodes_.back().heading;
}

double RouteTracker::length() const { return (to().position - from().position).norm(); }

double RouteTracker::Along(const Pose2& estimate) const {
  // Alg. 6.2 Steps 1, 3, 4: L_wv = W·V/|V|.
  const double d = Direction(segment_);
  return (estimate.translation() - from().position).dot(Eigen::Vector2d(std::cos(d), std::sin(d)));
}

double RouteTracker::CrossTrack(const Pose2& estimate) const {
  const int reference = Reference(segment_);
  return (estimate.translation() - nodes_[reference].position).dot(LeftOf(Direction(reference)));
}

bool RouteTracker::TurnAtEnd() const { return !arrived_ && TurnsAt(segment_ + 1); }

bool RouteTracker::TurnsAt(int node) const {
  if (node <= 0 || node + 1 >= static_cast<int>(nodes_.size())) return false;
  return std::abs(WrapAngle(Direction(node) - Direction(node - 1))) > options_.turn_threshold;
}

int RouteTracker::Advance(const Pose2& estimate) {
  int passed = 0;
  while (!arrived_) {
    if (Along(estimate) < length()) break;  // Step 4: not there yet
    if (TurnAtEnd()) break;                 // the caller turns first, then FinishTurn()
    ++segment_;
    ++passed;
    if (segment_ + 1 >= static_cast<int>(nodes_.size())) {
      arrived_ = true;
      segment_ = static_cast<int>(nodes_.size()) - 2;
    }
  }
  return passed;
}

void RouteTracker::FinishTurn() {
  if (arrived_) return;
  ++segment_;
  if (segment_ + 1 >= static_cast<int>(nodes_.size())) {
    arrived_ = true;
    segment_ = static_cast<int>(nodes_.size()) - 2;
  }
}

int RouteTracker::Reference(int segment) const {
  const int next = segment + 1;
  if (nodes_[segment].type != NodeType::kTurning || KindOf(segment) != SegmentKind::kCurb ||
      next + 1 >= static_cast<int>(nodes_.size()) || KindOf(next) != SegmentKind::kCurb ||
      nodes_[next + 1].type == NodeType::kTurning ||
      std::abs(WrapAngle(Direction(next) - Direction(segment))) > options_.turn_threshold) {
    return segment;
  }
  return next;
}

double RouteTracker::SetDistance(const Pose2& estimate) const {
  if (Reference(segment_) != segment_) return *to().guide_distance;
  const double da = from().guide_distance.value_or(0.0);
  const double db = to().guide_distance.value_or(da);
  const double f = length() > 0.0 ? std::clamp(Along(estimate) / length(), 0.0, 1.0) : 1.0;
  return da + f * (db - da);
}

CurbLine RouteTracker::CurbLineOf(int segment) const {
  segment = Reference(segment);
  const PathNode& a = nodes_[segment];
  const PathNode& b = nodes_[segment + 1];
  const double side = SideSign(a.curb_side);
  const double direction = Direction(segment);
  // Each node lies d_node2line from the guide line, on the sidewalk side.
  const Eigen::Vector2d toward_sidewalk = side * LeftOf(direction);
  const Eigen::Vector2d ca = a.position - a.guide_distance.value_or(0.0) * toward_sidewalk;
  const Eigen::Vector2d cb = b.position - b.guide_distance.value_or(0.0) * toward_sidewalk;
  const Eigen::Vector2d along = cb - ca;
  return {ca, along.norm() >= kShortSegment ? std::atan2(along.y(), along.x()) : direction};
}

double RouteTracker::SteerAlongSegment(const Pose2& estimate) const {
  const double direction = Direction(Reference(segment_));
  const double approach = std::clamp(-std::atan2(CrossTrack(estimate), options_.lookahead),
                                     -options_.max_approach, options_.max_approach);
  const double error = WrapAngle(direction + approach - estimate.yaw);
  return std::clamp(options_.heading_gain * error, -options_.max_angular, options_.max_angular);
}

robot::VelocityCommand RouteTracker::TurnCommand(double heading) const {
  const double remaining = WrapAngle(TurnHeading() - heading);
  robot::VelocityCommand c;
  c.angular = std::copysign(std::min(options_.turn_rate, 2.0 * std::abs(remaining)), remaining);
  return c;
}

bool RouteTracker::TurnDone(double heading) const {
  return std::abs(WrapAngle(TurnHeading() - heading)) <= options_.turn_tolerance;
}

double RouteTracker::TurnSweepClearance(const Pose2& estimate) const {
  double clearance = std::numeric_limits<double>::infinity();
  if (segment_ + 2 >= static_cast<int>(nodes_.size())) return clearance;
  const double turn = WrapAngle(TurnHeading() - estimate.yaw);
  // The two taught curb lines meet at the curb's corner. Turning away from the curb's side
  // (left with the curb on the right) it is an outer corner: the sidewalk lies on the
  // sidewalk side of both lines, and a body corner's clearance is the nearer of the two.
  // Turning toward it, an inner corner: the road is the quadrant beyond both, the sidewalk
  // side of either line is sidewalk (the next line's extension behind the robot is the
  // pavement it came along), and the farther of the two bounds the clearance from below.
  struct Edge {
    CurbLine line;
    Eigen::Vector2d toward_sidewalk;
  };
  std::vector<Edge> edges;
  double side = 1.0;
  for (const int segment : {segment_, segment_ + 1}) {
    const PathNode& a = nodes_[segment];
    if (KindOf(segment) != SegmentKind::kCurb) continue;
    side = SideSign(a.curb_side);
    const CurbLine line = CurbLineOf(segment);
    edges.push_back({line, side * LeftOf(line.direction)});
  }
  if (edges.empty()) return clearance;
  const bool outer = turn * side > 0.0;
  if (!outer && edges.size() < 2) return clearance;  // one line: its extension may be pavement
  // The sweep in steps of at most ≈ 3° (the corners' reach changes smoothly with the yaw).
  const int steps = 1 + static_cast<int>(std::ceil(std::abs(turn) / 0.05));
  for (int k = 0; k <= steps; ++k) {
    const double yaw = estimate.yaw + turn * static_cast<double>(k) / steps;
    const Eigen::Vector2d forward(std::cos(yaw), std::sin(yaw)), left = LeftOf(yaw);
    for (const double x : {robot::kPioneerFootprint.front, -robot::kPioneerFootprint.rear}) {
      for (const double y :
           {robot::kPioneerFootprint.half_width, -robot::kPioneerFootprint.half_width}) {
        const Eigen::Vector2d corner = estimate.translation() + x * forward + y * left;
        double d = outer ? std::numeric_limits<double>::infinity()
                         : -std::numeric_limits<double>::infinity();
        for (const Edge& e : edges) {
          const double to_edge = (corner - e.line.point).dot(e.toward_sidewalk);
          d = outer ? std::min(d, to_edge) : std::max(d, to_edge);
        }
        clearance = std::min(clearance, d);
      }
    }
  }
  return clearance;
}

}  // namespace omniguide::nav
