// tenax segment: training data for the ground segmenter, and (with the control module) its
// evaluation.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <memory>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "tenax/common/atomic_file.h"
#include "tenax/common/event_log.h"
#include "tenax/common/progress.h"
#include "tenax/control/ground_segmenter.h"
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
  double builtin_textures = 0.0;  // WorldGeneratorOptions::builtin_texture_share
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
  WorldGeneratorOptions look;
  look.builtin_texture_share = a.builtin_textures;
  for (int w = 0; w < a.worlds; ++w) {
    const uint64_t world_seed = a.seed + static_cast<uint64_t>(w);
    const fs::path world_file = out / "worlds" / ("world_" + std::to_string(world_seed) + ".xml");
    if (Status s = WriteFileAtomically(world_file, GenerateWorldXml(world_seed, look)); !s)
      return Fail(s.error().message);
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
  nlohmann::json m = {{"command", "segment render"},
                      {"frames", written},
                      {"worlds", a.worlds},
                      {"first_world_seed", a.seed},
                      {"day_worlds", day},
                      {"builtin_textures", a.builtin_textures},
                      {"width", a.width},
                      {"height", a.height}};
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
  render
      ->add_option("--builtin-textures", args->builtin_textures,
                   "chance that a surface is a MuJoCo builtin texture or a plain colour instead of a procedural one")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  render->add_option("--out", args->out, "output folder (images/, masks/, index.txt, worlds/)")->required();
  render->callback([=] { *action = [=] { return RenderTrainingData(*args); }; });
}

}  // namespace tenax::app

namespace tenax::app {

namespace {

struct EvalArgs {
  std::string segmenter = "cnn", world, lighting = "day", images, masks, ignore, out, ground_classes;
  int frames = 100;
  uint64_t seed = 0;
  int width = 160, height = 120;
};

struct Confusion {
  double tp = 0, fp = 0, fn = 0, tn = 0;
  void Add(const cv::Mat& pred, const cv::Mat& truth, const cv::Mat& ignore) {
    for (int y = 0; y < pred.rows; ++y) {
      const uint8_t* p = pred.ptr<uint8_t>(y);
      const uint8_t* t = truth.ptr<uint8_t>(y);
      const uint8_t* ig = ignore.empty() ? nullptr : ignore.ptr<uint8_t>(y);
      for (int x = 0; x < pred.cols; ++x) {
        if (ig && ig[x]) continue;
        const bool a = p[x] > 127, b = t[x] > 127;
        tp += a && b;
        fp += a && !b;
        fn += !a && b;
        tn += !a && !b;
      }
    }
  }
  double Iou() const { return tp + fp + fn > 0 ? tp / (tp + fp + fn) : 1.0; }
  double Precision() const { return tp + fp > 0 ? tp / (tp + fp) : 1.0; }
  double Recall() const { return tp + fn > 0 ? tp / (tp + fn) : 1.0; }
};

int Evaluate(const EvalArgs& a) {
  namespace fs = std::filesystem;
  const fs::path out(a.out);
  if (Status s = EnsureDirectory(out / "plots"); !s) return Fail(s.error().message);
  SegmenterOptions so;
  if (!a.ground_classes.empty()) {
    if (const auto error = ParseGroundClasses(a.ground_classes, &so.cnn.ground_classes)) return Fail(*error);
  }
  auto segmenter = MakeGroundSegmenter(a.segmenter, so);
  if (!segmenter) return Fail(segmenter.error().message);
  Confusion total;
  std::vector<double> per_frame;
  double seconds = 0;
  std::vector<cv::Mat> examples;
  auto account = [&](const cv::Mat& bgr, const cv::Mat& truth, const cv::Mat& ignore) -> std::optional<std::string> {
    const auto t0 = std::chrono::steady_clock::now();
    auto mask = (*segmenter)->Segment({bgr, truth});
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!mask) return mask.error().message;
    Confusion c;
    c.Add(*mask, truth, ignore);
    total.Add(*mask, truth, ignore);
    per_frame.push_back(c.Iou());
    if (examples.size() < 6) {
      cv::Mat vis = bgr.clone(), green(bgr.size(), CV_8UC3, cv::Scalar(40, 200, 40)), red(bgr.size(), CV_8UC3, cv::Scalar(40, 40, 220));
      cv::Mat blend;
      cv::addWeighted(bgr, 0.5, green, 0.5, 0, blend);
      blend.copyTo(vis, *mask & truth);
      cv::addWeighted(bgr, 0.5, red, 0.5, 0, blend);
      blend.copyTo(vis, *mask ^ truth);
      cv::resize(vis, vis, cv::Size(240, 240 * vis.rows / vis.cols));
      examples.push_back(vis);
    }
    return std::nullopt;
  };
  nlohmann::json m = {{"command", "segment eval"}, {"segmenter", a.segmenter}};
  if (!a.images.empty()) {
    if (a.masks.empty()) return Fail("--images needs --masks");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(a.images)) {
      if (e.is_regular_file()) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
      if (bgr.empty()) continue;  // not an image
      fs::path mask_file = fs::path(a.masks) / file.filename();
      if (!fs::exists(mask_file)) mask_file.replace_extension(".png");
      const cv::Mat truth = cv::imread(mask_file.string(), cv::IMREAD_GRAYSCALE);
      if (truth.empty()) return Fail(mask_file.string() + ": no readable mask for " + file.string());
      if (truth.size() != bgr.size()) return Fail(mask_file.string() + ": mask size differs from " + file.string());
      cv::Mat ignore;
      if (!a.ignore.empty()) {
        fs::path ig = fs::path(a.ignore) / mask_file.filename();
        if (fs::exists(ig)) ignore = cv::imread(ig.string(), cv::IMREAD_GRAYSCALE);
      }
      if (auto err = account(bgr, truth, ignore)) return Fail(file.string() + ": " + *err);
    }
    if (per_frame.empty()) return Fail(a.images + ": no images");
    m["images"] = a.images;
  } else {
    if (a.world.empty()) return Fail("give --world W (rendered frames) or --images DIR --masks DIR (photographs)");
    auto world = ResolveWorld(a.world);
    if (!world) return Fail(world.error().message);
    SimOptions o;
    o.camera.width = a.width;
    o.camera.height = a.height;
    o.camera.render_depth = false;
    o.lighting = a.lighting;
    auto sim = Simulator::Create(*world, o);
    if (!sim) return Fail(sim.error().message);
    std::mt19937_64 rng(a.seed);
    for (int i = 0; i < a.frames; ++i) {
      const auto pose = SampleFreePose((*sim)->world(), o.robot.body_radius_m + 0.05, rng);
      if (!pose) return Fail(world->string() + ": no free pose found");
      (*sim)->Teleport(pose->x, pose->y, pose->yaw);
      const SimFrame f = (*sim)->Render();
      if (auto err = account(f.bgr, f.ground_mask, cv::Mat())) return Fail(*err);
    }
    m["world"] = world->string();
    m["lighting"] = a.lighting;
    m["seed"] = a.seed;
  }
  std::vector<double> sorted = per_frame;
  std::sort(sorted.begin(), sorted.end());
  m["frames"] = static_cast<int>(per_frame.size());
  m["ground_iou"] = total.Iou();
  m["precision"] = total.Precision();
  m["recall"] = total.Recall();
  m["mean_frame_iou"] = std::accumulate(per_frame.begin(), per_frame.end(), 0.0) / per_frame.size();
  m["worst_frame_iou"] = sorted.front();
  m["segment_ms_mean"] = 1000.0 * seconds / per_frame.size();
  if (Status s = WriteJsonAtomically(out / "metrics.json", m); !s) return Fail(s.error().message);
  EventLog events;
  if (Status s = events.Open(out / "events.jsonl"); !s) return Fail(s.error().message);
  events.Write(0.0, "run_end", {{"frames", per_frame.size()}});
  if (!examples.empty()) {
    cv::Mat strip;
    cv::hconcat(examples, strip);
    cv::imwrite((out / "plots" / "examples.png").string(), strip);
  }
  std::printf("%s: ground IoU %.4f, precision %.4f, recall %.4f over %zu frames (%.2f ms a frame)\n",
              a.segmenter.c_str(), total.Iou(), total.Precision(), total.Recall(), per_frame.size(),
              m["segment_ms_mean"].get<double>());
  return 0;
}

}  // namespace

