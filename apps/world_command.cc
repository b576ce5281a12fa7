// tenax world: generate random worlds, list the shipped ones.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "tenax/common/atomic_file.h"
#include "tenax/sim/simulator.h"
#include "tenax/sim/world_generator.h"

namespace tenax::app {

void AddWorldCommand(CLI::App& app, Action* action) {
  CLI::App* world = app.add_subcommand("world", "Generate or list simulator worlds");
  world->require_subcommand(1);
  auto seed = std::make_shared<uint64_t>(0);
  auto out = std::make_shared<std::string>();
  auto config = std::make_shared<std::string>();
  CLI::App* gen = world->add_subcommand("generate", "Write a random room world (MJCF) for the given seed");
  gen->add_option("--seed", *seed, "seed; the same seed gives the same world")->capture_default_str();
  gen->add_option("--out", *out, "the MJCF file to write")->required();
  gen->add_option("--config", *config,
                  "YAML of generator options (min_size_m, max_size_m, min_obstacles, max_obstacles, "
                  "partition_probability, door_width_m, builtin_texture_share); unknown keys are an error");
  gen->callback([=] {
    *action = [=]() -> int {
      WorldGeneratorOptions options;
      if (!config->empty()) {
        const auto error = ReadConfigFile(*config, [&](YamlFields& f) { ReadWorldGeneratorOptions(f, &options); });
        if (error) return Fail(*error);
      }
      const std::string xml = GenerateWorldXml(*seed, options);
      const std::filesystem::path path(*out);
      if (path.has_parent_path()) {
        if (Status s = EnsureDirectory(path.parent_path()); !s) return Fail(s.error().message);
      }
      if (Status s = WriteFileAtomically(path, xml); !s) return Fail(s.error().message);
      // Load it once so that a generated world is known to be valid.
      SimOptions probe;
      probe.camera.width = 64;
      probe.camera.height = 48;
      auto sim = Simulator::Create(path, probe);
      if (!sim) return Fail("generated world does not load: " + sim.error().message);
      std::printf("%s: %zu obstacles, floor %.1f x %.1f m\n", out->c_str(), (*sim)->world().obstacles.size(),
                  (*sim)->world().floor_max_x - (*sim)->world().floor_min_x,
                  (*sim)->world().floor_max_y - (*sim)->world().floor_min_y);
      return 0;
    };
  });
  CLI::App* list = world->add_subcommand("list", "List the shipped worlds");
  list->callback([=] {
    *action = []() -> int {
      for (const auto& w : ShippedWorlds()) std::printf("%s\n", w.c_str());
      return 0;
    };
  });
}

}  // namespace tenax::app
