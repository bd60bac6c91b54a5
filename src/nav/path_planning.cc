#include "omniguide/nav/path_planning.h"

#include <cmath>

namespace omniguide::nav {

bool PathPlanningOptions::IsValid(std::string* error) const {
  if (!(threshold > 0.0) || !std::isfinite(threshold)) {
    if (error) *error = "path planning threshold must be > 0 m";
    return false;
  }
  return true;
}

std::vector<PathNode> PlanPath(const std::vector<PathNode>& recorded,
                               const PathPlanningOptions& options) {
  std::vector<PathNode> planned;
  const PathNode* last_kept = nullptr;  // the interval's start or the previous inserted point
  for (const PathNode& node : recorded) {
    if (node.type != NodeType::kGeneral) {  // Step 1: an extreme point
      planned.push_back(node);
      last_kept = &node;
      continue;
    }
    // Step 3 (ERRATA 18): inside an interval, an inserted point each `threshold` metres.
    if (last_kept && (node.position - last_kept->position).norm() >= options.threshold) {
      PathNode inserted = node;
      inserted.type = NodeType::kInserted;
      planned.push_back(inserted);
      last_kept = &node;
    }
  }
  return planned;
}

}  // namespace omniguide::nav
