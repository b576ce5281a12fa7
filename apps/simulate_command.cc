// tenax simulate: record a dataset from the simulator.

#include <filesystem>
#include <memory>

#include "commands.h"
#include "tenax/common/yaml_fields.h"
#include "tenax/sim/query_renderer.h"
#include "tenax/sim/recorder.h"
#include "tenax/sim/simulator.h"

namespace tenax::app {

namespace {
struct SimulateArgs {
  std::string world = "default";
  double seconds = 60.0;
  std::string drive = "random-walk";
  std::string faults;
  std::string lighting = "day";
  uint64_t seed = 0;
  std::string out;
  std::string config;
  bool no_masks = false;
  bool no_depth = false;
  int width = 0, height = 0;
  double fps = 0;
  int queries = 0;
};
}  // namespace

void AddSimulateCommand(CLI::App& app, Action* action) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand("simulate", "Drive the robot in a MuJoCo world and record a TUM-layout dataset");
  auto* world = cmd->add_option("--world", args->world, "a shipped world's name or an MJCF file")->capture_default_str();
  auto* seconds = cmd->add_option("--seconds", args->seconds, "simulated seconds")->capture_default_str();
  auto* drive = cmd->add_option("--drive", args->drive, "random-walk, or a YAML file of {v, w, seconds} segments")
                    ->capture_default_str();
  cmd->add_option("--faults", args->faults,
                  "a YAML fault schedule (blackout, blur, exposure, drop, kidnap, spin, textureless)");
  auto* lighting = cmd->add_option("--lighting", args->lighting, "day or night")
                       ->check(CLI::IsMember({"day", "night"}))
                       ->capture_default_str();
  auto* seed = cmd->add_option("--seed", args->seed, "seed of every random choice")->capture_default_str();
  cmd->add_option("--out", args->out, "output folder")->required();
  cmd->add_option("--config", args->config,
                  "YAML of simulator options (camera, robot, timestep_s, lighting, collision_debounce_s) and of this "
                  "command's options (world, seconds, drive, seed); unknown keys are an error");
  cmd->add_flag("--no-masks", args->no_masks, "do not render or write ground masks");
  cmd->add_flag("--no-depth", args->no_depth, "do not write depth images");
  cmd->add_option("--width", args->width, "camera width in pixels (default 640)");
  cmd->add_option("--height", args->height, "camera height in pixels (default 480)");
  cmd->add_option("--fps", args->fps, "camera frame rate (default 15)");
  cmd->add_option("--queries", args->queries,
                  "instead of a drive: N images at random free poses with their true poses (relocalisation queries)")
      ->check(CLI::PositiveNumber);
  cmd->callback([=] {
    *action = [=]() -> int {
      RecordOptions o;
      o.seconds = args->seconds;
      o.drive = args->drive;
      o.seed = args->seed;
      std::string world_name = args->world;
      if (!args->config.empty()) {
        // Command-line flags win over the file.
        std::string file_world = world_name, file_drive = o.drive;
        double file_seconds = o.seconds;
        uint64_t file_seed = o.seed;
        const auto error = ReadConfigFile(args->config, [&](YamlFields& f) {
          ReadSimOptions(f, &o.sim);
          f.Get("world", &file_world);
          f.Get("seconds", &file_seconds);
          f.Get("drive", &file_drive);
          f.Get("seed", &file_seed);
        });
        if (error) return Fail(*error);
        if (world->count() == 0) world_name = file_world;
        if (seconds->count() == 0) o.seconds = file_seconds;
        if (drive->count() == 0) o.drive = file_drive;
        if (seed->count() == 0) o.seed = file_seed;
        if (lighting->count() == 0) args->lighting = o.sim.lighting;
      }
      o.sim.lighting = args->lighting;
      if (args->width > 0) o.sim.camera.width = args->width;
      if (args->height > 0) o.sim.camera.height = args->height;
      if (args->fps > 0) o.sim.camera.fps = args->fps;
      if (!args->faults.empty()) o.faults = args->faults;
      o.write_masks = !args->no_masks;
      o.write_depth = !args->no_depth;
      std::string why;
      if (!o.sim.Check(&why)) return Fail("simulator options: " + why);
      auto path = ResolveWorld(world_name);
      if (!path) return Fail(path.error().message);
      o.world = *path;
      if (args->queries > 0) {
        QueryOptions q;
        q.world = o.world;
        q.count = args->queries;
        q.seed = o.seed;
        q.write_masks = false;  // relocalisation needs none
        q.write_depth = !args->no_depth;
        q.sim = o.sim;
        auto metrics = RenderQueries(q, args->out);
        if (!metrics) return Fail(metrics.error().message);
        return 0;
      }
      auto metrics = RecordDataset(o, args->out);
      if (!metrics) return Fail(metrics.error().message);
      return 0;
    };
  });
}

}  // namespace tenax::app
