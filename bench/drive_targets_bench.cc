// The active controller's targets (issue 3): with a segmenter (default cnn), drive for --minutes
// simulated minutes in the default world and in --worlds generated worlds (seeds 500, 501, ...,
// never used for training), by day and by night, and print collisions, moving_fraction and
// coverage_seen per run, with the runs' outputs in --out.
//
//   build/bench/drive_targets_bench [--minutes 10] [--worlds 5] [--segmenter cnn] [--width 320 --height 240]

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "tenax/explore/drive_runner.h"
#include "tenax/sim/simulator.h"
#include "tenax/sim/world_generator.h"

int main(int argc, char** argv) {
  double minutes = 10;
  int worlds = 5, width = 320, height = 240;
  std::string segmenter = "cnn", out = "out/bench_drive", lightings = "day,night";
  const char* usage =
      "usage: drive_targets_bench [--minutes 10] [--worlds 5] [--segmenter cnn] [--width 320 --height 240]\n"
      "                           [--lighting day,night] [--out out/bench_drive]\n";
  static const char* const kFlags[] = {"--minutes", "--worlds", "--segmenter", "--width", "--height", "--out", "--lighting"};
  for (int i = 1; i < argc; i += 2) {
    bool listed = false;
    for (const char* f : kFlags) listed = listed || std::strcmp(argv[i], f) == 0;
    if (!listed || i + 1 >= argc) {
      std::fprintf(stderr, "%s", usage);
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
    if (!std::strcmp(argv[i], "--minutes")) minutes = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--worlds")) worlds = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--segmenter")) segmenter = argv[i + 1];
    else if (!std::strcmp(argv[i], "--width")) width = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--height")) height = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--out")) out = argv[i + 1];
    else if (!std::strcmp(argv[i], "--lighting")) lightings = argv[i + 1];
  }
  std::filesystem::create_directories(out);
  std::vector<std::pair<std::string, std::filesystem::path>> list = {{"default", *tenax::ResolveWorld("default")}};
  for (int i = 0; i < worlds; ++i) {
    const auto p = std::filesystem::path(out) / ("world_" + std::to_string(500 + i) + ".xml");
    std::ofstream(p) << tenax::GenerateWorldXml(500 + i);
    list.emplace_back("gen" + std::to_string(500 + i), p);
  }
  std::printf("drive targets: %s segmenter, %.1f simulated min per run, %dx%d camera\n", segmenter.c_str(), minutes,
              width, height);
  std::printf("%-8s %-6s %10s %8s %8s %10s %10s %10s %8s\n", "world", "light", "collisions", "moving", "transl",
              "cov_seen", "recoveries", "distance", "x_real");
  int failures = 0, runs = 0;
  for (const auto& [name, path] : list) {
    for (const std::string lighting : {"day", "night"}) {
      if (lightings.find(lighting) == std::string::npos) continue;
      tenax::DriveOptions o;
      o.world = path;
      o.seconds = minutes * 60.0;
      o.segmenter = segmenter;
      o.sim.camera.width = width;
      o.sim.camera.height = height;
      o.sim.lighting = lighting;
      o.progress = false;
      auto m = tenax::RunDrive(o, std::filesystem::path(out) / (name + "_" + lighting));
      if (!m) {
        std::printf("%-8s %-6s error: %s\n", name.c_str(), lighting.c_str(), m.error().message.c_str());
        ++failures;
        continue;
      }
      ++runs;
      const bool ok = (*m)["collisions"] == 0 && (*m)["moving_fraction"] >= 0.95 && (*m)["coverage_seen"] >= 0.90;
      failures += !ok;
      std::printf("%-8s %-6s %10d %8.3f %8.3f %10.3f %10d %9.1fm %8.1f %s\n", name.c_str(), lighting.c_str(),
                  (*m)["collisions"].get<int>(), (*m)["moving_fraction"].get<double>(),
                  (*m)["translating_fraction"].get<double>(),
                  (*m)["coverage_seen"].get<double>(), (*m)["recoveries"].get<int>(), (*m)["distance_m"].get<double>(),
                  (*m)["realtime_factor"].get<double>(), ok ? "" : "  <- misses a target");
      std::fflush(stdout);
    }
  }
  std::printf("%d of %d runs meet all three targets (0 collisions, moving >= 0.95, coverage_seen >= 0.90)\n",
              runs - failures, runs);
  return 0;
}
