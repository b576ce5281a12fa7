#include "tenax/explore/termination_experiment.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>

#include "tenax/common/atomic_file.h"
#include "tenax/common/event_log.h"
#include "tenax/common/progress.h"
#include "tenax/report/plot.h"
#include "tenax/report/png_file.h"

namespace tenax {

Result<nlohmann::json> RunTerminationExperiment(const TerminationExperimentOptions& o,
                                                const std::filesystem::path& out) {
  if (o.runs < 1) return Error{"--runs must be at least 1"};
  if (auto s = EnsureDirectory(out / "plots"); !s) return s.error();
  nlohmann::json rows = nlohmann::json::array();
  ProgressLine progress("experiment", 0.0);
  double sum_complete = 0.0, sum_timed = 0.0;
  for (int i = 0; i < o.runs; ++i) {
    const uint64_t seed = o.first_seed + static_cast<uint64_t>(i);
    ExploreOptions a = o.explore;
    a.seed = seed;
    a.query_seed = 5000 + seed;
    a.stop_on_completeness = true;
    a.random_start = true;
    const auto dir = out / "runs" / std::to_string(i);
    if (o.explore.progress)
      progress.Update(cv::format("run %d/%d: exploring until complete (seed %llu)", i + 1, o.runs,
                                 static_cast<unsigned long long>(seed)));
    auto ma = RunExplore(a, dir / "complete");
    if (!ma) return ma.error();
    ExploreOptions b = a;
    b.seed = seed + 1000;                                // another exploration of the same world ...
    b.max_seconds = (*ma)["sim_seconds"].get<double>();  // ... stopped by time alone, as long
    b.stop_on_completeness = false;
    if (o.explore.progress)
      progress.Update(cv::format("run %d/%d: exploring %.0f s by time", i + 1, o.runs, b.max_seconds));
    auto mb = RunExplore(b, dir / "timed");
    if (!mb) return mb.error();
    auto rate = [](const nlohmann::json& m) {
      return m.contains("reloc_success_rate") && m["reloc_success_rate"].is_number()
                 ? m["reloc_success_rate"].get<double>()
                 : 0.0;
    };
    sum_complete += rate(*ma);
    sum_timed += rate(*mb);
    rows.push_back({{"run", i},
                    {"seed", seed},
                    {"seconds", (*ma)["sim_seconds"]},
                    {"terminated_by", (*ma)["terminated_by"]},
                    {"reloc_success_rate_complete", rate(*ma)},
                    {"reloc_success_rate_timed", rate(*mb)},
                    {"reloc_success_rate_near_complete", (*ma)["reloc_success_rate_near"]},
                    {"reloc_success_rate_near_timed", (*mb)["reloc_success_rate_near"]},
                    {"n_grid_complete", (*ma)["completeness_n_grid"]},
                    {"n_grid_timed", (*mb)["completeness_n_grid"]}});
  }
  // Fig. 15: the relocalisation rate of both, runs in order of their duration.
  std::vector<size_t> order(rows.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t x, size_t y) { return rows[x]["seconds"].get<double>() < rows[y]["seconds"].get<double>(); });
  Series complete{"completeness", {}, {}, {200, 90, 20}};
  Series timed{"time alone", {}, {}, {40, 40, 220}};
  std::string durations;
  for (size_t k = 0; k < order.size(); ++k) {
    const size_t i = order[k];
    complete.x.push_back(k + 1.0), complete.y.push_back(rows[i]["reloc_success_rate_complete"].get<double>());
    timed.x.push_back(k + 1.0), timed.y.push_back(rows[i]["reloc_success_rate_timed"].get<double>());
    durations += cv::format("%s%.0f", k ? ", " : "", rows[i]["seconds"].get<double>());
  }
  const cv::Mat fig = PlotSeries({complete, timed}, "relocalisation rate by how the exploration stopped (Fig. 15)",
                                 "run, by duration (" + durations + " s)", "success rate", 0.0, 1.0);
  if (auto s = WritePng(out / "plots" / "fig15.png", fig); !s) return s.error();
  nlohmann::json m = {{"command", "experiment termination"},
                      {"world", o.explore.world.string()},
                      {"runs", o.runs},
                      {"per_run", rows},
                      {"reloc_success_rate_complete_mean", sum_complete / o.runs},
                      {"reloc_success_rate_timed_mean", sum_timed / o.runs}};
  if (auto s = WriteJsonAtomically(out / "metrics.json", m); !s) return s.error();
  if (o.explore.progress) {
    progress.Finish(cv::format("done: relocalisation %.2f with completeness, %.2f by time", sum_complete / o.runs,
                               sum_timed / o.runs));
  }
  return m;
}

}  // namespace tenax
