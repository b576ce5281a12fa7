#pragma once
// Does the completeness grid predict relocalisation? Each relocalisation query (an independent
// image with its true pose) is put in the cell of the graded map's grid where it was taken, and
// the queries' success is counted by what the termination condition judged of that cell.
//
//   auto queries = ReadRelocalizationOutcomes("out/explore/relocalization/relocalization.jsonl", 0.5);
//   RelocalizationByCell r = CountByCell(grid, floor, S_W_M, *queries);
//   r.complete.successes / r.complete.queries   // against r.low's
//
// This tests the paper's premise (Sec. 5, Fig. 15: a map judged complete relocalises better) cell
// by cell on one map, where Fig. 15 compares whole explorations. `complete`: a scored cell that
// satisfies Eq. 4's condition and min_cell_score; `low`: a scored cell that does not; `unscored`:
// sparse or empty cells and places outside the grid (or in other submaps).

#include <filesystem>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "tenax/common/result.h"
#include "tenax/geometry/se3.h"
#include "tenax/termination/distribution_evaluation.h"
#include "tenax/termination/floor_projection.h"

namespace tenax {

struct RelocalizationOutcome {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // the query camera's true position
  bool near = false;                              // within the near distance and angle of a keyframe
  bool success = false;                           // located within the success distance
};

// The queries of a `tenax relocalize` output (relocalization.jsonl) that have a true position
// (`truth_W`); success is `error_m` < success_m. An unreadable file or line is an error naming it.
Result<std::vector<RelocalizationOutcome>> ReadRelocalizationOutcomes(const std::filesystem::path& jsonl,
                                                                      double success_m);

struct QueryCount {
  int queries = 0, successes = 0, near = 0, near_successes = 0;
};

struct RelocalizationByCell {
  QueryCount complete, low, unscored;
  struct Placed {
    double x = 0.0, y = 0.0;  // on the graded map's floor plane
    bool near = false, success = false;
  };
  std::vector<Placed> placed;  // every query, in the order given
};

// Each query's true position taken into the graded map's frame (S_W_M: that map → world, e.g. an
// Umeyama alignment of its keyframes to their true poses), onto its floor plane, into the grid.
RelocalizationByCell CountByCell(const DistributionResult& grid, const FloorFrame& floor, const Sim3& S_W_M,
                                 const std::vector<RelocalizationOutcome>& queries);

// metrics.json's form: {complete|low|unscored: {queries, success_rate, near_queries, success_rate_near}}.
nlohmann::json RelocalizationByCellJson(const RelocalizationByCell& counts);

}  // namespace tenax