void AddSegmentCommand(CLI::App& app, Action* action) {
  CLI::App* segment = app.add_subcommand("segment", "Ground segmentation: training data and evaluation");
  segment->require_subcommand(1);
  AddSegmentRenderCommand(*segment, action);
  auto a = std::make_shared<EvalArgs>();
  CLI::App* eval = segment->add_subcommand(
      "eval", "Measure a segmenter's ground IoU, precision and recall on rendered frames or on photographs");
  eval->add_option("--segmenter", a->segmenter, "oracle, classical, cnn, or onnx:FILE")->capture_default_str();
  eval->add_option("--ground-classes", a->ground_classes, "with onnx:FILE, the output classes that are ground");
  eval->add_option("--world", a->world, "render frames from random free poses of this world");
  eval->add_option("--lighting", a->lighting, "day or night")->check(CLI::IsMember({"day", "night"}))->capture_default_str();
  eval->add_option("--frames", a->frames, "frames to render")->capture_default_str();
  eval->add_option("--seed", a->seed, "seed of the poses")->capture_default_str();
  eval->add_option("--width", a->width, "rendered width")->capture_default_str();
  eval->add_option("--height", a->height, "rendered height")->capture_default_str();
  eval->add_option("--images", a->images, "a folder of photographs (instead of --world)");
  eval->add_option("--masks", a->masks, "their floor masks, same file names (255 = ground)");
  eval->add_option("--ignore", a->ignore, "optional ignore masks, same file names (non-zero = not scored)");
  eval->add_option("--out", a->out, "output folder")->required();
  eval->callback([=] { *action = [=] { return Evaluate(*a); }; });
}

}  // namespace tenax::app
