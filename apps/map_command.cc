// tenax map grade: the termination condition replayed on a saved map.

#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "completeness_args.h"
#include "tenax/explore/map_grading.h"
#include "tenax/vlm/map_file.h"

namespace tenax::app {

void AddMapCommand(CLI::App& app, Action* action) {
  CLI::App* map = app.add_subcommand("map", "Work with a saved map (map.tnx)");
  map->require_subcommand(1);
  struct Args {
    std::string map, out, relocalization;
    CompletenessFlags completeness;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = map->add_subcommand(
      "grade", "Replay the termination condition (coarse density, then fine distribution) on a saved map");
  cmd->add_option("--map", a->map, "a map saved by tenax slam --save-map or tenax explore (map.tnx)")->required();
  AddCompletenessFlags(cmd, &a->completeness);
  cmd->add_option("--relocalization", a->relocalization,
                  "a tenax relocalize output folder of queries in this map: their success counted by the "
                  "completeness of the cell each was taken in")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", a->out, "output folder (metrics.json, plots/)")->required();
  cmd->callback([=] {
    *action = [=]() -> int {
      auto loaded = LoadVisualMap(a->map);
      if (!loaded) return Fail(loaded.error().message);
      MapGradingOptions o;
      ApplyCompletenessFlags(a->completeness, &o.completeness);
      o.name = std::filesystem::path(a->map).filename().string();
      o.relocalization = a->relocalization;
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
      if (j.contains("reloc_by_cell")) {
        for (const char* kind : {"complete", "low", "unscored"}) {
          const auto& c = j["reloc_by_cell"][kind];
          auto shown = [](const nlohmann::json& v) {
            char text[16] = "-";
            if (!v.is_null()) std::snprintf(text, sizeof text, "%.2f", v.get<double>());
            return std::string(text);
          };
          std::printf("queries in %s cells: %d, relocalised %s; near the map %d, relocalised %s\n", kind,
                      c["queries"].get<int>(), shown(c["success_rate"]).c_str(), c["near_queries"].get<int>(),
                      shown(c["success_rate_near"]).c_str());
        }
      }
      return 0;
    };
  });
}

}  // namespace tenax::app
