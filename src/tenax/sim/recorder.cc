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
  Simulator& s = **sim;
  if (Status st = WriteFileAtomically(out / "options.yaml", SimOptionsToYaml(sim_options)); !st) return st.error();
  auto writer = TumDatasetWriter::Create(out, s.camera(), o.write_masks, o.write_depth);
  if (!writer) return writer.error();
  EventLog events;
  if (Status st = events.Open(out / "events.jsonl"); !st) return st.error();
  events.Write(0.0, "run_start", {{"command", "simulate"}, {"world", o.world.string()}, {"seed", o.seed},
                                  {"lighting", sim_options.lighting}, {"drive", o.drive}});

  ProgressLine progress("simulate", 5.0);
  const auto wall0 = std::chrono::steady_clock::now();
  double render_seconds = 0.0;
  int frames = 0, dropped = 0, rendered = 0;
  double prev_t = -1.0, distance = 0.0;
  size_t collisions_logged = 0;
  Trajectory base_path;
  std::vector<Eigen::Vector2d> path_xy;
  std::vector<PlanMarker> markers;
  cv::Mat first_bgr, first_mask;
  const int total_frames = static_cast<int>(o.seconds * sim_options.camera.fps) + 1;
  for (int i = 0; i < total_frames; ++i) {
    const double t_next = i / sim_options.camera.fps;
    // Kidnaps happen between frames; the robot is carried, not driven.
    for (const Fault& k : faults.KidnapsBetween(prev_t, t_next)) {
      s.StepTo(k.at);
      s.Teleport(k.x, k.y, k.yaw);
      events.Write(k.at, "fault_start", {{"fault", "kidnap"}, {"x", k.x}, {"y", k.y}, {"yaw", k.yaw}});
      markers.push_back({k.x, k.y, PlanMarker::Kind::kKidnap});
    }
    const Command cmd = driver->Next(s);
    const auto r0 = std::chrono::steady_clock::now();
    SimFrame f = s.StepFrame();
    render_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    ++rendered;
    s.SetCommand(cmd.v, cmd.omega);
    for (const Fault* fs_ : faults.StartingBetween(prev_t, f.t)) {
      if (fs_->type == Fault::Type::kKidnap) continue;
      nlohmann::json fields = {{"fault", fs_->Name()}, {"duration", fs_->duration}};
      if (fs_->type == Fault::Type::kBlur) fields["strength"] = fs_->strength;
      if (fs_->type == Fault::Type::kExposure) fields["gain"] = fs_->gain;
      events.Write(fs_->at, "fault_start", fields);
      markers.push_back({f.T_W_B.translation().x(), f.T_W_B.translation().y(), PlanMarker::Kind::kFault});
    }
    for (const Fault* fe : faults.EndingBetween(prev_t, f.t)) {
      events.Write(fe->at + fe->duration, "fault_end", {{"fault", fe->Name()}});
    }
    while (collisions_logged < s.collision_log().size()) {
      const CollisionEvent& c = s.collision_log()[collisions_logged++];
      events.Write(c.t, "collision", {{"x", c.x}, {"y", c.y}, {"obstacle", c.obstacle}});
      markers.push_back({c.x, c.y, PlanMarker::Kind::kCollision});
    }
    const Eigen::Vector2d xy = f.T_W_B.translation().head<2>();
    if (!path_xy.empty() && (xy - path_xy.back()).norm() < 0.5) distance += (xy - path_xy.back()).norm();
    path_xy.push_back(xy);
    base_path.push_back({f.t, f.T_W_B});
    prev_t = f.t;
    if (faults.Dropped(f.t)) {
      ++dropped;
      events.Write(f.t, "frame_dropped", {{"frame", f.index}});
      continue;
    }
    faults.ApplyToImage(f.t, &f.bgr);
    if (first_bgr.empty()) {
      first_bgr = f.bgr.clone();
      first_mask = f.ground_mask.clone();
    }
    if (Status st = writer->Add(f.t, f.bgr, f.ground_mask, f.depth_m, f.T_W_C); !st) return st.error();
    ++frames;
    if (o.progress) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      char line[160];
      std::snprintf(line, sizeof(line), "t %.1f/%.1f s  frames %d  %.1f fps  collisions %d", f.t, o.seconds, frames,
                    rendered / std::max(wall, 1e-9), s.collisions());
      progress.Update(line);
    }
  }
  if (Status st = writer->Finish(); !st) return st.error();
  if (Status st = WriteTumTrajectory(out / "trajectory.txt", base_path); !st) return st.error();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const cv::Mat plan = DrawFloorPlan(s.world(), path_xy, markers);
  if (!cv::imwrite((out / "plots" / "topdown.png").string(), plan)) return Error{(out / "plots/topdown.png").string() + ": cannot write"};
  if (!first_bgr.empty()) cv::imwrite((out / "plots" / "frame_and_mask.png").string(), FrameBesideMask(first_bgr, first_mask));

  nlohmann::json m;
  m["command"] = "simulate";
  m["world"] = o.world.string();
  m["seed"] = o.seed;
  m["lighting"] = sim_options.lighting;
  m["frames"] = frames;
  m["frames_rendered"] = rendered;
  m["frames_dropped"] = dropped;
  m["sim_seconds"] = s.time();
  m["wall_seconds"] = wall;
  m["render_fps"] = rendered / std::max(render_seconds, 1e-9);
  m["realtime_factor"] = s.time() / std::max(wall, 1e-9);
  m["collisions"] = s.collisions();
  m["distance_m"] = distance;
  m["faults_scheduled"] = static_cast<int>(faults.faults().size());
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
