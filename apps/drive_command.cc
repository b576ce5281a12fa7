// tenax drive: the active controller in the closed loop of the simulator, no localization.

#include <memory>
#include <sstream>

#include "closed_loop_args.h"
#include "commands.h"
#include "tenax/explore/drive_runner.h"
#include "tenax/sim/simulator.h"

namespace tenax::app {

void AddDriveCommand(CLI::App& app, Action* action) {
  struct Args {
    std::string world = "default", segmenter = "cnn", lighting = "day", faults, out, config;
    double seconds = 120;
    uint64_t seed = 0;
    int width = 0, height = 0;
    std::string ground_classes;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("drive", "Drive with the active controller alone (no localization) and measure it");
  cmd->add_option("--world", a->world, "a shipped world's name or an MJCF file")->capture_default_str();
  cmd->add_option("--seconds", a->seconds, "simulated seconds")->capture_default_str();
  cmd->add_option("--segmenter", a->segmenter, "oracle, classical, cnn, or onnx:FILE")->capture_default_str();
  cmd->add_option("--ground-classes", a->ground_classes, "with onnx:FILE, the output classes that are ground (e.g. 3,4)");
  cmd->add_option("--lighting", a->lighting, "day or night")->check(CLI::IsMember({"day", "night"}))->capture_default_str();
  cmd->add_option("--faults", a->faults, "a YAML fault schedule");
  cmd->add_option("--seed", a->seed, "seed of the recovery rotations")->capture_default_str();
  cmd->add_option("--width", a->width, "camera width (default 640)");
  cmd->add_option("--height", a->height, "camera height (default 480)");
  cmd->add_option("--config", a->config,
                  "YAML with sections sim (as for simulate), controller and segmenter; unknown keys are an error");
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->callback([=] {
    *action = [=]() -> int {
      DriveOptions o;
      o.seconds = a->seconds;
      o.segmenter = a->segmenter;
      if (auto error = ReadClosedLoopConfig(a->config, &o.sim, &o.controller, &o.segmenter_options)) {
        return Fail(*error);
      }
      o.controller.seed = a->seed;  // the flag over the file
      if (!a->ground_classes.empty()) {
        if (const auto error = ParseGroundClasses(a->ground_classes, &o.segmenter_options.cnn.ground_classes)) {
          return Fail(*error);
        }
      }
      if (auto error = ApplyClosedLoopFlags({a->world, a->lighting, a->faults, a->width, a->height}, &o.sim, &o.faults,
                                            &o.world)) {
        return Fail(*error);
      }
      auto m = RunDrive(o, a->out);
      if (!m) return Fail(m.error().message);
      return 0;
    };
  });
}

}  // namespace tenax::app
