#pragma once
// The termination condition (paper Sec. 5, Fig. 7): coarse density test (Alg. 3), then the fine
// distribution test (Eq. 3–4), fed by the pose graph as it grows.
//
//   CompletenessEvaluator c(CompletenessOptions{});
//   c.AddKeyframe(t, edges_built_for_it);                    // every new keyframe of the graph
//   if (c.ShouldEvaluate()) c.Evaluate(t, ids, S_M_C);       // the map's keyframes now
//   if (c.complete()) stop();
//
// The fine test is evaluated every `evaluate_every` keyframes from the start (so that n_grid can
// be followed before and after the coarse test holds, as in Fig. 17), but it can only end the
// exploration once the coarse test holds, the map has `min_keyframes` keyframes, its grid has
// not grown for `min_stable_s`, and it holds `min_graded_share` of all the keyframes. The keyframes
// given to Evaluate are one map's (one frame); EvaluateLargest grades the largest of several.

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tenax/common/yaml_fields.h"
#include "tenax/geometry/se3.h"
#include "tenax/termination/density_evaluation.h"
#include "tenax/termination/distribution_evaluation.h"
#include "tenax/termination/floor_projection.h"

namespace tenax {

struct CompletenessOptions {
  DensityOptions density;
  DistributionOptions distribution;
  int min_keyframes = 30;    // "the number of vertexes is large enough" for the fine test
  int evaluate_every = 5;    // keyframes between two fine evaluations
  double min_turn_deg = 10;  // floor normal from turns larger than this (floor_projection.h)
  // Beyond the paper: the explored space must have stopped growing — no cell of the grid gained
  // its first keyframe for this long (simulated seconds) — before the map counts as complete.
  // Eq. 4 grades the space explored so far, so a small map seen from all sides passes it while
  // the robot has most of the room still ahead (docs/TERMINATION.md). 0: off (the paper).
  double min_stable_s = 60.0;
  // Beyond the paper: the graded map (EvaluateLargest grades the largest of several submaps) must hold
  // at least this share of all the map's keyframes. A map in pieces is not one map seen from all
  // sides; while the robot maps another submap, the largest does not grow and its grid passes the
  // stability guard by standing still (a gen7 exploration stopped at 333 s on 11 cells of its
  // largest of 3 submaps; docs/TERMINATION.md). 0: off.
  double min_graded_share = 0.9;
  bool Check(std::string* why) const;
};

// Reads a `completeness:` YAML section: min_keyframes, evaluate_every, min_turn_deg, min_stable_s,
// min_graded_share,
// density: {edges_per_window, dense_keyframes, dense_windows}, distribution: {cell_size,
// cell_margin, interval_deg, statistic (linear|circular), samples (directions|keyframes), min_cell_keyframes,
// min_cells, max_score, rule (lower_side|two_sided), band_sigmas, min_n_grid, min_cell_score}.
// Unknown keys and bad words are errors at fields.Finish(); ranges are the caller's Check().
void ReadCompletenessOptions(YamlFields& fields, CompletenessOptions* options);

// One fine evaluation, for Fig. 17 and the log.
struct CompletenessSample {
  double t = 0.0;
  int keyframes = 0;
  bool coarse = false;  // the density test held
  double n_grid = 0.0, sigma_grid = 0.0;
  int cells_scored = 0, cells_out_of_band = 0;
  bool fine = false;  // the distribution test held
  double stable_s = 0.0;  // since a grid cell last gained its first keyframe
  double graded_share = 1.0;  // the graded map's keyframes over all the map's
};

class CompletenessEvaluator {
 public:
  explicit CompletenessEvaluator(CompletenessOptions options = {});

  // A new keyframe in the graph with the edges (sequential + loop constraints) built for it.
  void AddKeyframe(double t, int new_edges);
  // True every evaluate_every keyframes (and never once complete).
  bool ShouldEvaluate() const;
  // The fine test on a map's keyframes (ids and camera → map poses, same order); records a
  // sample and decides completeness. `map_keyframes`: all the map's keyframes, in every submap
  // (-1: the graded ones are all). Returns the grid.
  const DistributionResult& Evaluate(double t, const std::vector<int>& ids, const std::vector<Sim3>& S_M_C,
                                     int map_keyframes = -1);
  // The same on a map of several submaps: grades the largest (ties: the lowest id), counting every
  // submap's keyframes for min_graded_share; *graded, when given, is the graded submap's id (-1:
  // no submap).
  struct SubmapKeyframes {
    std::vector<int> ids;
    std::vector<Sim3> S_M_C;  // same order
  };
  const DistributionResult& EvaluateLargest(double t, const std::map<int, SubmapKeyframes>& submaps,
                                            int* graded = nullptr);

  bool complete() const { return complete_; }
  double complete_at() const { return complete_at_; }
  const DensityEvaluation& density() const { return density_; }
  const std::vector<CompletenessSample>& samples() const { return samples_; }
  const DistributionResult& last_grid() const { return last_; }
  const std::vector<PlanarKeyframe>& last_keyframes() const { return last_keyframes_; }
  const CompletenessOptions& options() const { return o_; }
  // metrics.json keys: completeness_* (coarse and fine times, n_grid, cells, options).
  nlohmann::json Metrics() const;

 private:
  CompletenessOptions o_;
  DensityEvaluation density_;
  int keyframes_ = 0, since_evaluation_ = 0;
  bool complete_ = false;
  double complete_at_ = -1.0;
  int most_cells_ = 0;    // the most cells holding keyframes in any grid so far
  double grew_at_ = 0.0;  // when that number last grew
  std::vector<CompletenessSample> samples_;
  DistributionResult last_;
  std::vector<PlanarKeyframe> last_keyframes_;
};

// A grid's metrics.json keys: completeness_n_grid, _sigma_grid, _cells_scored, _cells_sparse,
// _cells_empty, _cells_out_of_band, _reason.
nlohmann::json GridMetrics(const DistributionResult& grid);

// Beyond the paper: whether the place being mapped now is incomplete — the explorer's reason for
// a look-around loop there (control/active_controller.h). True when the cell of the graded map's
// newest keyframe is sparse or scored outside Eq. 4's band (below min_cell_score, or the band's
// lower edge), and that map is the one growing: its newest keyframe arrived within fresh_s of t.
// After a tracking loss the robot maps a new submap, and the graded one says nothing about where
// it is now.
class IncompletePlace {
 public:
  explicit IncompletePlace(double fresh_s = 5.0) : fresh_s_(fresh_s) {}
  bool Incomplete(double t, const CompletenessEvaluator& completeness);

 private:
  double fresh_s_;
  size_t evaluations_ = 0;  // the evaluator's samples when last looked at
  int newest_ = -1;
  double newest_at_ = -1e300;
  bool incomplete_ = false;  // the newest keyframe's cell, at that evaluation
};

}  // namespace tenax
