// The termination condition's and the relocaliser's figures (issue 6): a random walk recorded in
// each world, mapped with `tenax slam --save-map` (the completeness evaluation following the
// graph), then N query images rendered at uniformly random free poses (`tenax simulate
// --queries`) and relocalised in the saved map (`tenax relocalize`). Prints, per world: the
// walk's ATE, when the coarse test held and whether / when the fine one did, n_grid, and the
// relocalisation rates over all queries and over the queries within 1 m and 30° of a keyframe
// (target: success_rate_near >= 0.95), with the time per query.
//
//   build/bench/relocalization_bench [--worlds default,two_rooms] [--seconds 300] [--queries 100]
//                                    [--seed 7] [--out out/bench_reloc]
// A recording, map or query set that exists in --out is reused (delete it to redo).

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.h"
#include "tenax/explore/relocalization_runner.h"
#include "tenax/explore/slam_runner.h"
#include "tenax/io/frame_source.h"
#include "tenax/sim/query_renderer.h"
#include "tenax/sim/recorder.h"
#include "tenax/sim/simulator.h"

using tenax::bench::Num;
using tenax::bench::Split;

int main(int argc, char** argv) {
  std::string worlds = "default,two_rooms", out = "out/bench_reloc";
  double seconds = 300;
  int queries = 100;
  uint64_t seed = 7;
  static const char* const kFlags[] = {"--worlds", "--seconds", "--queries", "--seed", "--out"};
  for (int i = 1; i < argc; i += 2) {
    bool listed = false;
    for (const char* f : kFlags) listed = listed || std::strcmp(argv[i], f) == 0;
    if (!listed || i + 1 >= argc) {
      std::fprintf(stderr,
                   "usage: relocalization_bench [--worlds default,two_rooms] [--seconds 300] [--queries 100] "
                   "[--seed 7] [--out out/bench_reloc]\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
    const std::string v = argv[i + 1];
    if (!std::strcmp(argv[i], "--worlds")) worlds = v;
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::stod(v);
    if (!std::strcmp(argv[i], "--queries")) queries = std::stoi(v);
    if (!std::strcmp(argv[i], "--seed")) seed = std::stoull(v);
    if (!std::strcmp(argv[i], "--out")) out = v;
  }
  std::printf("relocalisation: %.0f s random walks (seed %llu), %d random queries (seed %llu), pmc mapping\n", seconds,
              static_cast<unsigned long long>(seed), queries, static_cast<unsigned long long>(seed + 1));
  std::printf("%-10s %5s %6s %8s %8s %6s %6s %6s %7s %6s %7s %7s %7s\n", "world", "kfs", "ate_%", "coarse_s", "fine_s",
              "n_grid", "loc", "succ", "strict", "near", "succ_n", "strictn", "ms");
  int failures = 0;
  for (const std::string& world : Split(worlds)) {
    const std::filesystem::path dir = std::filesystem::path(out) / world;
    auto world_path = tenax::ResolveWorld(world);
    if (!world_path) {
      std::printf("%-10s error: %s\n", world.c_str(), world_path.error().message.c_str());
      ++failures;
      continue;
    }
    const auto rec = dir / "walk";
    if (!std::filesystem::exists(rec / "rgb.txt")) {
      tenax::RecordOptions r;
      r.world = *world_path;
      r.seconds = seconds;
      r.seed = seed;
      r.write_depth = false;
      r.progress = false;
      if (auto m = tenax::RecordDataset(r, rec); !m) {
        std::printf("%-10s error: %s\n", world.c_str(), m.error().message.c_str());
        ++failures;
        continue;
      }
    }
    const auto map = dir / "map.tnx";
    nlohmann::json slam;
    auto source = tenax::OpenDataset("tum:" + rec.string(), std::nullopt);
    if (!source) return std::printf("error: %s\n", source.error().message.c_str()), 1;
    tenax::SlamOptions so;
    so.front_end.mode = tenax::ExecutionMode::kPmc;
    so.progress = false;
    so.dataset_name = world;
    so.save_map = map.string();
    if (auto m = tenax::RecordedCameraMount(rec)) tenax::ApplyCameraMount(*m, true, true, &so.front_end);
    auto sm = tenax::RunSlam(**source, so, dir / "slam");
    if (!sm) {
      std::printf("%-10s error: %s\n", world.c_str(), sm.error().message.c_str());
      ++failures;
      continue;
    }
    slam = *sm;
    const auto qdir = dir / "queries";
    if (!std::filesystem::exists(qdir / "rgb.txt")) {
      tenax::QueryOptions q;
      q.world = *world_path;
      q.count = queries;
      q.seed = seed + 1;
      q.progress = false;
      if (auto m = tenax::RenderQueries(q, qdir); !m) {
        std::printf("%-10s error: %s\n", world.c_str(), m.error().message.c_str());
        ++failures;
        continue;
      }
    }
    auto qs = tenax::OpenDataset("tum:" + qdir.string(), std::nullopt);
    if (!qs) return std::printf("error: %s\n", qs.error().message.c_str()), 1;
    tenax::RelocalizationRunOptions ro;
    ro.map = map;
    ro.progress = false;
    ro.dataset_name = world + " queries";
    auto rm = tenax::RunRelocalization(**qs, ro, dir / "relocalize");
    if (!rm) {
      std::printf("%-10s error: %s\n", world.c_str(), rm.error().message.c_str());
      ++failures;
      continue;
    }
    const nlohmann::json& m = *rm;
    std::printf("%-10s %5.0f %6.2f %8.1f %8.1f %6.2f %6.0f %6.2f %7.2f %6.0f %7.2f %7.2f %7.1f\n", world.c_str(),
                Num(slam, "map_keyframes"), Num(slam, "ate_percent_of_path"), Num(slam, "completeness_coarse_at_s"),
                Num(slam, "completeness_complete_at_s"), Num(slam, "completeness_n_grid"), Num(m, "localized"),
                Num(m, "success_rate"), Num(m, "strict_success_rate"), Num(m, "near_queries"), Num(m, "success_rate_near"),
                Num(m, "strict_success_rate_near"), Num(m, "ms_mean"));
  }
  std::printf("(-1: not reached / not measured; fine_s: when the completeness test held, if ever)\n");
  return failures > 0 ? 1 : 0;
}
