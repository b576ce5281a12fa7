#include "tenax/explore/map_grading.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <unordered_map>

#include "tenax/common/atomic_file.h"
#include "tenax/explore/relocalization_by_cell.h"
#include "tenax/geometry/alignment.h"
#include "tenax/report/png_file.h"
#include "tenax/termination/completeness_plots.h"

namespace tenax {
namespace {

// Per keyframe (in replay order), the keyframes before it that share at least `min_shared`
// points with it, counted through each point's observers so far.
std::vector<int> CovisibleOlder(const VisualMap& map, const std::vector<size_t>& order, int min_shared) {
  std::unordered_map<int, std::vector<int>> observers;  // point id → replay positions seen so far
  std::vector<int> result(order.size(), 0);
  for (size_t r = 0; r < order.size(); ++r) {
    const VisualMapKeyframe& kf = map.keyframes[order[r]];
    std::vector<int> points;
    for (int p : kf.point_of_feature) {
      if (p >= 0) points.push_back(p);
    }
    std::sort(points.begin(), points.end());
    points.erase(std::unique(points.begin(), points.end()), points.end());
    std::unordered_map<int, int> shared;  // older replay position → points in common
    for (int p : points) {
      auto& seen_by = observers[p];
      for (int older : seen_by) ++shared[older];
      seen_by.push_back(static_cast<int>(r));
    }
    for (const auto& [older, n] : shared) result[r] += n >= min_shared;
  }
  return result;
}

}  // namespace

Result<nlohmann::json> GradeMap(const VisualMap& map, const MapGradingOptions& o, const std::filesystem::path& out) {
  std::string why;
  if (!o.completeness.Check(&why)) return Error{"completeness options: " + why};
  if (o.min_shared_points < 1) return Error{"min_shared_points must be >= 1"};
  if (map.keyframes.empty()) return Error{"the map has no keyframes"};
  std::vector<size_t> order(map.keyframes.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const auto& ka = map.keyframes[a];
    const auto& kb = map.keyframes[b];
    return ka.t != kb.t ? ka.t < kb.t : ka.id < kb.id;
  });
  std::unordered_map<int, size_t> position;  // keyframe id → replay position
  for (size_t r = 0; r < order.size(); ++r) position[map.keyframes[order[r]].id] = r;
  const std::vector<int> covisible = CovisibleOlder(map, order, o.min_shared_points);
  std::vector<int> loops(order.size(), 0);
  for (const VisualMapEdge& e : map.edges) {
    if (!e.loop || e.switched_off) continue;
    const auto i = position.find(e.i), j = position.find(e.j);
    if (i == position.end() || j == position.end()) continue;
    ++loops[std::max(i->second, j->second)];  // built for the newer of the two
  }

  CompletenessEvaluator evaluator(o.completeness);
  std::map<int, CompletenessEvaluator::SubmapKeyframes> by_submap;
  int largest_submap = -1;
  auto evaluate_largest = [&](double t) { evaluator.EvaluateLargest(t, by_submap, &largest_submap); };
  const double t0 = map.keyframes[order.front()].t;
  for (size_t r = 0; r < order.size(); ++r) {
    const VisualMapKeyframe& kf = map.keyframes[order[r]];
    auto& list = by_submap[kf.submap];
    list.ids.push_back(kf.id);
    list.S_M_C.push_back(kf.S_M_K);
    evaluator.AddKeyframe(kf.t, covisible[r] + loops[r]);
    if (evaluator.ShouldEvaluate()) evaluate_largest(kf.t);
  }
  nlohmann::json m = evaluator.Metrics();
  m["completeness_would_stop_at_s"] =
      evaluator.complete() ? nlohmann::json(evaluator.complete_at() - t0) : nlohmann::json(nullptr);
  const double t_end = map.keyframes[order.back()].t;
  evaluate_largest(t_end);  // the whole largest submap, whether or not the replay stopped early
  const DistributionResult& final_grid = evaluator.last_grid();
  m["completeness_final_fine_holds"] = final_grid.satisfied;
  m.update(GridMetrics(final_grid));
  m["keyframes"] = static_cast<int>(map.keyframes.size());
  m["submaps"] = static_cast<int>(by_submap.size());
  m["graded_keyframes"] = static_cast<int>(evaluator.last_keyframes().size());
  m["metric"] = map.metric;
  m["map_seconds"] = t_end - t0;
  std::vector<GridMark> query_marks;
  if (!o.relocalization.empty()) {
    auto queries = ReadRelocalizationOutcomes(o.relocalization / "relocalization.jsonl", o.success_m);
    if (!queries) return queries.error();
    std::vector<Eigen::Vector3d> estimated, truth;
    for (const VisualMapKeyframe& kf : map.keyframes) {
      if (kf.submap != largest_submap || !kf.T_W_C_truth) continue;
      estimated.push_back(kf.S_M_K.translation());
      truth.push_back(kf.T_W_C_truth->translation());
    }
    auto S_W_M = AlignUmeyama(estimated, truth, /*with_scale=*/true);
    if (!S_W_M)
      return Error{"the graded submap cannot be placed in the world by its true poses: " + S_W_M.error().message};
    const FloorFrame floor = EstimateFloorFrame(by_submap.at(largest_submap).S_M_C, o.completeness.min_turn_deg);
    const RelocalizationByCell counts = CountByCell(final_grid, floor, *S_W_M, *queries);
    m["reloc_by_cell"] = RelocalizationByCellJson(counts);
    m["reloc_by_cell"]["relocalization"] = o.relocalization.string();
    query_marks.reserve(counts.placed.size());
    for (const auto& q : counts.placed) {
      // Located within success_m: green; not, near the map: red; not, far from it: grey.
      query_marks.push_back({q.x, q.y,
                             q.success ? cv::Scalar(40, 150, 40)
                             : q.near  ? cv::Scalar(40, 40, 220)
                                       : cv::Scalar(150, 150, 150)});
    }
  }

  std::error_code ec;
  std::filesystem::create_directories(out / "plots", ec);
  if (ec) return Error{"cannot create " + (out / "plots").string() + ": " + ec.message()};
  if (auto s = WriteCompletenessPlots(evaluator, t0, o.name, out / "plots"); !s) return s.error();
  if (!query_marks.empty()) {
    const cv::Mat picture = DrawCompletenessGrid(
        final_grid, evaluator.last_keyframes(),
        o.name + ": relocalisation queries (green: located; red: not, near the map; grey: not, far)", query_marks);
    if (auto s = WritePng(out / "plots" / "queries_on_grid.png", picture); !s) return s.error();
  }
  if (auto s = WriteFileAtomically(out / "metrics.json", m.dump(2) + "\n"); !s) return s.error();
  return m;
}

}  // namespace tenax
