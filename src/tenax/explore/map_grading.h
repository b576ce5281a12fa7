#pragma once
// `tenax map grade`: the termination condition (paper Sec. 5) replayed on a saved map — would the
// exploration that built it have stopped, and when, under these completeness options?
//
//   MapGradingOptions o;  o.completeness.distribution.cell_size = 0.5;
//   Result<nlohmann::json> m = GradeMap(*LoadVisualMap("out/map.tnx"), o, "out/grade");
//
// The keyframes are replayed in time order with their final poses. Each keyframe's edges for the
// density test (Alg. 3) are, as during a run, its covisibility edges to older keyframes (at least
// min_shared_points map points in common) plus the loop edges from it to older keyframes that
// the pose graph kept switched on. Every evaluate_every keyframes the fine test (Eq. 3–4) grades
// the largest submap so far; once the whole map is in, it grades the whole largest submap again.
// The result differs from the run's own verdict in two ways, both on purpose: the poses are the
// final ones (a run grades the graph as it stood), and culled points no longer count as shared.
// Outputs: metrics.json (completeness_* as in tenax explore, plus completeness_would_stop_at_s
// and the final grid's verdict), plots/completeness_grid.png (Fig. 8), density_windows.png
// (Fig. 16), grid_score.png (Fig. 17). With a relocalisation output, also reloc_by_cell: do the
// queries in cells judged complete relocalise more often than those in cells judged low?

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tenax/common/result.h"
#include "tenax/termination/completeness.h"
#include "tenax/vlm/visual_map.h"

namespace tenax {

struct MapGradingOptions {
  CompletenessOptions completeness;
  int min_shared_points = 15;  // covisibility, as the front-end counts it
  std::string name = "map";    // plot titles
  // A `tenax relocalize` output folder of queries in this map (relocalization.jsonl with true
  // positions): its queries' success counted by the completeness of the final grid's cell each
  // stands in (relocalization_by_cell.h; metrics reloc_by_cell). Empty: not done.
  std::filesystem::path relocalization;
  double success_m = 0.5;  // a located query's success: position error below this
};

Result<nlohmann::json> GradeMap(const VisualMap& map, const MapGradingOptions& options,
                                const std::filesystem::path& out);

}  // namespace tenax
