// tenax segment: training data for the ground segmenter, and (with the control module) its
// evaluation.

#include <cstdio>
#include <memory>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "tenax/common/atomic_file.h"
#include "tenax/common/event_log.h"
#include "tenax/common/progress.h"
#include "tenax/sim/free_space.h"
#include "tenax/sim/simulator.h"
#include "tenax/sim/world_generator.h"

namespace tenax::app {

namespace {

struct RenderArgs {
  int worlds = 40;
  int frames_per_world = 60;
  uint64_t seed = 1000;
  int width = 160, height = 120;
  std::string out;
};

// Renders images and true ground masks from random free poses of generated worlds, each world with
// its own random camera pitch, height and field of view and random day/night lighting.
int RenderTrainingData(const RenderArgs& a) {
  namespace fs = std::filesystem;
  const fs::path out(a.out);
  for (const char* sub : {"images", "masks", "worlds"}) {
    if (Status s = EnsureDirectory(out / sub); !s) return Fail(s.error().message);
  }
  std::mt19937_64 rng(a.seed);
  std::uniform_real_distribution<double> pitch(10.0, 26.0), height(0.25, 0.5), fovy(50.0, 70.0), u01(0.0, 1.0);
  std::string listing = "# image mask world_seed lighting pitch_deg height_m fovy_deg\n";
  ProgressLine progress("segment render", 5.0);
  int written = 0, day = 0;
  for (int w = 0; w < a.worlds; ++w) {
    const uint64_t world_seed = a.seed + static_cast<uint64_t>(w);
    const fs::path world_file = out / "worlds" / ("world_" + std::to_string(world_seed) + ".xml");
    if (Status s = WriteFileAtomically(world_file, GenerateWorldXml(world_seed)); !s) return Fail(s.error().message);
    SimOptions o;
    o.camera.width = a.width;
    o.camera.height = a.height;
    o.camera.pitch_deg = pitch(rng);
    o.camera.height_m = height(rng);
    o.camera.fovy_deg = fovy(rng);
    o.camera.render_depth = false;
    o.lighting = u01(rng) < 0.5 ? "day" : "night";
    day += o.lighting == "day";
    auto sim = Simulator::Create(world_file, o);
    if (!sim) return Fail(sim.error().message);
    for (int f = 0; f < a.frames_per_world; ++f) {
      const auto pose = SampleFreePose((*sim)->world(), o.robot.body_radius_m + 0.05, rng);
      if (!pose) return Fail(world_file.string() + ": no free pose found");
      (*sim)->Teleport(pose->x, pose->y, pose->yaw);
      const SimFrame frame = (*sim)->Render();
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", written);
      if (!cv::imwrite((out / "images" / name).string(), frame.bgr) ||
          !cv::imwrite((out / "masks" / name).string(), frame.ground_mask)) {
        return Fail((out / name).string() + ": cannot write");
      }
      char line[200];
      std::snprintf(line, sizeof(line), "images/%s masks/%s %llu %s %.2f %.3f %.1f\n", name, name,
                    static_cast<unsigned long long>(world_seed), o.lighting.c_str(), o.camera.pitch_deg,
                    o.camera.height_m, o.camera.fovy_deg);
      listing += line;
      ++written;
    }
    progress.Update("world " + std::to_string(w + 1) + "/" + std::to_string(a.worlds) + ", " +
                    std::to_string(written) + " frames");
  }
  if (Status s = WriteFileAtomically(out / "index.txt", listing); !s) return Fail(s.error().message);
  nlohmann::json m = {{"command", "segment render"}, {"frames", written}, {"worlds", a.worlds},
                      {"first_world_seed", a.seed}, {"day_worlds", day}, {"width", a.width}, {"height", a.height}};
  if (Status s = WriteJsonAtomically(out / "metrics.json", m); !s) return Fail(s.error().message);
  EventLog events;
  if (Status s = events.Open(out / "events.jsonl"); !s) return Fail(s.error().message);
  events.Write(0.0, "run_end", {{"frames", written}});
  progress.Finish(std::to_string(written) + " frames from " + std::to_string(a.worlds) + " worlds");
  return 0;
}

}  // namespace

void AddSegmentRenderCommand(CLI::App& segment, Action* action) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* render = segment.add_subcommand(
      "render", "Render training images and true ground masks from random free poses of generated worlds");
  render->add_option("--worlds", args->worlds, "generated worlds (seeds SEED, SEED+1, ...)")->capture_default_str();
  render->add_option("--frames-per-world", args->frames_per_world, "frames per world")->capture_default_str();
  render->add_option("--seed", args->seed, "first world seed and the pose sampler's seed")->capture_default_str();
  render->add_option("--width", args->width, "image width")->capture_default_str();
  render->add_option("--height", args->height, "image height")->capture_default_str();
  render->add_option("--out", args->out, "output folder (images/, masks/, index.txt, worlds/)")->required();
  render->callback([=] { *action = [=] { return RenderTrainingData(*args); }; });
}

}  // namespace tenax::app

namespace tenax::app {

void AddSegmentCommand(CLI::App& app, Action* action) {
  CLI::App* segment = app.add_subcommand("segment", "Ground segmentation: training data and evaluation");
  segment->require_subcommand(1);
  AddSegmentRenderCommand(*segment, action);
}

}  // namespace tenax::app
