#include "closed_loop_args.h"

#include "commands.h"
#include "tenax/sim/simulator.h"

namespace tenax::app {

std::optional<std::string> ReadClosedLoopConfig(const std::string& config, SimOptions* sim,
                                                ActiveControllerOptions* controller, SegmenterOptions* segmenter,
                                                CompletenessOptions* completeness) {
  if (config.empty()) return std::nullopt;
  return ReadConfigFile(config, [&](YamlFields& f) {
    ReadSimOptions(f.Child("sim"), sim);
    ReadActiveControllerOptions(f.Child("controller"), controller);
    ReadSegmenterOptions(f.Child("segmenter"), segmenter);
    if (completeness) ReadCompletenessOptions(f.Child("completeness"), completeness);
  });
}

std::optional<std::string> ApplyClosedLoopFlags(const ClosedLoopFlags& flags, SimOptions* sim,
                                                std::optional<std::filesystem::path>* faults,
                                                std::filesystem::path* world) {
  sim->lighting = flags.lighting;
  if (flags.width > 0) sim->camera.width = flags.width;
  if (flags.height > 0) sim->camera.height = flags.height;
  if (!flags.faults.empty()) *faults = flags.faults;
  auto resolved = ResolveWorld(flags.world);
  if (!resolved) return resolved.error().message;
  *world = *resolved;
  return std::nullopt;
}

}  // namespace tenax::app
