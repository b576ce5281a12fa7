#include "tenax/sim/recorder.h"

#include <chrono>
#include <cstdio>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tenax/common/atomic_file.h"
#include "tenax/common/event_log.h"
#include "tenax/common/progress.h"
#include "tenax/geometry/trajectory.h"
#include "tenax/io/tum_dataset_writer.h"
#include "tenax/sim/drivers.h"
#include "tenax/sim/faults.h"
#include "tenax/sim/floor_plan.h"
#include "tenax/sim/sim_frame_source.h"
#include "tenax/sim/simulator.h"

namespace tenax {
namespace fs = std::filesystem;

namespace {

// The first frame beside its ground mask (mask drawn as a green overlay), for the README.
cv::Mat FrameBesideMask(const cv::Mat& bgr, const cv::Mat& mask) {
  cv::Mat overlay = bgr.clone();
  if (!mask.empty()) {
    cv::Mat green(bgr.size(), CV_8UC3, cv::Scalar(40, 200, 40));
    cv::Mat blended;
    cv::addWeighted(bgr, 0.45, green, 0.55, 0, blended);
    blended.copyTo(overlay, mask);
  }
  cv::Mat out;
  cv::hconcat(bgr, overlay, out);
  return out;
}

}  // namespace

Result<nlohmann::json> RecordDataset(const RecordOptions& o, const fs::path& out) {
  if (!(o.seconds > 0)) return Error{"--seconds must be positive"};
  if (Status s = EnsureDirectory(out / "plots"); !s) return s.error();
  FaultSchedule faults;
  if (o.faults) {
    auto f = FaultSchedule::Load(*o.faults);
    if (!f) return f.error();
    faults = std::move(*f);
  }
  std::unique_ptr<Driver> driver;
  if (o.drive == "random-walk") {
    driver = std::make_unique<RandomWalkDriver>(o.seed);
  } else {
    auto segments = ScriptDriver::Load(o.drive);
    if (!segments) return segments.error();
    driver = std::make_unique<ScriptDriver>(std::move(*segments));
  }
  SimOptions sim_options = o.sim;
  sim_options.camera.render_mask = o.write_masks;
  sim_options.camera.render_depth = o.write_depth;
  auto sim = Simulator::Create(o.world, sim_options);
  if (!sim) return sim.error();
  if (Status st = faults.CheckKidnapDestinations((*sim)->world(), sim_options.robot.body_radius_m); !st)
    return st.error();
  if (Status st = WriteFileAtomically(out / "options.yaml", SimOptionsToYaml(sim_options)); !st) return st.error();
  auto writer = TumDatasetWriter::Create(out, (*sim)->camera(), o.write_masks, o.write_depth);
  if (!writer) return writer.error();
  EventLog events;
  if (Status st = events.Open(out / "events.jsonl"); !st) return st.error();
  events.Write(0.0, "run_start", {{"command", "simulate"}, {"world", o.world.string()}, {"seed", o.seed},
                                  {"lighting", sim_options.lighting}, {"drive", o.drive}});
  const int faults_scheduled = static_cast<int>(faults.faults().size());
  SimulatorFrameSource source(std::move(*sim), std::move(driver), std::move(faults), o.seconds, &events);
  const Simulator& s = source.simulator();

  ProgressLine progress("simulate", 5.0);
  const auto wall0 = std::chrono::steady_clock::now();
  int frames = 0;
  cv::Mat first_bgr, first_mask;
  while (true) {
    auto next = source.Next();
    if (!next) return next.error();
    if (!*next) break;
    const Frame& f = **next;
    if (first_bgr.empty()) {
      first_bgr = f.image.clone();
      first_mask = f.ground_mask.clone();
    }
    if (Status st = writer->Add(f.t, f.image, f.ground_mask, f.depth_m, *f.T_W_C); !st) return st.error();
    ++frames;
    if (o.progress) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      char line[160];
      std::snprintf(line, sizeof(line), "t %.1f/%.1f s  frames %d  %.1f fps  collisions %d", f.t, o.seconds, frames,
                    source.frames_rendered() / std::max(wall, 1e-9), s.collisions());
      progress.Update(line);
    }
  }
  if (Status st = writer->Finish(); !st) return st.error();
  const double distance = source.DrivenDistance();
  if (Status st = WriteTumTrajectory(out / "trajectory.txt", source.BaseTrajectory()); !st) return st.error();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const cv::Mat plan = DrawFloorPlan(s.world(), source.PathXY(), source.PlanMarkers());
  if (!cv::imwrite((out / "plots" / "topdown.png").string(), plan)) {
    return Error{(out / "plots" / "topdown.png").string() + ": cannot write"};
  }
  if (!first_bgr.empty()) cv::imwrite((out / "plots" / "frame_and_mask.png").string(), FrameBesideMask(first_bgr, first_mask));

  nlohmann::json m;
  m["command"] = "simulate";
  m["world"] = o.world.string();
  m["seed"] = o.seed;
  m["lighting"] = sim_options.lighting;
  m["frames"] = frames;
  m["frames_rendered"] = source.frames_rendered();
  m["frames_dropped"] = source.frames_dropped();
  m["sim_seconds"] = s.time();
  m["wall_seconds"] = wall;
  m["render_fps"] = source.frames_rendered() / std::max(source.sim_seconds_spent(), 1e-9);
  m["realtime_factor"] = s.time() / std::max(wall, 1e-9);
  m["collisions"] = s.collisions();
  m["distance_m"] = distance;
  m["faults_scheduled"] = faults_scheduled;
  m["mujoco_warnings"] = s.warnings();
  m["width"] = sim_options.camera.width;
  m["height"] = sim_options.camera.height;
  m["camera_fps"] = sim_options.camera.fps;
  events.Write(s.time(), "run_end", {{"frames", frames}, {"collisions", s.collisions()}});
  if (Status st = WriteJsonAtomically(out / "metrics.json", m); !st) return st.error();
  if (o.progress) {
    char line[200];
    std::snprintf(line, sizeof(line), "done: %d frames, %.1f sim s in %.1f wall s (%.1f fps render), %d collisions, %.1f m",
                  frames, s.time(), wall, m["render_fps"].get<double>(), s.collisions(), distance);
    progress.Finish(line);
  }
  return m;
}

}  // namespace tenax
