#pragma once
// `tenax simulate`: drive the robot in a world and record a TUM-layout dataset with the outputs
// every run writes (metrics.json, events.jsonl, trajectory.txt, plots/).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "tenax/common/result.h"
#include "tenax/sim/sim_options.h"

namespace tenax {

struct RecordOptions {
  std::filesystem::path world;                 // resolved MJCF path
  double seconds = 60.0;                       // simulated duration
  std::string drive = "random-walk";           // "random-walk" or a drive YAML file
  std::optional<std::filesystem::path> faults; // a fault schedule YAML
  uint64_t seed = 0;
  bool write_masks = true;
  bool write_depth = true;
  bool progress = true;
  SimOptions sim;
};

// Runs the recording into `out` and returns metrics.json's contents (also written): frames,
// sim_seconds, wall_seconds, render_fps, collisions, frames_dropped, distance_m, faults, ...
Result<nlohmann::json> RecordDataset(const RecordOptions& options, const std::filesystem::path& out);

}  // namespace tenax
