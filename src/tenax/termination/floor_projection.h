#pragma once
// Keyframe poses of a map (camera → map) onto the floor plane, for the completeness grid.
//
//   FloorFrame floor = EstimateFloorFrame(T_M_C);               // the plane's normal and axes
//   std::vector<PlanarKeyframe> p = ProjectToFloor(ids, T_M_C, floor);
//
// A monocular map's frame is its first camera's, not gravity-aligned, so the floor plane is
// estimated from the keyframes themselves: a ground robot's camera only turns about the floor's
// normal, so the rotation axis between two keyframes of different heading is that normal. The
// axes of every keyframe's rotation relative to the first are averaged, weighted by their angle
// (small turns have noisy axes), with the sign that points up (against the cameras' image-down y
// axes). When no keyframe has turned by more than min_turn_deg, the cameras' mean up direction
// is used instead. The heading of a keyframe is the angle of its optical axis projected onto the
// plane, 0 along the first keyframe's; positions are the camera centres projected onto the plane.

#include <vector>

#include <Eigen/Core>

#include "tenax/geometry/se3.h"
#include "tenax/termination/distribution_evaluation.h"

namespace tenax {

struct FloorFrame {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // up, in the map frame
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();      // heading 0
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();      // heading π/2 (normal × e1)
  bool from_turns = false;                            // false: the cameras' mean up direction was used
};

FloorFrame EstimateFloorFrame(const std::vector<Sim3>& S_M_C, double min_turn_deg = 10.0);

std::vector<PlanarKeyframe> ProjectToFloor(const std::vector<int>& ids, const std::vector<Sim3>& S_M_C,
                                           const FloorFrame& floor);

}  // namespace tenax
