#pragma once
// How well a saved map's keyframes support each of its points: how many observe it, the widest
// angle between their rays to it (the triangulation's parallax: a point seen over 1° has a depth
// uncertain by about a tenth per pixel of error), and its worst reprojection error among them.
// Loop closures and merges move keyframes after their points were triangulated, so a point can
// also disagree with the keyframes that saw it.
//
//   auto support = MeasurePointSupport(map);
//   if (support.at(id).parallax_deg >= 2.0) Use(id);

#include <unordered_map>

#include "tenax/vlm/visual_map.h"

namespace tenax {

struct PointSupport {
  int observations = 0;              // keyframes of the point's submap whose features carry it
  double parallax_deg = 0.0;         // widest angle between two observing keyframes' rays
  double max_reprojection_px = 0.0;  // worst distance between the projected point and its feature
};

// Per point id; points that no keyframe of their submap observes are absent.
std::unordered_map<int, PointSupport> MeasurePointSupport(const VisualMap& map);

}  // namespace tenax
