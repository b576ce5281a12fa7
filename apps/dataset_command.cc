// tenax dataset check: read a dataset through its frame source and report what it holds.

#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "tenax/common/atomic_file.h"
#include "tenax/common/event_log.h"
#include "tenax/geometry/trajectory.h"
#include "tenax/io/frame_source.h"

namespace tenax::app {

void AddDatasetCommand(CLI::App& app, Action* action) {
  CLI::App* dataset = app.add_subcommand("dataset", "Inspect datasets");
  dataset->require_subcommand(1);
  auto spec = std::make_shared<std::string>();
  auto camera = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto config = std::make_shared<std::string>();
  CLI::App* check = dataset->add_subcommand("check", "Read every frame of a dataset and report errors and statistics");
  check->add_option("--dataset", *spec, "tum:DIR, euroc:DIR, kitti:DIR, images:DIR, video:FILE, or a DIR with FORMAT")
      ->required();
  check->add_option("--camera", *camera, "calibration file (default: found in the dataset)");
  check->add_option("--out", *out, "output folder (metrics.json, events.jsonl, trajectory.txt of the ground truth)")
      ->required();
  check->add_option("--config", *config,
                    "YAML of reader options (gt_max_gap_s, default_fps, read_masks, read_depth); unknown keys are an error");
  check->callback([=] {
    *action = [=]() -> int {
      std::optional<std::filesystem::path> cam;
      if (!camera->empty()) cam = *camera;
      if (Status s = EnsureDirectory(*out); !s) return Fail(s.error().message);
      EventLog events;
      if (Status s = events.Open(std::filesystem::path(*out) / "events.jsonl"); !s) return Fail(s.error().message);
      DatasetOptions options;
      if (!config->empty()) {
        const auto error = ReadConfigFile(*config, [&](YamlFields& f) { ReadDatasetOptions(f, &options); });
        if (error) return Fail(*error);
      }
      auto source = OpenDataset(*spec, cam, options);
      if (!source) return Fail(source.error().message);
      const auto t0 = std::chrono::steady_clock::now();
      int frames = 0, with_gt = 0;
      double first_t = 0, last_t = 0;
      Trajectory gt;
      while (true) {
        auto next = (*source)->Next();
        if (!next) {
          events.Write(last_t, "input_error", {{"message", next.error().message}});
          return Fail(next.error().message);
        }
        if (!*next) break;
        const Frame& f = **next;
        if (frames == 0) first_t = f.t;
        last_t = f.t;
        ++frames;
        if (f.T_W_C) {
          ++with_gt;
          gt.push_back({f.t, *f.T_W_C});
        }
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      double path = 0;
      for (size_t i = 1; i < gt.size(); ++i) path += (gt[i].T_W_X.translation() - gt[i - 1].T_W_X.translation()).norm();
      nlohmann::json m = {{"command", "dataset check"}, {"dataset", *spec}, {"frames", frames},
                          {"frames_with_ground_truth", with_gt}, {"duration_s", last_t - first_t},
                          {"gt_path_length_m", path}, {"width", (*source)->camera().width},
                          {"height", (*source)->camera().height}, {"read_fps", frames / std::max(wall, 1e-9)}};
      if (Status s = WriteTumTrajectory(std::filesystem::path(*out) / "trajectory.txt", gt); !s) return Fail(s.error().message);
      if (Status s = WriteJsonAtomically(std::filesystem::path(*out) / "metrics.json", m); !s) return Fail(s.error().message);
      std::printf("%s\n%d frames (%d with ground truth), %.2f s, %dx%d, ground-truth path %.2f m\n",
                  (*source)->Describe().c_str(), frames, with_gt, last_t - first_t, (*source)->camera().width,
                  (*source)->camera().height, path);
      return 0;
    };
  });
}

}  // namespace tenax::app
