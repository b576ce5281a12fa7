// tenax map grade: the termination condition replayed on a saved map.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "completeness_args.h"
#include "tenax/explore/map_grading.h"
#include "tenax/vlm/map_file.h"

namespace tenax::app {

void AddMapCommand(CLI::App& app, Action* action) {
  CLI::App* map = app.add_subcommand("map", "Work with a saved map (map.tnx)");
  map->require_subcommand(1);
  struct Args {
    std::string map, out;
    CompletenessFlags completeness;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = map->add_subcommand(
      "grade", "Replay the termination condition (coarse density, then fine distribution) on a saved map");
  cmd->add_option("--map", a->map, "a map saved by tenax slam --save-map or tenax explore (map.tnx)")->required();
  AddCompletenessFlags(cmd, &a->completeness);
  cmd->add_option("--out", a->out, "output folder (metrics.json, plots/)")->required();
  cmd->callback([=] {
    *action = [=]() -> int {
      auto loaded = LoadVisualMap(a->map);
      if (!loaded) return Fail(loaded.error().message);
      MapGradingOptions o;
      ApplyCompletenessFlags(a->completeness, &o.completeness);
      o.name = std::filesystem::path(a->map).filename().string();
      auto m = GradeMap(*loaded, o, a->out);
      if (!m) return Fail(m.error().message);
      const auto& j = *m;
      std::printf("%s: %d keyframes in %d submaps; graded %d (the largest submap)\n", a->map.c_str(),
                  j["keyframes"].get<int>(), j["submaps"].get<int>(), j["graded_keyframes"].get<int>());
      std::printf("coarse (density) held: %s; would have stopped: %s\nfinal grid: %s\n",
                  j["completeness_coarse_at_s"].is_null() ? "never" : "yes",
                  j["completeness_would_stop_at_s"].is_null()
                      ? "never"
                      : (std::to_string(j["completeness_would_stop_at_s"].get<double>()) + " s into the map").c_str(),
                  j["completeness_reason"].get<std::string>().c_str());
      return 0;
    };
  });
}

}  // namespace tenax::app
