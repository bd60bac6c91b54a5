#include "omniguide/optics/coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "optics/segment_clip.h"

namespace omniguide::optics {
namespace {

// Slab test: does the segment p0–p1 pass through the box [lo, hi]?
bool SegmentHitsBox(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& lo,
                    const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = p1 - p0;
  double t0 = 0.0, t1 = 1.0;
  for (int axis = 0; axis < 3; ++axis) {
    if (!ClipToSlab(p0(axis), d(axis), lo(axis), hi(axis), t0, t1)) return false;
  }
  return true;
}

// Classifies ground points for one camera and body, with the transforms computed once.
class GroundViewer {
 public:
  GroundViewer(const TwoMirrorCamera& camera, const robot::Footprint& body)
      : camera_(camera),
        T_base_cam_(camera.T_base_cam()),
        T_cam_base_(T_base_cam_.inverse()),
        lo_(-body.rear, -body.half_width, 0.0),
        hi_(body.front, body.half_width, body.height) {}

  const Pose3& T_cam_base() const { return T_cam_base_; }

  GroundView View(const Eigen::Vector2d& ground_base) const {
    return View(Eigen::Vector3d(ground_base.x(), ground_base.y(), 0.0));
  }

  // Any point in the base frame: on the ground, or above it (an obstacle's face).
  GroundView View(const Eigen::Vector3d& g) const {
    if (g.x() >= lo_.x() && g.x() <= hi_.x() && g.y() >= lo_.y() && g.y() <= hi_.y() &&
        g.z() <= hi_.z()) {
      return GroundView::kNone;  // under or in the robot
    }
    const Eigen::Vector3d p_ccs = T_cam_base_ * g;
    bool seen[2] = {false, false};
    for (const MirrorId id : {MirrorId::kMirror1, MirrorId::kMirror2}) {
      if (camera_.CheckVisibility(p_ccs, id) != Visibility::kVisible) continue;
      // The incoming ray runs from the ground point to the reflection point on the mirror;
      // the robot's own body may block it.
      const Eigen::Vector3d p_focus = p_ccs - camera_.focus(id);
      const std::optional<Eigen::Vector3d> m =
          camera_.mirror(id).PointOnFocusRay(p_focus.normalized());
      if (!m) continue;
      const Eigen::Vector3d m_base = T_base_cam_ * (*m + camera_.focus(id));
      seen[id == MirrorId::kMirror1 ? 0 : 1] = !SegmentHitsBox(g, m_base, lo_, hi_);
    }
    if (seen[0] && seen[1]) return GroundView::kBoth;
    if (seen[0]) return GroundView::kMirror1Only;
    if (seen[1]) return GroundView::kMirror2Only;
    return GroundView::kNone;
  }

 private:
  const TwoMirrorCamera& camera_;
  Pose3 T_base_cam_, T_cam_base_;
  Eigen::Vector3d lo_, hi_;
};

// The triangulated range's 1-σ (m) of a point both mirrors see (CCS), NaN where the pair
// does not triangulate.
double RangeSigma(const TwoMirrorCamera& camera, const Eigen::Vector3d& p_ccs, double pixel_sigma) {
  const std::optional<StereoPoint> stereo =
      camera.Triangulate(camera.ProjectClosedForm(p_ccs, MirrorId::kMirror1),
                         camera.ProjectClosedForm(p_ccs, MirrorId::kMirror2), pixel_sigma);
  return stereo ? stereo->range_sigma : std::numeric_limits<double>::quiet_NaN();
}

StereoProbe Probe(const GroundViewer& viewer, const CoverageOptions& options,
                  const Eigen::Vector2d& direction) {
  StereoProbe probe;
  double run_start = -1.0;
  for (double s = 0.0; s <= options.probe_length; s += options.probe_step) {
    const bool both = viewer.View(Eigen::Vector2d(s * direction)) == GroundView::kBoth;
    if (both && run_start < 0.0) run_start = s;
    const bool run_ends = !both || s + options.probe_step > options.probe_length;
    if (run_start >= 0.0 && run_ends) {
      const double end = both ? s : s - options.probe_step;
      if (!probe.found && end - run_start >= options.min_stereo_run) {
        probe = {true, run_start, end};
        return probe;
      }
      run_start = -1.0;
    }
  }
  return probe;
}

}  // namespace

bool CoverageOptions::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(half_extent > 0.0 && half_extent <= 50.0)) return fail("half_extent must be in (0, 50] m");
  if (!(cell_size > 0.0) || half_extent / cell_size > 4000.0) {
    return fail("cell_size must be > 0 and give at most 8000 cells per side");
  }
  if (!(pixel_sigma > 0.0) || !std::isfinite(pixel_sigma))
    return fail("pixel_sigma must be > 0 px");
  if (!(probe_step > 0.0) || !(probe_length > probe_step)) return fail("bad probe step/length");
  if (!(min_stereo_run >= 0.0)) return fail("min_stereo_run must be >= 0 m");
  if (!(body.front >= 0.0 && body.rear >= 0.0 && body.half_width >= 0.0 && body.height >= 0.0)) {
    return fail("robot body dimensions must be >= 0 m");
  }
  return true;
}

