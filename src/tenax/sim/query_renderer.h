#pragma once
// `tenax simulate --queries N`: independent images for kidnapped relocalisation — N views from
// uniformly random free poses of a world (position and heading), each with its true pose, as a
// TUM-style dataset (rgb/, rgb.txt, groundtruth.txt, camera.yaml, masks/ and depth/ when asked) plus
// options.yaml and metrics.json. Timestamps are 1, 2, … N seconds (the frames are unrelated).

#include <filesystem>

#include <nlohmann/json.hpp>

#include "tenax/common/result.h"
#include "tenax/sim/sim_options.h"

namespace tenax {

struct QueryOptions {
  std::filesystem::path world;  // resolved MJCF path
  int count = 100;
  uint64_t seed = 0;
  bool write_masks = false;
  bool write_depth = false;   // 16-bit depth/ (5000 per metre), for checking matches against the truth
  double clearance_m = 0.05;  // beyond the robot's radius, to the nearest obstacle
  bool progress = true;
  SimOptions sim;
};

Result<nlohmann::json> RenderQueries(const QueryOptions& options, const std::filesystem::path& out);

}  // namespace tenax
