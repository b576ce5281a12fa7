#pragma once
// Global bundle adjustment of a finished map, one submap at a time: every keyframe pose and every
// point against all their observations (Ceres, Huber loss). The pose graph moves keyframes at loop
// closures and merges and the local BA refines only the newest keyframes, so by the end of a long
// run points and keyframes disagree by pixels; relocalisation and any later use match against
// that structure. Each submap's first two keyframes stay fixed (the gauge: frame and scale).
// Measured (docs/BENCHMARKS.md, session 13): on a 600-s exploration map the median reprojection
// error falls from 1.9 to 0.9 px, but relocalisation gains nothing and the keyframes' ATE does
// not fall, so no run uses it; map_point_accuracy_bench --refine does.
//
//   MapRefinementStats s = RefineVisualMap(&map, {.ba = {.max_iterations = 15, .threads = 2}});

#include "tenax/vlm/bundle_adjustment.h"
#include "tenax/vlm/visual_map.h"

namespace tenax {

struct MapRefinementOptions {
  BaOptions ba;
  int min_observations = 2;  // points seen by fewer keyframes of their submap are left as they are
  // An observation farther than this from its point's projection (or behind the camera) is a
  // wrong association, left out of the adjustment.
  double max_initial_error_px = 30.0;
};

struct MapRefinementStats {
  int submaps = 0, keyframes = 0, points = 0, observations = 0;
  int outliers = 0;  // observations left out (max_initial_error_px)
  // Over the adjusted observations: the median reprojection error and the share within 3 px.
  double initial_median_px = 0.0, final_median_px = 0.0;
  double initial_within_3px = 0.0, final_within_3px = 0.0;
  double seconds = 0.0;
};

MapRefinementStats RefineVisualMap(VisualMap* map, const MapRefinementOptions& options);

}  // namespace tenax
