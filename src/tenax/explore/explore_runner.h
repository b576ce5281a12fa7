#pragma once
// `tenax explore`: the whole system in the simulator's closed loop (paper Fig. 1). Every camera
// frame goes to the active controller (ground segmentation → goal planner + PID → (v, ω), which
// never waits for the VLM and never uses a pose) and to the VLM (front-end, submap back-end); the
// pose graph feeds the termination condition; the run stops when the map is complete, or at
// max_seconds. The VLM's tracking health goes back to the controller (it arcs instead of spinning
// on the spot while tracking is weak). After the run a query set is rendered at random free poses
// and relocalised in the saved map (reloc_success_rate).
//
// Lock-step by default (the simulator waits for both; deterministic per seed); `realtime` paces
// the simulator at wall-clock speed and drops the frames the VLM cannot take.
//
// Outputs in `out`: map.tnx, trajectory.txt (the VLM's, TUM), trajectory_true.txt (the base's
// ground truth), events.jsonl (every fault and recovery of paper Table 1), metrics.json (the
// controller's, the VLM's and the termination's metrics together, plus terminated_by,
// sim_seconds, wall_seconds, reloc_*), plots/*.png, queries/ and relocalization/ (the query set
// and its relocalisation), report.html (one self-contained page with the pictures).

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "tenax/common/result.h"
#include "tenax/control/active_controller.h"
#include "tenax/control/ground_segmenter.h"
#include "tenax/explore/slam_runner.h"
#include "tenax/sim/sim_options.h"

namespace tenax {

struct ExploreOptions {
  std::filesystem::path world;
  std::string world_name = "default";
  double max_seconds = 600.0;  // simulated; the run stops here if the map is not complete before
  std::optional<std::filesystem::path> faults;
  uint64_t seed = 0;  // the controller's random rotations and the query set
  bool realtime = false;
  std::string segmenter = "cnn";  // oracle, classical, cnn, onnx:FILE
  SegmenterOptions segmenter_options;
  ActiveControllerOptions controller;
  SimOptions sim;
  // The VLM (mode pmc and the ground motion prior on by default; the prior's mount is the
  // simulated robot's camera, sim.camera) and the termination condition.
  SlamOptions slam;
  int queries = 100;                   // rendered after the run for reloc_success_rate; 0: none
  std::optional<uint64_t> query_seed;  // of the query set (default: seed + 1000)
  bool stop_on_completeness = true;    // false: run to max_seconds (the Fig. 15 baseline)
  // Start at a random free pose drawn from `seed` instead of the world's spawn pose (independent
  // explorations of one world: the simulator is deterministic, and a seed alone changes only the
  // controller's rare random rotations).
  bool random_start = false;
  int control_width = 160;             // the mask is reduced to this width for planning
  double coverage_cell_m = 0.1, coverage_range_m = 4.0;
  bool progress = true;
  // Non-empty: every camera frame (as the VLM gets it: faults included) is also recorded there as a
  // simulator dataset (TUM layout with the true masks and poses, and options.yaml), so that
  // `tenax slam --dataset tum:DIR --ground-masks S` replays the run's VLM.
  std::filesystem::path record;
  ExploreOptions();
};

Result<nlohmann::json> RunExplore(const ExploreOptions& options, const std::filesystem::path& out);

}  // namespace tenax