Eigen::Vector2d CoverageMap::CellCentre(int row, int col) const {
  return {half_extent - (row + 0.5) * cell_size, half_extent - (col + 0.5) * cell_size};
}

GroundView ViewOfGroundPoint(const TwoMirrorCamera& camera, const robot::Footprint& body,
                             const Eigen::Vector2d& ground_base) {
  return GroundViewer(camera, body).View(ground_base);
}

Expected<CoverageMap> ComputeGroundCoverage(const TwoMirrorCamera& camera,
                                            const CoverageOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  CoverageMap map;
  map.cell_size = options.cell_size;
  map.half_extent = options.half_extent;
  map.pixel_sigma = options.pixel_sigma;
  map.cells_x = map.cells_y =
      static_cast<int>(std::ceil(2.0 * options.half_extent / options.cell_size));
  const std::size_t cells = static_cast<std::size_t>(map.cells_x) * map.cells_y;
  map.view.assign(cells, GroundView::kNone);
  map.range_sigma.assign(cells, std::numeric_limits<float>::quiet_NaN());
  const GroundViewer viewer(camera, options.body);
  const Pose3& T_cam_base = viewer.T_cam_base();

  const auto fill_rows = [&](int row_begin, int row_end) {
    for (int row = row_begin; row < row_end; ++row) {
      for (int col = 0; col < map.cells_x; ++col) {
        const Eigen::Vector2d g = map.CellCentre(row, col);
        const GroundView view = viewer.View(g);
        const std::size_t index = static_cast<std::size_t>(row) * map.cells_x + col;
        map.view[index] = view;
        if (view != GroundView::kBoth) continue;
        map.range_sigma[index] = static_cast<float>(RangeSigma(
            camera, T_cam_base * Eigen::Vector3d(g.x(), g.y(), 0.0), options.pixel_sigma));
      }
    }
  };
  const int threads =
      std::max(1, std::min(2, static_cast<int>(std::thread::hardware_concurrency())));
  std::vector<std::thread> workers;
  const int rows_per_thread = (map.cells_y + threads - 1) / threads;
  for (int t = 0; t < threads; ++t) {
    const int begin = t * rows_per_thread, end = std::min(map.cells_y, begin + rows_per_thread);
    if (begin < end) workers.emplace_back(fill_rows, begin, end);
  }
  for (std::thread& worker : workers) worker.join();

  std::vector<float> sigmas;
  for (std::size_t i = 0; i < cells; ++i) {
    if (map.view[i] != GroundView::kBoth) continue;
    map.both_area_m2 += options.cell_size * options.cell_size;
    if (std::isfinite(map.range_sigma[i])) sigmas.push_back(map.range_sigma[i]);
  }
  if (!sigmas.empty()) {
    std::nth_element(sigmas.begin(), sigmas.begin() + sigmas.size() / 2, sigmas.end());
    map.median_range_sigma_m = sigmas[sigmas.size() / 2];
  }

  map.ahead = Probe(viewer, options, {1.0, 0.0});
  map.behind = Probe(viewer, options, {-1.0, 0.0});
  map.left = Probe(viewer, options, {0.0, 1.0});
  map.right = Probe(viewer, options, {0.0, -1.0});
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  map.stereo_from_ahead_m = map.ahead.found ? map.ahead.from : kInfinity;
  map.stereo_from_side_m =
      (map.left.found && map.right.found) ? std::max(map.left.from, map.right.from) : kInfinity;
  const Pose3 T_base_cam = camera.T_base_cam();
  map.o1_height_m = T_base_cam.translation().z();
  map.lens_height_m = (T_base_cam * camera.lens_centre()).z();
  map.lens_clearance_m = map.lens_height_m - options.body.height;
  return map;
}

