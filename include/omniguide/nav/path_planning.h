// Path planning (thesis Alg. 5.11 read as ERRATA 18): keep every extreme node (anything not a
// general point: start, end, turning, blind navigation) and, inside each interval between two
// extreme nodes, keep a general node as an inserted point whenever its distance from the last
// kept node reaches the threshold — fewer nodes, a position correction at least every
// `threshold` metres.
#pragma once

#include <string>
#include <vector>

#include "omniguide/nav/path_map.h"

namespace omniguide::nav {

struct PathPlanningOptions {
  double threshold = 3.0;  ///< m between correction points on a long interval
  bool IsValid(std::string* error) const;
};

/// T from S. Every non-general node of S is in T, in order; general nodes become kInserted.
std::vector<PathNode> PlanPath(const std::vector<PathNode>& recorded,
                               const PathPlanningOptions& options);

}  // namespace omniguide::nav
