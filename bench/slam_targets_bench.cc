// The VLM front-end's targets (issue 4): on 2-minute simulator sequences without faults in the
// shipped worlds (a seeded random walk, 640 x 480), ate_rmse_m <= 1 % of the path and
// scale_error <= 3 %; the front-end's frame rate; and every real sequence in ../shared/data
// (tracking kept, ATE reported). Prints one row per sequence; outputs go to --out.
//
//   build/bench/slam_targets_bench [--seconds 120] [--width 640 --height 480] [--seed 1]
//                                  [--out out/bench_slam] [--real 1] [--table4 1]

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "tenax/explore/slam_runner.h"
#include "tenax/io/frame_source.h"
#include "tenax/sim/sim_frame_source.h"

namespace {

void PrintRow(const std::string& name, const nlohmann::json& m, bool sim) {
  auto num = [&](const char* k) { return m.contains(k) && m[k].is_number() ? m[k].get<double>() : -1.0; };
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

}  // namespace

int main(int argc, char** argv) {
  double seconds = 120;
  int width = 640, height = 480, real = 1, table4 = 1;
  uint64_t seed = 1;
  std::string out = "out/bench_slam";
  static const char* const kFlags[] = {"--seconds", "--width", "--height", "--seed", "--out", "--real", "--table4"};
  for (int i = 1; i < argc; i += 2) {
    bool listed = false;
    for (const char* f : kFlags) listed = listed || std::strcmp(argv[i], f) == 0;
    if (!listed || i + 1 >= argc) {
      std::fprintf(stderr,
                   "usage: slam_targets_bench [--seconds 120] [--width 640 --height 480] [--seed 1] "
                   "[--out out/bench_slam] [--real 1] [--table4 1]\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
    const std::string v = argv[i + 1];
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::stod(v);
    if (!std::strcmp(argv[i], "--width")) width = std::stoi(v);
    if (!std::strcmp(argv[i], "--height")) height = std::stoi(v);
    if (!std::strcmp(argv[i], "--seed")) seed = std::stoull(v);
    if (!std::strcmp(argv[i], "--out")) out = v;
    if (!std::strcmp(argv[i], "--real")) real = std::stoi(v);
    if (!std::strcmp(argv[i], "--table4")) table4 = std::stoi(v);
  }
  std::printf("slam targets: pmc mode, %.0f s random walks at %dx%d (seed %llu)\n", seconds, width, height,
              static_cast<unsigned long long>(seed));
  std::printf("%-22s %6s %6s %5s %7s %8s %8s %7s %8s %5s %s\n", "sequence", "frames", "local", "lost", "fps", "path_m",
              "ate_m", "ate_%", "scale_e", "kfs", "loops ok/verified");
  // One 2-minute walk of a world, rendered (the same frames for the same seed) and tracked.
  auto run_world = [&](const std::string& world, tenax::ExecutionMode mode, int threads,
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
    o.front_end.camera_height_m = so.camera.height_m;
    o.front_end.mode = mode;
    o.front_end.mapping_threads = threads;
    auto m = tenax::RunSlam(source, o, std::filesystem::path(out) / (world + tag));
    if (!m) {
      std::printf("%-22s error: %s\n", world.c_str(), m.error().message.c_str());
      return std::nullopt;
    }
    return *m;
  };
  for (const std::string world : {"default", "corridor", "two_rooms"}) {
    if (auto m = run_world(world, tenax::ExecutionMode::kPmc, 0, "")) PrintRow("sim:" + world, *m, true);
  }
  if (table4) {
    // Paper Table 4: the same sequence in the three modes (pmc also with 2 threads, which
    // oversubscribes a 2-core machine), frame rate and RMSE.
    std::printf("\nTable 4 (sim:default, %.0f s): mode, fps, ate_rmse_m, mapping ms/frame on the tracking thread\n", seconds);
    const std::tuple<const char*, tenax::ExecutionMode, int> modes[] = {{"serial", tenax::ExecutionMode::kSerial, 0},
                                                                        {"pfb", tenax::ExecutionMode::kPfb, 0},
                                                                        {"pmc", tenax::ExecutionMode::kPmc, 0},
                                                                        {"pmc x2", tenax::ExecutionMode::kPmc, 2}};
    for (const auto& [name, mode, threads] : modes) {
      auto m = run_world("default", mode, threads, std::string("_") + name);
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
