// Ground coverage of a mounted two-mirror camera: which ground points around the robot are
// seen by both mirrors (and so have range), by one, or by none, and how well the stereo pair
// measures their range. Used to choose the mount (`omniguide coverage`).
#pragma once

#include <cstdint>
#include <vector>

#include "omniguide/core/expected.h"
#include "omniguide/optics/two_mirror_camera.h"
#include "omniguide/robot/footprint.h"

namespace omniguide::optics {

struct CoverageOptions {
  double half_extent = 4.0;   ///< the map spans [−half_extent, half_extent]² around the axle (m)
  double cell_size = 0.02;    ///< m per map cell
  double pixel_sigma = 0.5;   ///< pixel noise for the range uncertainty (px)
  double probe_step = 0.002;  ///< sampling step along the side/ahead probes (m)
  double probe_length = 6.0;  ///< how far the probes look (m)
  /// A stereo stretch along a probe counts once it is at least this long (m), so a sliver of
  /// overlap does not count as "stereo from here on".
  double min_stereo_run = 0.5;
  robot::Footprint body;  ///< the robot's own body hides the ground next to it

  bool IsValid(std::string* error) const;
};

enum class GroundView : std::uint8_t { kNone = 0, kMirror1Only = 1, kMirror2Only = 2, kBoth = 3 };

/// Where along a probe from the axle centre the ground is first seen in stereo.
struct StereoProbe {
  bool found = false;
  double from = 0.0;  ///< m from the axle centre
  double to = 0.0;    ///< end of that stereo stretch (m), ≤ probe_length
};

struct CoverageMap {
  int cells_x = 0,
      cells_y = 0;  ///< the grid; row 0 is the largest x (ahead), col 0 largest y (left)
  double cell_size = 0.0;
  double half_extent = 0.0;
  double pixel_sigma = 0.0;        ///< px, the noise behind range_sigma
  std::vector<GroundView> view;    ///< row-major, cells_y rows × cells_x columns
  std::vector<float> range_sigma;  ///< m, NaN unless kBoth
  StereoProbe ahead, left, right, behind;
  double stereo_from_side_m = 0.0;   ///< max(left.from, right.from); inf if none
  double stereo_from_ahead_m = 0.0;  ///< ahead.from; inf if none
  double lens_height_m = 0.0;
  double o1_height_m = 0.0;
  double lens_clearance_m = 0.0;      ///< lens height above the body's top plate (m)
  double both_area_m2 = 0.0;          ///< ground area (within the map) seen by both mirrors
  double median_range_sigma_m = 0.0;  ///< over the kBoth cells

  /// Ground point (base frame) at the centre of cell (row, col).
  Eigen::Vector2d CellCentre(int row, int col) const;
};

/// What the camera sees of a ground point (base frame, z = 0).
GroundView ViewOfGroundPoint(const TwoMirrorCamera& camera, const robot::Footprint& body,
                             const Eigen::Vector2d& ground_base);

/// Computes the map; cost O(cells) projections, parallel over rows.
Expected<CoverageMap> ComputeGroundCoverage(const TwoMirrorCamera& camera,
                                            const CoverageOptions& options);

/// What the camera sees of any point in the base frame (m): on the ground or above it.
GroundView ViewOfPoint(const TwoMirrorCamera& camera, const robot::Footprint& body,
                       const Eigen::Vector3d& point_base);

/// The stereo envelope ahead: at each distance in front of the axle, which
/// heights both mirrors see, so that an obstacle's top and bottom can be measured there. The
/// height runs up to the guided person's (2.0 m), not the robot's: what the person walks into
/// counts.
struct StereoEnvelopeOptions {
  double min_distance = 0.3;    ///< m ahead of the axle
  double max_distance = 5.0;    ///< m
  double distance_step = 0.05;  ///< m
  double max_height = 2.0;      ///< m above the ground: the person's corridor
  double height_step = 0.01;    ///< m
  double lateral = 0.0;         ///< m to the left of the robot's axis (the slice's y)
  double pixel_sigma = 0.5;     ///< px, for the range uncertainty
  robot::Footprint body;        ///< the robot's own body hides the ground next to it
  bool IsValid(std::string* error) const;
};

struct StereoEnvelopeColumn {
  double distance = 0.0;         ///< m ahead of the axle
  bool seen = false;             ///< any height in stereo
  double low = 0.0, high = 0.0;  ///< the lowest and highest heights in stereo (m)
  bool contiguous = true;        ///< every height between low and high is in stereo
  double range_sigma_low = 0.0, range_sigma_high = 0.0;  ///< m, at low and at high
};

struct StereoEnvelope {
  std::vector<StereoEnvelopeColumn> columns;
  double max_height = 0.0;
  /// The nearest distance from which the whole corridor [0, max_height] is in stereo (inf: none).
  double full_height_from_m = 0.0;
};

Expected<StereoEnvelope> ComputeStereoEnvelope(const TwoMirrorCamera& camera,
                                               const StereoEnvelopeOptions& options = {});

}  // namespace omniguide::optics