GroundView ViewOfPoint(const TwoMirrorCamera& camera, const robot::Footprint& body,
                       const Eigen::Vector3d& point_base) {
  return GroundViewer(camera, body).View(point_base);
}

bool StereoEnvelopeOptions::IsValid(std::string* error) const {
  const auto fail = [&](const std::string& reason) {
    if (error) *error = reason;
    return false;
  };
  if (!(min_distance >= 0.0 && max_distance > min_distance && max_distance <= 50.0))
    return fail("the envelope's distances must satisfy 0 <= min < max <= 50 m");
  if (!(distance_step > 0.0) || (max_distance - min_distance) / distance_step > 10000.0)
    return fail("the envelope's distance step must be > 0 and give at most 10000 columns");
  if (!(max_height > 0.0 && max_height <= 10.0)) return fail("the envelope's height in (0, 10] m");
  if (!(height_step > 0.0) || max_height / height_step > 10000.0)
    return fail("the envelope's height step must be > 0 and give at most 10000 rows");
  if (!std::isfinite(lateral) || std::abs(lateral) > 10.0)
    return fail("the envelope's lateral offset must be within 10 m");
  if (!(pixel_sigma > 0.0) || !std::isfinite(pixel_sigma))
    return fail("pixel_sigma must be > 0 px");
  return true;
}

Expected<StereoEnvelope> ComputeStereoEnvelope(const TwoMirrorCamera& camera,
                                               const StereoEnvelopeOptions& options) {
  std::string reason;
  if (!options.IsValid(&reason)) return Error::InvalidInput(reason);
  const GroundViewer viewer(camera, options.body);
  StereoEnvelope envelope;
  envelope.max_height = options.max_height;
  envelope.full_height_from_m = std::numeric_limits<double>::infinity();
  const int rows = static_cast<int>(std::floor(options.max_height / options.height_step + 1e-9));
  const int columns = static_cast<int>(
      std::floor((options.max_distance - options.min_distance) / options.distance_step + 1e-9));
  const auto range_sigma = [&](const Eigen::Vector3d& p_base) {
    return RangeSigma(camera, viewer.T_cam_base() * p_base, options.pixel_sigma);
  };

  for (int c = 0; c <= columns; ++c) {
    StereoEnvelopeColumn column;
    column.distance = options.min_distance + c * options.distance_step;
    for (int r = 0; r <= rows; ++r) {
      const double z = r * options.height_step;
      const Eigen::Vector3d p(column.distance, options.lateral, z);
      if (viewer.View(p) != GroundView::kBoth) continue;
      if (!column.seen) {
        column.seen = true;
        column.low = z;
      } else if (z - column.high > 1.5 * options.height_step) {
        column.contiguous = false;
      }
      column.high = z;
    }
    if (column.seen) {
      column.range_sigma_low = range_sigma({column.distance, options.lateral, column.low});
      column.range_sigma_high = range_sigma({column.distance, options.lateral, column.high});
      if (column.low <= 0.0 && column.high >= rows * options.height_step - 1e-9 &&
          column.contiguous && !std::isfinite(envelope.full_height_from_m)) {
        envelope.full_height_from_m = column.distance;
      }
    }
    envelope.columns.push_back(column);
  }
  return envelope;
}

}  // namespace omniguide::optics
