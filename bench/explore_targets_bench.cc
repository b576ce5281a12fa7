// `tenax explore`'s targets (issue 7): per world and lighting, one lock-step exploration of at
// most --seconds; prints how it ended and when, coverage_seen, collisions, mapping availability,
// the relocalisation rate of the map left behind, and wall against simulated seconds. With
// --faults (e.g. examples/faults_table3.yaml) every exploration meets that fault schedule, and the
// submaps it made, merged and ended with say whether the closed loop joined its map again (issue
// 5's target in a closed world: one merged submap at the end in >= 90 % of runs).
// Targets: terminated by completeness within 600 s, coverage_seen >= 0.90, 0 collisions,
// mapping_availability >= 0.99, reloc_success_rate >= 0.95, wall_seconds <= sim_seconds.
//
//   build/bench/explore_targets_bench [--worlds default,gen:4] [--lighting day,night]
//                                     [--seconds 600] [--seed 1] [--queries 100] [--faults F.yaml]
//                                     [--out out/bench_explore]
// gen:N is a world generated with seed N (tenax world generate).

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.h"
#include "tenax/common/atomic_file.h"
#include "tenax/explore/explore_runner.h"
#include "tenax/sim/simulator.h"
#include "tenax/sim/world_generator.h"

using tenax::bench::Num;
using tenax::bench::Split;

int main(int argc, char** argv) {
  std::string worlds = "default,gen:4", lighting = "day,night", out = "out/bench_explore", faults;
  double seconds = 600;
  int queries = 100;
  uint64_t seed = 1;
  static const char* const kFlags[] = {"--worlds",  "--lighting", "--seconds", "--seed",
                                       "--queries", "--faults",   "--out"};
  for (int i = 1; i < argc; i += 2) {
    bool listed = false;
    for (const char* f : kFlags) listed = listed || std::strcmp(argv[i], f) == 0;
    if (!listed || i + 1 >= argc) {
      std::fprintf(stderr,
                   "usage: explore_targets_bench [--worlds default,gen:4] [--lighting day,night] [--seconds 600] "
                   "[--seed 1] [--queries 100] [--faults F.yaml] [--out out/bench_explore]\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
    const std::string v = argv[i + 1];
    if (!std::strcmp(argv[i], "--worlds")) worlds = v;
    if (!std::strcmp(argv[i], "--lighting")) lighting = v;
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::stod(v);
    if (!std::strcmp(argv[i], "--seed")) seed = std::stoull(v);
    if (!std::strcmp(argv[i], "--queries")) queries = std::stoi(v);
    if (!std::strcmp(argv[i], "--faults")) faults = v;
    if (!std::strcmp(argv[i], "--out")) out = v;
  }
  if (!faults.empty() && !std::filesystem::is_regular_file(faults)) {
    std::fprintf(stderr, "explore_targets_bench: --faults %s: no such file\n", faults.c_str());
    return 2;
  }
  std::printf("explore targets: lock-step, at most %.0f s, seed %llu, %d queries, faults %s\n", seconds,
              static_cast<unsigned long long>(seed), queries, faults.empty() ? "none" : faults.c_str());
  std::printf("%-14s %-6s %-12s %7s %7s %5s %6s %6s %6s %7s %7s %7s %5s %9s\n", "world", "light", "ended_by", "sim_s",
              "wall_s", "coll", "cover", "avail", "ate_%", "n_grid", "reloc", "reloc_n", "lost", "submaps");
  int runs = 0, one_submap = 0;
  int failures = 0;
  for (const std::string& world : Split(worlds)) {
    std::filesystem::path world_path;
    if (world.rfind("gen:", 0) == 0) {
      const auto file = std::filesystem::path(out) / (world.substr(0, 3) + world.substr(4) + ".xml");
      if (auto s = tenax::EnsureDirectory(file.parent_path()); !s)
        return std::printf("error: %s\n", s.error().message.c_str()), 1;
      if (auto s = tenax::WriteFileAtomically(file, tenax::GenerateWorldXml(std::stoull(world.substr(4)))); !s) {
        return std::printf("error: %s\n", s.error().message.c_str()), 1;
      }
      world_path = file;
    } else {
      auto p = tenax::ResolveWorld(world);
      if (!p) return std::printf("error: %s\n", p.error().message.c_str()), 1;
      world_path = *p;
    }
    for (const std::string& light : Split(lighting)) {
      tenax::ExploreOptions o;
      o.world = world_path;
      o.world_name = world;
      o.max_seconds = seconds;
      o.seed = seed;
      o.queries = queries;
      o.progress = false;
      o.sim.lighting = light;
      if (!faults.empty()) o.faults = faults;
      const auto dir = std::filesystem::path(out) / (world + "_" + light);
      auto m = tenax::RunExplore(o, dir);
      if (!m) {
        std::printf("%-14s %-6s error: %s\n", world.c_str(), light.c_str(), m.error().message.c_str());
        ++failures;
        continue;
      }
      // Submaps made / merged / final.
      const std::string submaps = std::to_string(static_cast<int>(Num(*m, "submaps_created"))) + "/" +
                                  std::to_string(static_cast<int>(Num(*m, "submaps_merged"))) + "/" +
                                  std::to_string(static_cast<int>(Num(*m, "submaps_final")));
      std::printf("%-14s %-6s %-12s %7.1f %7.1f %5.0f %6.3f %6.3f %6.2f %7.2f %7.2f %7.2f %5.0f %9s\n", world.c_str(),
                  light.c_str(), (*m)["terminated_by"].get<std::string>().c_str(), Num(*m, "sim_seconds"),
                  Num(*m, "wall_seconds"), Num(*m, "collisions"), Num(*m, "coverage_seen"),
                  Num(*m, "mapping_availability"), Num(*m, "ate_percent_of_path"), Num(*m, "completeness_n_grid"),
                  Num(*m, "reloc_success_rate"), Num(*m, "reloc_success_rate_near"), Num(*m, "tracking_lost_count"),
                  submaps.c_str());
      std::fflush(stdout);
      ++runs;
      one_submap += Num(*m, "submaps_final") == 1;
    }
  }
  if (!faults.empty())
    std::printf("one submap at the end: %d of %d runs (issue 5's target with faults: >= 90 %%)\n", one_submap, runs);
  return failures > 0 ? 1 : 0;
}
