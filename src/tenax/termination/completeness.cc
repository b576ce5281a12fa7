#include "tenax/termination/completeness.h"

#include <algorithm>

#include "tenax/common/result.h"

namespace tenax {

bool CompletenessOptions::Check(std::string* why) const {
  if (!density.Check(why) || !distribution.Check(why)) return false;
  if (min_keyframes < 1) return *why = "min_keyframes must be >= 1", false;
  if (evaluate_every < 1) return *why = "evaluate_every must be >= 1", false;
  if (!(min_turn_deg > 0.0)) return *why = "min_turn_deg must be > 0", false;
  if (!(min_stable_s >= 0.0)) return *why = "min_stable_s must be >= 0", false;
  if (!(min_graded_share >= 0.0 && min_graded_share <= 1.0)) return *why = "min_graded_share must be in [0, 1]", false;
  return true;
}

void ReadCompletenessOptions(YamlFields& f, CompletenessOptions* o) {
  f.Get("min_keyframes", &o->min_keyframes);
  f.Get("evaluate_every", &o->evaluate_every);
  f.Get("min_turn_deg", &o->min_turn_deg);
  f.Get("min_stable_s", &o->min_stable_s);
  f.Get("min_graded_share", &o->min_graded_share);
  YamlFields& density = f.Child("density");
  density.Get("edges_per_window", &o->density.edges_per_window);
  density.Get("dense_keyframes", &o->density.dense_keyframes);
  density.Get("dense_windows", &o->density.dense_windows);
  YamlFields& d = f.Child("distribution");
  DistributionOptions& dist = o->distribution;
  d.Get("cell_size", &dist.cell_size);
  d.Get("cell_margin", &dist.cell_margin);
  d.Get("interval_deg", &dist.interval_deg);
  std::string statistic = HeadingStatisticName(dist.statistic), samples = HeadingSamplesName(dist.samples),
              rule = Eq4RuleName(dist.rule);
  d.Get("statistic", &statistic);
  d.Get("samples", &samples);
  d.Get("rule", &rule);
  if (auto parsed = ParseHeadingStatistic(statistic)) {
    dist.statistic = *parsed;
  } else {
    d.Fail("statistic", "must be 'linear' or 'circular', got '" + statistic + "'");
  }
  if (auto parsed = ParseHeadingSamples(samples)) {
    dist.samples = *parsed;
  } else {
    d.Fail("samples", "must be 'directions' or 'keyframes', got '" + samples + "'");
  }
  if (auto parsed = ParseEq4Rule(rule)) {
    dist.rule = *parsed;
  } else {
    d.Fail("rule", "must be 'lower_side' or 'two_sided', got '" + rule + "'");
  }
  d.Get("min_cell_keyframes", &dist.min_cell_keyframes);
  d.Get("min_cells", &dist.min_cells);
  d.Get("max_score", &dist.max_score);
  d.Get("band_sigmas", &dist.band_sigmas);
  d.Get("min_n_grid", &dist.min_n_grid);
  d.Get("min_cell_score", &dist.min_cell_score);
}

CompletenessEvaluator::CompletenessEvaluator(CompletenessOptions options) : o_(options), density_(options.density) {
  std::string why;
  TENAX_CHECK(o_.Check(&why), why.c_str());
}

void CompletenessEvaluator::AddKeyframe(double t, int new_edges) {
  density_.AddKeyframe(t, new_edges);
  ++keyframes_;
  ++since_evaluation_;
}

bool CompletenessEvaluator::ShouldEvaluate() const { return !complete_ && since_evaluation_ >= o_.evaluate_every; }

const DistributionResult& CompletenessEvaluator::Evaluate(double t, const std::vector<int>& ids,
                                                          const std::vector<Sim3>& S_M_C, int map_keyframes) {
  since_evaluation_ = 0;
  const FloorFrame floor = EstimateFloorFrame(S_M_C, o_.min_turn_deg);
  last_keyframes_ = ProjectToFloor(ids, S_M_C, floor);
  last_ = EvaluateDistribution(last_keyframes_, o_.distribution);
  CompletenessSample s;
  s.t = t;
  s.keyframes = static_cast<int>(ids.size());
  s.coarse = density_.satisfied();
  s.n_grid = last_.n_grid;
  s.sigma_grid = last_.sigma_grid;
  s.cells_scored = last_.cells_scored;
  s.cells_out_of_band = last_.cells_out_of_band;
  s.fine = last_.satisfied;
  const int cells = static_cast<int>(last_.cells.size()) - last_.cells_empty;
  if (cells > most_cells_) most_cells_ = cells, grew_at_ = t;
  s.stable_s = t - grew_at_;
  if (map_keyframes > 0) s.graded_share = std::min(1.0, static_cast<double>(ids.size()) / map_keyframes);
  samples_.push_back(s);
  if (!complete_ && s.coarse && s.fine && s.keyframes >= o_.min_keyframes && s.stable_s >= o_.min_stable_s &&
      s.graded_share >= o_.min_graded_share) {
    complete_ = true;
    complete_at_ = t;
  }
  return last_;
}

const DistributionResult& CompletenessEvaluator::EvaluateLargest(double t,
                                                                 const std::map<int, SubmapKeyframes>& submaps,
                                                                 int* graded) {
  static const SubmapKeyframes kNone;
  const SubmapKeyframes* largest = &kNone;
  int largest_id = -1, keyframes = 0;
  for (const auto& [id, submap] : submaps) {
    keyframes += static_cast<int>(submap.ids.size());
    if (largest_id < 0 || submap.ids.size() > largest->ids.size()) largest = &submap, largest_id = id;
  }
  if (graded) *graded = largest_id;
  return Evaluate(t, largest->ids, largest->S_M_C, keyframes);
}

nlohmann::json CompletenessEvaluator::Metrics() const {
  nlohmann::json m;
  m["completeness_complete"] = complete_;
  m["completeness_complete_at_s"] = complete_ ? nlohmann::json(complete_at_) : nlohmann::json(nullptr);
  m["completeness_coarse_at_s"] =
      density_.satisfied() ? nlohmann::json(density_.satisfied_at()) : nlohmann::json(nullptr);
  m["completeness_density_windows"] = static_cast<int>(density_.windows().size());
  m["completeness_evaluations"] = static_cast<int>(samples_.size());
  m.update(GridMetrics(last_));
  m["completeness_rule"] = Eq4RuleName(o_.distribution.rule);
  m["completeness_heading_statistic"] = HeadingStatisticName(o_.distribution.statistic);
  m["completeness_heading_samples"] = HeadingSamplesName(o_.distribution.samples);
  m["completeness_cell_size"] = o_.distribution.cell_size;
  m["completeness_cell_margin"] = o_.distribution.cell_margin;
  m["completeness_interval_deg"] = o_.distribution.interval_deg;
  m["completeness_N_edge"] = o_.density.edges_per_window;
  m["completeness_N_keyframe"] = o_.density.dense_keyframes;
  m["completeness_D_dense"] = o_.density.dense_windows;
  m["completeness_min_stable_s"] = o_.min_stable_s;
  m["completeness_stable_s"] = samples_.empty() ? 0.0 : samples_.back().stable_s;
  m["completeness_min_graded_share"] = o_.min_graded_share;
  m["completeness_graded_share"] = samples_.empty() ? 1.0 : samples_.back().graded_share;
  return m;
}

nlohmann::json GridMetrics(const DistributionResult& grid) {
  return {{"completeness_n_grid", grid.n_grid},
          {"completeness_sigma_grid", grid.sigma_grid},
          {"completeness_cells_scored", grid.cells_scored},
          {"completeness_cells_sparse", grid.cells_sparse},
          {"completeness_cells_empty", grid.cells_empty},
          {"completeness_cells_out_of_band", grid.cells_out_of_band},
          {"completeness_reason", grid.reason}};
}

bool IncompletePlace::Incomplete(double t, const CompletenessEvaluator& completeness) {
  if (completeness.samples().size() != evaluations_) {  // a new grid: look at its newest keyframe
    evaluations_ = completeness.samples().size();
    const std::vector<PlanarKeyframe>& keyframes = completeness.last_keyframes();
    if (keyframes.empty()) return incomplete_ = false;
    const PlanarKeyframe& newest =
        *std::max_element(keyframes.begin(), keyframes.end(),
                          [](const PlanarKeyframe& a, const PlanarKeyframe& b) { return a.id < b.id; });
    if (newest.id != newest_) newest_ = newest.id, newest_at_ = t;
    const GridCell* cell = CellAt(completeness.last_grid(), newest.x, newest.y);
    incomplete_ = cell && (!cell->scored || !cell->in_band);
  }
  return incomplete_ && t - newest_at_ <= fresh_s_;
}

}  // namespace tenax
