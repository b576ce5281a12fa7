// The VLM front-end's targets (issue 4): on 2-minute simulator sequences without faults in the
// shipped worlds (a seeded random walk, 640 x 480), ate_rmse_m <= 1 % of the path and
// scale_error <= 3 %; the front-end's frame rate; and every real sequence in ../shared/data
// (tracking kept, ATE reported). Prints one row per sequence; outputs go to --out. With several
// seeds (--seeds 1,2,3) each world is walked once per seed and the medians over its walks are
// printed too: single walks differ by more between seeds than most front-end changes do.
//
//   build/bench/slam_targets_bench [--seconds 120] [--width 640 --height 480] [--seeds 1[,2,...]]
//                                  [--out out/bench_slam] [--real 1] [--table4 1]

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "tenax/explore/slam_runner.h"
#include "tenax/io/frame_source.h"
#include "tenax/sim/sim_frame_source.h"

namespace {

double Number(const nlohmann::json& m, const char* key) {
  return m.contains(key) && m[key].is_number() ? m[key].get<double>() : -1.0;
}

void PrintRow(const std::string& name, const nlohmann::json& m, bool sim) {
  auto num = [&](const char* k) { return Number(m, k); };
  const double ate_pct = num("ate_percent_of_path"), scale_err = num("scale_error");
  std::string verdict;
  if (sim) {
    const bool ok = ate_pct >= 0 && ate_pct <= 1.0 && scale_err >= 0 && scale_err <= 0.03;
    verdict = ok ? "" : "  <- misses a target";
  }
  std::printf("%-22s %6d %6d %5d %7.1f %8.2f %8.3f %7.2f %8.3f %5d %5d/%d%s\n", name.c_str(), m["frames"].get<int>(),
              m["frames_localized"].get<int>(), m["tracking_lost_count"].get<int>(), num("fps"), num("path_length_m"),
              num("ate_rmse_m"), ate_pct, scale_err, m["keyframes"].get<int>(), m["loop_constraints_correct"].get<int>(),
              m["loop_constraints_verified"].get<int>(), verdict.c_str());
  std::fflush(stdout);
}

double Median(std::vector<double> v) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 120;
  int width = 640, height = 480, real = 1, table4 = 1;
  std::vector<uint64_t> seeds = {1};
  std::string out = "out/bench_slam";
  static const char* const kFlags[] = {"--seconds", "--width", "--height", "--seed",
                                       "--seeds",   "--out",   "--real",   "--table4"};
  for (int i = 1; i < argc; i += 2) {
    bool listed = false;
    for (const char* f : kFlags) listed = listed || std::strcmp(argv[i], f) == 0;
    if (!listed || i + 1 >= argc) {
      std::fprintf(stderr,
                   "usage: slam_targets_bench [--seconds 120] [--width 640 --height 480] [--seeds 1[,2,...]] "
                   "[--out out/bench_slam] [--real 1] [--table4 1]\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
    const std::string v = argv[i + 1];
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::stod(v);
    if (!std::strcmp(argv[i], "--width")) width = std::stoi(v);
    if (!std::strcmp(argv[i], "--height")) height = std::stoi(v);
    if (!std::strcmp(argv[i], "--seed") || !std::strcmp(argv[i], "--seeds")) {
      seeds.clear();
      std::stringstream list(v);
      for (std::string item; std::getline(list, item, ',');) seeds.push_back(std::stoull(item));
      if (seeds.empty()) {
        std::fprintf(stderr, "slam_targets_bench: %s needs at least one seed, got '%s'\n", argv[i], v.c_str());
        return 2;
      }
    }
    if (!std::strcmp(argv[i], "--out")) out = v;
    if (!std::strcmp(argv[i], "--real")) real = std::stoi(v);
    if (!std::strcmp(argv[i], "--table4")) table4 = std::stoi(v);
  }
  std::string seed_list;
  for (uint64_t s : seeds) seed_list += (seed_list.empty() ? "" : ",") + std::to_string(s);
  std::printf("slam targets: pmc mode, %.0f s random walks at %dx%d (seeds %s)\n", seconds, width, height,
              seed_list.c_str());
  std::printf("%-22s %6s %6s %5s %7s %8s %8s %7s %8s %5s %s\n", "sequence", "frames", "local", "lost", "fps", "path_m",
              "ate_m", "ate_%", "scale_e", "kfs", "loops ok/verified");
  // One 2-minute walk of a world, rendered (the same frames for the same seed) and tracked.
  auto run_world = [&](const std::string& world, uint64_t seed, tenax::ExecutionMode mode, int threads,
                       const std::string& tag) -> std::optional<nlohmann::json> {
    tenax::SimOptions so;
    so.camera.width = width;
    so.camera.height = height;
    so.camera.render_depth = false;
    auto sim = tenax::Simulator::Create(*tenax::ResolveWorld(world), so);
    if (!sim) {
      std::printf("%-22s error: %s\n", world.c_str(), sim.error().message.c_str());
      return std::nullopt;
    }
    tenax::SimulatorFrameSource source(std::move(*sim), std::make_unique<tenax::RandomWalkDriver>(seed),
                                       tenax::FaultSchedule(), seconds, nullptr);
    tenax::SlamOptions o;
    o.progress = false;
    o.dataset_name = "sim:" + world;
    tenax::ApplyCameraMount(tenax::MountOf(so.camera), true, true, &o.front_end);
    o.front_end.mode = mode;
    o.front_end.mapping_threads = threads;
    auto m = tenax::RunSlam(source, o, std::filesystem::path(out) / (world + tag));
    if (!m) {
      std::printf("%-22s error: %s\n", world.c_str(), m.error().message.c_str());
      return std::nullopt;
    }
    return *m;
  };
  struct Walks {
    std::vector<double> ate_pct, scale_error;
    int walks = 0, meeting_both = 0;
  };
  std::map<std::string, Walks> by_world;
  for (const std::string world : {"default", "corridor", "two_rooms"}) {
    for (uint64_t seed : seeds) {
      const std::string tag = seeds.size() > 1 ? "_s" + std::to_string(seed) : "";
      auto m = run_world(world, seed, tenax::ExecutionMode::kPmc, 0, tag);
      if (!m) continue;
      PrintRow("sim:" + world + (seeds.size() > 1 ? " s" + std::to_string(seed) : ""), *m, true);
      const double ate = Number(*m, "ate_percent_of_path"), scale = Number(*m, "scale_error");
      Walks& w = by_world[world];
      if (ate >= 0) w.ate_pct.push_back(ate);  // walks without the figure (never metric) are left out
      if (scale >= 0) w.scale_error.push_back(scale);
      ++w.walks;
      w.meeting_both += ate >= 0 && ate <= 1.0 && scale >= 0 && scale <= 0.03;
    }
  }
  if (seeds.size() > 1) {
    std::printf("\nmedians over %zu seeds: world, ATE %% of the path, scale error, walks meeting both targets\n",
                seeds.size());
    Walks all;
    for (const auto& [world, w] : by_world) {
      std::printf("%-22s %7.2f %8.3f %5d/%d\n", ("sim:" + world).c_str(), Median(w.ate_pct), Median(w.scale_error),
                  w.meeting_both, w.walks);
      all.ate_pct.insert(all.ate_pct.end(), w.ate_pct.begin(), w.ate_pct.end());
      all.scale_error.insert(all.scale_error.end(), w.scale_error.begin(), w.scale_error.end());
      all.meeting_both += w.meeting_both;
      all.walks += w.walks;
    }
    std::printf("%-22s %7.2f %8.3f %5d/%d\n\n", "all walks", Median(all.ate_pct), Median(all.scale_error),
                all.meeting_both, all.walks);
  }
  if (table4) {
    // Paper Table 4: the same sequence in the three modes (pmc also with 2 threads, which
    // oversubscribes a 2-core machine), frame rate and RMSE.
    std::printf(
        "\nTable 4 (sim:default, %.0f s, seed %llu): mode, fps, ate_rmse_m, mapping ms/frame on the tracking thread\n",
        seconds, static_cast<unsigned long long>(seeds.front()));
    const std::tuple<const char*, tenax::ExecutionMode, int> modes[] = {{"serial", tenax::ExecutionMode::kSerial, 0},
                                                                        {"pfb", tenax::ExecutionMode::kPfb, 0},
                                                                        {"pmc", tenax::ExecutionMode::kPmc, 0},
                                                                        {"pmc x2", tenax::ExecutionMode::kPmc, 2}};
    for (const auto& [name, mode, threads] : modes) {
      auto m = run_world("default", seeds.front(), mode, threads, std::string("_") + name);
      if (!m) continue;
      std::printf("%-10s %8.1f %9.4f %8.2f\n", name, (*m)["fps"].get<double>(), (*m)["ate_rmse_m"].get<double>(),
                  (*m)["mapping_ms_mean"].get<double>());
      std::fflush(stdout);
    }
    std::printf("\n");
  }
  if (real) {
    const std::filesystem::path data = std::filesystem::path(TENAX_SOURCE_DIR) / ".." / "shared" / "data";
    // (kind prefix, folder); the ECD folder names its kind in FORMAT.
    const std::pair<std::string, std::string> sequences[] = {
        {"tum:", "tum_fr3_cabinet58"}, {"euroc:", "euroc_v101_first30"}, {"kitti:", "kitti07_160"}, {"", "ecd_slider_hdr_close"}};
    for (const auto& [kind, dir] : sequences) {
      const std::string spec = kind + dir;
      auto source = tenax::OpenDataset(kind + (data / dir).string(), std::nullopt);
      if (!source) {
        std::printf("%-22s error: %s\n", dir.c_str(), source.error().message.c_str());
        continue;
      }
      tenax::SlamOptions o;
      o.progress = false;
      o.dataset_name = spec;
      o.front_end.mode = tenax::ExecutionMode::kPmc;
      auto m = tenax::RunSlam(**source, o, std::filesystem::path(out) / dir);
      if (!m) {
        std::printf("%-22s error: %s\n", dir.c_str(), m.error().message.c_str());
        continue;
      }
      PrintRow(dir, *m, false);
    }
  }
  return 0;
}
