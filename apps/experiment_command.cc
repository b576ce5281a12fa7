// tenax experiment termination: the paper's Fig. 15 — relocalisation in maps whose exploration
// the completeness test stopped, against maps explored as long and stopped by time.

#include <memory>

#include "commands.h"
#include "tenax/explore/termination_experiment.h"
#include "tenax/sim/simulator.h"

namespace tenax::app {

void AddExperimentCommand(CLI::App& app, Action* action) {
  struct Args {
    std::string world = "default", lighting = "day", out, segmenter = "cnn";
    double seconds = 600.0;
    int runs = 3, queries = 100, width = 0, height = 0;
    uint64_t seed = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* experiment = app.add_subcommand("experiment", "The paper's experiments");
  experiment->require_subcommand(1);
  CLI::App* cmd = experiment->add_subcommand(
      "termination", "Fig. 15: relocalisation after exploring until complete vs. for as long, stopped by time");
  cmd->add_option("--world", a->world, "a shipped world's name or an MJCF file")->capture_default_str();
  cmd->add_option("--runs", a->runs, "explorations of each kind")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--seconds", a->seconds, "the most simulated seconds of an exploration")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--lighting", a->lighting, "day or night")
      ->check(CLI::IsMember({"day", "night"}))
      ->capture_default_str();
  cmd->add_option("--segmenter", a->segmenter, "oracle, classical, cnn, or onnx:FILE")->capture_default_str();
  cmd->add_option("--queries", a->queries, "query images per run")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--seed", a->seed, "the first run's seed")->capture_default_str();
  cmd->add_option("--width", a->width, "camera width (default 640)");
  cmd->add_option("--height", a->height, "camera height (default 480)");
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->callback([=] {
    *action = [=]() -> int {
      TerminationExperimentOptions o;
      o.runs = a->runs;
      o.first_seed = a->seed;
      o.explore.world_name = a->world;
      o.explore.max_seconds = a->seconds;
      o.explore.segmenter = a->segmenter;
      o.explore.queries = a->queries;
      o.explore.progress = true;
      o.explore.sim.lighting = a->lighting;
      if (a->width > 0) o.explore.sim.camera.width = a->width;
      if (a->height > 0) o.explore.sim.camera.height = a->height;
      auto world = ResolveWorld(a->world);
      if (!world) return Fail(world.error().message);
      o.explore.world = *world;
      auto m = RunTerminationExperiment(o, a->out);
      if (!m) return Fail(m.error().message);
      return 0;
    };
  });
}

}  // namespace tenax::app
