#pragma once
// Top-down pictures of a world: floor extent, obstacles, and a path with marked events.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tenax/sim/simulator.h"

namespace tenax {

struct PlanMarker {
  double x = 0, y = 0;
  enum class Kind { kCollision, kFault, kKidnap, kRecovery } kind = Kind::kCollision;
};

// Square cells (world x, y centres) filled in one colour under the path: coverage layers.
struct PlanCells {
  double size = 0.1;
  std::vector<Eigen::Vector2d> centres;
  cv::Scalar colour{200, 235, 200};
  std::string label;  // when set, in a legend line below the plan (labels joined by "; ")
};

// A BGR image of the floor plan at `px_per_m`, with `path_xy` (world x, y) drawn in blue, its
// start in green, and markers (collisions red crosses, faults brown diamonds, kidnaps magenta stars,
// recoveries cyan rings); labelled layers get a legend line of their own.
cv::Mat DrawFloorPlan(const WorldInfo& world, const std::vector<Eigen::Vector2d>& path_xy,
                      const std::vector<PlanMarker>& markers, double px_per_m = 80.0,
                      const std::vector<PlanCells>& layers = {});

}  // namespace tenax
