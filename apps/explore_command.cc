// tenax explore: the whole system — the robot explores a world with the active controller, maps
// it with the VLM, stops when the map is complete, and leaves a map to relocalise in.

#include <filesystem>
#include <memory>

#include "closed_loop_args.h"
#include "commands.h"
#include "completeness_args.h"
#include "fault_tolerance_args.h"
#include "tenax/explore/explore_runner.h"
#include "tenax/sim/simulator.h"

namespace tenax::app {

void AddExploreCommand(CLI::App& app, Action* action) {
  struct Args {
    std::string world = "default", segmenter = "cnn", lighting = "day", faults, out, config, mode = "pmc", record;
    std::string local_map_search = "on", ground_prior = "on", floor_scale = "on", ba_ground_lengths = "on";
    double seconds = 600.0;
    uint64_t seed = 0;
    int queries = 100, width = 0, height = 0, max_features = 0, triangulation_neighbours = -1;
    FaultToleranceFlags fault_tolerance;
    bool realtime = false;
    CompletenessFlags completeness;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("explore", "Explore a world autonomously, map it, stop when the map is complete");
  cmd->add_option("--world", a->world, "a shipped world's name or an MJCF file")->capture_default_str();
  cmd->add_option("--seconds", a->seconds,
                  "the most simulated seconds (the run stops earlier when the map is complete)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--lighting", a->lighting, "day or night")
      ->check(CLI::IsMember({"day", "night"}))
      ->capture_default_str();
  cmd->add_option("--faults", a->faults, "a YAML fault schedule (as for simulate)");
  cmd->add_option("--seed", a->seed, "seed of the controller's random rotations and the query set")
      ->capture_default_str();
  cmd->add_flag("--realtime", a->realtime,
                "pace the simulator at wall-clock speed and drop the frames the VLM cannot take (default: lock-step)");
  cmd->add_option("--segmenter", a->segmenter, "oracle, classical, cnn, or onnx:FILE")->capture_default_str();
  cmd->add_option("--mode", a->mode, "VLM execution: serial, pfb or pmc")
      ->check(CLI::IsMember({"serial", "pfb", "pmc"}))
      ->capture_default_str();
  cmd->add_option(
         "--local-map-search", a->local_map_search,
         "VLM: search the local map's untracked points by projection at each keyframe (on) or KLT tracks only (off)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--ground-motion-prior", a->ground_prior,
                  "VLM: the ground robot's motion prior (no tilt, no rise, no sideways slide; docs/VLM.md, step 4)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--ba-ground-lengths", a->ba_ground_lengths,
                  "VLM: with the prior and the floor's scale, the local bundle adjustment ties each keyframe's rise "
                  "and sideways slide to the one before it too, not only its tilt (docs/VLM.md, step 4)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--floor-scale", a->floor_scale,
                  "VLM: the metric scale from the floor's image motion between keyframes (docs/VLM.md, step 9); off: "
                  "from the floor points alone")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--queries", a->queries, "query images rendered after the run to measure relocalisation (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--record", a->record,
                  "also record every camera frame there as a simulator dataset (TUM layout, true masks and poses), "
                  "to replay the run's VLM with tenax slam");
  AddCompletenessFlags(cmd, &a->completeness);
  AddFaultToleranceFlags(cmd, &a->fault_tolerance);
  cmd->add_option("--max-features", a->max_features, "ORB features per frame and keyframe at 640x480 (default 1000)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--triangulation-neighbours", a->triangulation_neighbours,
                  "VLM: covisible keyframes each keyframe also triangulates new points with (default 0: KLT tracks "
                  "only; 5 was measured)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--width", a->width, "camera width (default 640)");
  cmd->add_option("--height", a->height, "camera height (default 480)");
  cmd->add_option(
      "--config", a->config,
      "YAML with sections sim (as for simulate), controller, segmenter and completeness; unknown keys are an error");
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->callback([=] {
    *action = [=]() -> int {
      ExploreOptions o;
      o.world_name = a->world;
      o.max_seconds = a->seconds;
      o.segmenter = a->segmenter;
      o.seed = a->seed;
      o.realtime = a->realtime;
      o.queries = a->queries;
      o.record = a->record;
      o.slam.front_end.mode = *ParseExecutionMode(a->mode);
      o.slam.front_end.search_local_map = a->local_map_search == "on";
      o.slam.front_end.ground_motion.enabled = a->ground_prior == "on";
      o.slam.front_end.floor_scale = a->floor_scale == "on";
      o.slam.front_end.ba_ground_lengths = a->ba_ground_lengths == "on";
      if (a->max_features > 0) o.slam.front_end.features.max_features = a->max_features;
      if (a->triangulation_neighbours >= 0) o.slam.front_end.triangulation_neighbours = a->triangulation_neighbours;
      ApplyFaultToleranceFlags(a->fault_tolerance, &o.slam.front_end, &o.slam.back_end);
      if (auto error =
              ReadClosedLoopConfig(a->config, &o.sim, &o.controller, &o.segmenter_options, &o.slam.completeness)) {
        return Fail(*error);
      }
      ApplyCompletenessFlags(a->completeness, &o.slam.completeness);  // over the config file's
      if (std::string why; !o.slam.completeness.Check(&why)) {
        return Fail((a->config.empty() ? std::string("completeness flags") : a->config) + ": completeness." + why);
      }
      if (auto error = ApplyClosedLoopFlags({a->world, a->lighting, a->faults, a->width, a->height}, &o.sim, &o.faults,
                                            &o.world)) {
        return Fail(*error);
      }
      auto m = RunExplore(o, a->out);
      if (!m) return Fail(m.error().message);
      return 0;
    };
  });
}

}  // namespace tenax::app
