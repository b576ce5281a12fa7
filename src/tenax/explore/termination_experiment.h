#pragma once
// `tenax experiment termination` (paper Fig. 15): does a map judged complete relocalise better
// than one stopped by time alone? Each run explores with the completeness termination (seed i)
// and records how long it took; a second exploration of the same world (another seed, the same
// duration, no completeness stop) is the baseline. Both maps are relocalised with the same query
// set. Writes runs/<i>/{complete,timed}/ (each a full `tenax explore` output), metrics.json (per
// run: seconds, terminated_by, reloc rates of both; their means) and plots/fig15.png.

#include <filesystem>

#include <nlohmann/json.hpp>

#include "tenax/common/result.h"
#include "tenax/explore/explore_runner.h"

namespace tenax {

struct TerminationExperimentOptions {
  ExploreOptions explore;  // world, max_seconds, lighting, ...; seeds are set per run
  int runs = 3;
  uint64_t first_seed = 1;
};

Result<nlohmann::json> RunTerminationExperiment(const TerminationExperimentOptions& options,
                                                const std::filesystem::path& out);

}  // namespace tenax
