#pragma once
// What tenax drive and tenax explore read alike: the --config file's sim, controller and
// segmenter sections, then the flags that override them (lighting, camera size, faults) and the
// world. Each returns the error for the user, or nothing.

#include <filesystem>
#include <optional>
#include <string>

#include "tenax/control/active_controller.h"
#include "tenax/control/ground_segmenter.h"
#include "tenax/sim/sim_options.h"
#include "tenax/termination/completeness.h"

namespace tenax::app {

// An empty path reads nothing. With `completeness` (tenax explore) the file may also hold a
// completeness section (docs/TERMINATION.md); without it such a section is an unknown key.
std::optional<std::string> ReadClosedLoopConfig(const std::string& config, SimOptions* sim,
                                                ActiveControllerOptions* controller, SegmenterOptions* segmenter,
                                                CompletenessOptions* completeness = nullptr);

struct ClosedLoopFlags {
  std::string world, lighting, faults;  // faults: empty for none
  int width = 0, height = 0;            // 0: the options' size
};

// The flags over `sim`, the fault file, and the world resolved (a shipped name or a file).
std::optional<std::string> ApplyClosedLoopFlags(const ClosedLoopFlags& flags, SimOptions* sim,
                                                std::optional<std::filesystem::path>* faults,
                                                std::filesystem::path* world);

}  // namespace tenax::app
