#pragma once
// `tenax drive`: the active controller alone in the closed loop of the simulator, with no
// localization at all (the paper's "all-time driving"): camera frame -> ground segmenter ->
// goal planner + PID -> (v, omega) -> robot, one control step per frame.

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "tenax/common/result.h"
#include "tenax/control/active_controller.h"
#include "tenax/control/ground_segmenter.h"
#include "tenax/sim/sim_options.h"

namespace tenax {

struct DriveOptions {
  std::filesystem::path world;
  double seconds = 120.0;
  std::string segmenter = "cnn";       // oracle, classical, cnn, onnx:FILE
  SegmenterOptions segmenter_options;
  ActiveControllerOptions controller;
  SimOptions sim;
  std::optional<std::filesystem::path> faults;
  int control_width = 160;             // the mask is reduced to this width for planning
  double coverage_cell_m = 0.1;
  double coverage_range_m = 4.0;
  int overlays = 6;                    // frames in plots/overlays.png
  bool write_plots = true;
  bool progress = true;
};

// Runs the drive into `out` (trajectory.txt of the base, events.jsonl, metrics.json, plots/) and
// returns the metrics: collisions, moving_fraction, distance_m, recoveries, coverage_seen,
// coverage_visited, blocked_fraction, sim_seconds, wall_seconds, realtime_factor, segment_ms, ...
Result<nlohmann::json> RunDrive(const DriveOptions& options, const std::filesystem::path& out);

}  // namespace tenax
