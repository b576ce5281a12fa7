// The VLM back-end's targets (issue 5), the paper's Table 3 analogue: fault sequences recorded in
// closed worlds (examples/faults_table3.yaml: blackout, fast spins, a textureless approach, a
// kidnap back to the start, lights off), tracked with submaps on and off; akf, mapping
// availability (target >= 0.99 with submaps), the share of runs that end as one merged submap
// (target >= 90 %), ATE after merging (target <= 2 % of the path). Then the robustness experiment:
// 20 % planted false loops, with switchable constraints and without (target: ATE grows <= 10 %).
//
//   build/bench/submap_targets_bench [--worlds default,two_rooms] [--lighting day,night]
//                                    [--runs 1] [--seconds 300] [--out out/bench_submaps]
//                                    [--false-loops 1]
// A recording that exists in --out is reused (delete it to re-record).

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.h"
#include "tenax/explore/slam_runner.h"
#include "tenax/io/frame_source.h"
#include "tenax/sim/recorder.h"
#include "tenax/sim/simulator.h"

using tenax::bench::Num;
using tenax::bench::Split;

int main(int argc, char** argv) {
  std::string worlds = "default,two_rooms", lighting = "day,night", out = "out/bench_submaps";
  int runs = 1, false_loops = 1;
  double seconds = 300;
  static const char* const kFlags[] = {"--worlds", "--lighting", "--runs", "--seconds", "--out", "--false-loops"};
  for (int i = 1; i < argc; i += 2) {
    bool listed = false;
    for (const char* f : kFlags) listed = listed || std::strcmp(argv[i], f) == 0;
    if (!listed || i + 1 >= argc) {
      std::fprintf(stderr,
                   "usage: submap_targets_bench [--worlds default,two_rooms] [--lighting day,night] [--runs 1] "
                   "[--seconds 300] [--out out/bench_submaps] [--false-loops 1]\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
    const std::string v = argv[i + 1];
    if (!std::strcmp(argv[i], "--worlds")) worlds = v;
    if (!std::strcmp(argv[i], "--lighting")) lighting = v;
    if (!std::strcmp(argv[i], "--runs")) runs = std::stoi(v);
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::stod(v);
    if (!std::strcmp(argv[i], "--out")) out = v;
    if (!std::strcmp(argv[i], "--false-loops")) false_loops = std::stoi(v);
  }
  const std::filesystem::path faults = std::filesystem::path(TENAX_SOURCE_DIR) / "examples" / "faults_table3.yaml";
  std::printf("submap targets: %.0f s random walks with %s, pmc mode\n", seconds, faults.filename().c_str());
  std::printf("%-26s %4s %5s %4s %9s %6s %6s %6s %7s %9s %7s %7s %6s\n", "sequence", "sub", "lost", "kfs", "cr/mg/fin",
              "akf", "avail", "avail_u", "loops", "off(bad)", "ate_%", "ate0_%", "fps");
  struct Row {
    bool on;
    nlohmann::json m;
  };
  std::vector<Row> rows;
  std::vector<std::filesystem::path> recordings;
  auto run = [&](const std::filesystem::path& rec, const std::string& name, tenax::SlamOptions o,
                 const std::string& tag) -> std::optional<nlohmann::json> {
    auto source = tenax::OpenDataset("tum:" + rec.string(), std::nullopt);
    if (!source) {
      std::printf("%-26s error: %s\n", name.c_str(), source.error().message.c_str());
      return std::nullopt;
    }
    o.progress = false;
    o.dataset_name = name;
    o.front_end.mode = tenax::ExecutionMode::kPmc;
    if (auto m = tenax::RecordedCameraMount(rec)) tenax::ApplyCameraMount(*m, true, true, &o.front_end);
    auto m = tenax::RunSlam(**source, o, std::filesystem::path(out) / (rec.filename().string() + tag));
    if (!m) {
      std::printf("%-26s error: %s\n", name.c_str(), m.error().message.c_str());
      return std::nullopt;
    }
    return *m;
  };
  for (const std::string& world : Split(worlds)) {
    for (const std::string& light : Split(lighting)) {
      for (int r = 0; r < runs; ++r) {
        const uint64_t seed = 11 + r;
        const std::string name = world + "/" + light + "/s" + std::to_string(seed);
        const std::filesystem::path rec =
            std::filesystem::path(out) / ("rec_" + world + "_" + light + "_" + std::to_string(seed));
        if (!std::filesystem::exists(rec / "metrics.json")) {
          tenax::RecordOptions ro;
          auto w = tenax::ResolveWorld(world);
          if (!w) {
            std::printf("%-26s error: %s\n", name.c_str(), w.error().message.c_str());
            continue;
          }
          ro.world = *w;
          ro.seconds = seconds;
          ro.faults = faults;
          ro.seed = seed;
          ro.write_depth = false;
          ro.progress = false;
          ro.sim.lighting = light;
          if (auto s = tenax::RecordDataset(ro, rec); !s) {
            std::printf("%-26s error: %s\n", name.c_str(), s.error().message.c_str());
            continue;
          }
        }
        recordings.push_back(rec);
        for (const bool on : {true, false}) {
          tenax::SlamOptions o;
          o.submaps = on;
          auto m = run(rec, name, o, on ? "_on" : "_off");
          if (!m) continue;
          const nlohmann::json& x = *m;
          char loops[32], created[32];
          std::snprintf(loops, sizeof(loops), "%d/%d", x["loops_in_graph"].get<int>(), x["loops_received"].get<int>());
          std::snprintf(created, sizeof(created), "%d/%d/%d", x["submaps_created"].get<int>(),
                        x["submaps_merged"].get<int>(), x["submaps_final"].get<int>());
          char off[32];
          std::snprintf(off, sizeof(off), "%d(%d)", x["loops_switched_off"].get<int>(),
                        x["correct_loops_switched_off"].get<int>());
          std::printf("%-26s %4s %5d %4d %9s %6.0f %6.3f %7.3f %7s %9s %7.2f %7.2f %6.1f\n", name.c_str(),
                      on ? "on" : "off", x["tracking_lost_count"].get<int>(), x["keyframes"].get<int>(), created,
                      Num(x, "akf"), Num(x, "mapping_availability"), Num(x, "mapping_availability_usable_frames"),
                      loops, off, Num(x, "ate_percent_of_path"), Num(x, "ate_percent_before_merging"), Num(x, "fps"));
          std::fflush(stdout);
          rows.push_back({on, x});
        }
      }
    }
  }
  int on_runs = 0, one_submap = 0, one_reachable = 0, missed_pairs = 0;
  double avail = 0, avail_off = 0, ate = 0;
  for (const Row& r : rows) {
    if (!r.on) {
      avail_off += Num(r.m, "mapping_availability");
      continue;
    }
    ++on_runs;
    one_submap += r.m["submaps_final"].get<int>() == 1;
    // Could recognition have merged the run into one submap? Its final submaps joined by the
    // pairs the truth says were seen again from nearly one pose (at least 3 keyframes near, as a
    // merge needs 3 agreeing loops): one component or not. Each such pair is a recognition miss.
    std::map<int, int> parent;
    const std::function<int(int)> find = [&](int a) {
      if (!parent.count(a)) parent[a] = a;
      return parent[a] == a ? a : parent[a] = find(parent[a]);
    };
    int components = r.m["submaps_final"].get<int>();
    if (r.m.contains("submap_revisits")) {
      for (const auto& v : r.m["submap_revisits"]) {
        if (v["keyframes_near"].get<int>() < 3) continue;
        ++missed_pairs;
        const int a = find(v["submaps"][0].get<int>()), b = find(v["submaps"][1].get<int>());
        if (a != b) parent[a] = b, --components;
      }
    }
    one_reachable += components == 1;
    avail += Num(r.m, "mapping_availability");
    ate += Num(r.m, "ate_percent_of_path");
  }
  if (on_runs > 0) {
    std::printf(
        "\nsubmaps on: %d runs, one merged submap at the end in %d (%.0f %%; target >= 90 %%), mean availability "
        "%.4f (target >= 0.99; off: %.4f), mean ATE after merging %.2f %% (target <= 2 %%)\n",
        on_runs, one_submap, 100.0 * one_submap / on_runs, avail / on_runs,
        avail_off / std::max<size_t>(1, rows.size() - on_runs), ate / on_runs);
    std::printf(
        "recognition: pairs of final submaps seen again from nearly one pose (truth: >= 3 keyframes within 1 m + "
        "30 deg / 4) and not merged: %d; runs whose final submaps such revisits join into one: %d of %d\n",
        missed_pairs, one_reachable, on_runs);
  }
  if (false_loops && !recordings.empty()) {
    // Robustness: the first recording with 20 % of its loops planted wrong.
    const std::filesystem::path rec = recordings.front();
    std::printf(
        "\nfalse loops (%s): robustness, planted, ate_%%, planted loops switched off, other loops switched off\n",
        rec.filename().c_str());
    double clean_ate = -1;
    for (const auto& [robust, fraction, tag] : {std::tuple{tenax::LoopRobustness::kSwitchable, 0.0, "_clean"},
                                                std::tuple{tenax::LoopRobustness::kSwitchable, 0.2, "_sw20"},
                                                std::tuple{tenax::LoopRobustness::kCauchy, 0.2, "_cauchy20"},
                                                std::tuple{tenax::LoopRobustness::kNone, 0.2, "_none20"}}) {
      tenax::SlamOptions o;
      o.back_end.graph.loops = robust;
      o.false_loop_fraction = fraction;
      auto m = run(rec, rec.filename().string(), o, tag);
      if (!m) continue;
      const double a = Num(*m, "ate_percent_of_path");
      if (fraction == 0.0) clean_ate = a;
      std::printf(
          "%-11s %4.0f %% %7.2f %4d/%-4d %4d   %s\n", tenax::LoopRobustnessName(robust), 100 * fraction, a,
          (*m)["false_loops_switched_off"].get<int>(), (*m)["false_loops_in_graph"].get<int>(),
          (*m)["unplanted_loops_switched_off"].get<int>(),
          clean_ate > 0 && fraction > 0 ? (a <= 1.1 * clean_ate ? "(within 10 % of clean)" : "(grows > 10 %)") : "");
      std::fflush(stdout);
    }
  }
  return 0;
}
