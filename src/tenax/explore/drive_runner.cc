#include "tenax/explore/drive_runner.h"

#include <chrono>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tenax/common/atomic_file.h"
#include "tenax/common/event_log.h"
#include "tenax/common/progress.h"
#include "tenax/explore/closed_loop.h"
#include "tenax/explore/coverage.h"
#include "tenax/explore/held_command_driver.h"
#include "tenax/geometry/trajectory.h"
#include "tenax/report/plot.h"
#include "tenax/sim/floor_plan.h"
#include "tenax/sim/sim_frame_source.h"

namespace tenax {
namespace fs = std::filesystem;

namespace {

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

Result<nlohmann::json> RunDrive(const DriveOptions& o, const fs::path& out) {
  if (!(o.seconds > 0)) return Error{"--seconds must be positive"};
  std::string why;
  if (!o.controller.Check(&why)) return Error{"controller options: " + why};
  if (Status s = EnsureDirectory(out / "plots"); !s) return s.error();
  auto parts = MakeClosedLoopParts(o.world, o.sim, o.segmenter, o.segmenter_options, o.faults);
  if (!parts) return parts.error();
  auto& segmenter = parts->segmenter;
  FaultSchedule& faults = parts->faults;
  const SimOptions& sim_options = parts->sim_options;
  auto& sim = parts->sim;
  EventLog events;
  if (Status s = events.Open(out / "events.jsonl"); !s) return s.error();
  events.Write(0.0, "run_start", {{"command", "drive"}, {"world", o.world.string()}, {"segmenter", o.segmenter},
                                  {"lighting", sim_options.lighting}, {"seed", o.controller.seed}});
  const PinholeCamera camera = sim->camera();
  const double dt = 1.0 / sim_options.camera.fps;
  const Eigen::Vector2d start = sim->T_W_B().translation().head<2>();
  CoverageGrid coverage(sim->world(), o.coverage_cell_m, sim_options.robot.body_radius_m, start);
  Command held;
  SimulatorFrameSource source(std::move(sim), std::make_unique<HeldCommandDriver>(&held), std::move(faults), o.seconds,
                              &events);
  const Simulator& s = source.simulator();
  // The controller knows how its camera is mounted (a calibration), nothing of where it is.
  ActiveController controller(camera, MountedController(o.controller, sim_options));

  ProgressLine progress("drive", 5.0);
  const auto wall0 = std::chrono::steady_clock::now();
  double segment_s = 0, control_s = 0;
  int frames = 0, moving = 0, translating = 0, blocked = 0, memory_stops = 0, unseen_floor = 0, recoveries_logged = 0;
  std::vector<PlanMarker> markers;
  std::vector<cv::Mat> overlays;
  std::vector<double> cov_t, cov_seen, cov_visited;
  const int control_height =
      std::max(8, static_cast<int>(std::lround(static_cast<double>(camera.height) * o.control_width / camera.width)));
  int next_overlay = 0;
  while (true) {
    auto next = source.Next();
    if (!next) return next.error();
    if (!*next) break;
    const Frame& f = **next;
    const SimFrame& truth = source.last_rendered();
    const auto t0 = std::chrono::steady_clock::now();
    auto mask = segmenter->Segment({f.image, f.ground_mask});
    if (!mask) return mask.error();
    const auto t1 = std::chrono::steady_clock::now();
    cv::Mat small;
    cv::resize(*mask, small, cv::Size(o.control_width, control_height), 0, 0, cv::INTER_NEAREST);
    const ControlCommand c = controller.Step(small, TrackingHealth{}, dt);
    held = {c.v, c.omega};
    const auto t2 = std::chrono::steady_clock::now();
    segment_s += Seconds(t0, t1);
    control_s += Seconds(t1, t2);
    ++frames;
    const Eigen::Vector3d p = truth.T_W_B.translation();
    WriteControllerEvents(events, f.t, c, p);
    if (c.recovery_started) {
      events.Write(f.t, "recovery_start", {{"reason", "no ground"}, {"x", p.x()}, {"y", p.y()}});
      markers.push_back({p.x(), p.y(), PlanMarker::Kind::kRecovery});
      ++recoveries_logged;
    }
    blocked += c.mode == ControlCommand::Mode::kBlocked;
    memory_stops += c.memory_stop;
    unseen_floor += c.unseen_floor_stop;
    const Eigen::Vector2d vel = s.BaseVelocity();
    // Moving: translating, or turning (in place or not); translating alone is reported too, since
    // a robot that only spins keeps moving_fraction at 1.
    moving += std::abs(vel.x()) > 0.02 || std::abs(vel.y()) > 0.1;
    translating += std::abs(vel.x()) > 0.02;
    coverage.AddView(truth.ground_mask, truth.depth_m, camera, truth.T_W_C, o.coverage_range_m);
    coverage.AddVisit(p.head<2>(), sim_options.robot.body_radius_m);
    if (frames % static_cast<int>(sim_options.camera.fps) == 1) {
      cov_t.push_back(f.t);
      cov_seen.push_back(coverage.seen_fraction());
      cov_visited.push_back(coverage.visited_fraction());
    }
    if (o.write_plots && next_overlay < o.overlays && f.t >= (next_overlay + 0.5) * o.seconds / o.overlays) {
      cv::Mat frame_small;
      cv::resize(f.image, frame_small, small.size(), 0, 0, cv::INTER_AREA);
      cv::Mat tile = DrawPlan(frame_small, small, c.plan);
      cv::resize(tile, tile, cv::Size(320, 320 * small.rows / small.cols), 0, 0, cv::INTER_NEAREST);
      char label[64];
      std::snprintf(label, sizeof(label), "t %.0f s  %s  v %.2f w %.2f", f.t, c.ModeName(), c.v, c.omega);
      cv::putText(tile, label, cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      overlays.push_back(tile);
      ++next_overlay;
    }
    if (o.progress) {
      char line[200];
      std::snprintf(line, sizeof(line), "t %.1f/%.1f s  %.1f fps  coverage %.2f  collisions %d  recoveries %d", f.t,
                    o.seconds, frames / std::max(Seconds(wall0, std::chrono::steady_clock::now()), 1e-9),
                    coverage.seen_fraction(), s.collisions(), controller.recoveries());
      progress.Update(line);
    }
  }
  const double wall = Seconds(wall0, std::chrono::steady_clock::now());
  for (const PlanMarker& mk : source.PlanMarkers()) markers.push_back(mk);
  const std::vector<Eigen::Vector2d> path = source.PathXY();
  const double distance = source.DrivenDistance();
  if (Status st = WriteTumTrajectory(out / "trajectory.txt", source.BaseTrajectory()); !st) return st.error();
  if (o.write_plots) {
    const std::vector<PlanCells> layers = {{coverage.cell(), coverage.Centres(0), cv::Scalar(245, 245, 245), ""},
                                           {coverage.cell(), coverage.Centres(1), cv::Scalar(200, 235, 200), ""}};
    cv::imwrite((out / "plots" / "topdown.png").string(), DrawFloorPlan(s.world(), path, markers, 80.0, layers));
    if (!overlays.empty()) {
      cv::Mat strip;
      cv::hconcat(overlays, strip);
      cv::imwrite((out / "plots" / "overlays.png").string(), strip);
    }
    cv::imwrite((out / "plots" / "coverage.png").string(),
                PlotSeries({{"seen (within " + std::to_string(static_cast<int>(o.coverage_range_m)) + " m)", cov_t,
                             cov_seen, cv::Scalar(60, 160, 40)},
                            {"visited", cov_t, cov_visited, cv::Scalar(200, 90, 20)}},
                           "coverage of the reachable floor", "simulated time (s)", "fraction", 0.0, 1.0));
  }
  nlohmann::json m;
  m["command"] = "drive";
  m["world"] = o.world.string();
  m["segmenter"] = o.segmenter;
  m["lighting"] = sim_options.lighting;
  m["seed"] = o.controller.seed;
  m["frames"] = frames;
  m["frames_dropped"] = source.frames_dropped();
  m["sim_seconds"] = s.time();
  m["wall_seconds"] = wall;
  m["realtime_factor"] = s.time() / std::max(wall, 1e-9);
  m["collisions"] = s.collisions();
  m["moving_fraction"] = frames ? static_cast<double>(moving) / frames : 0.0;
  m["blocked_fraction"] = frames ? static_cast<double>(blocked) / frames : 0.0;
  m["memory_stop_fraction"] = frames ? static_cast<double>(memory_stops) / frames : 0.0;
  m["unseen_floor_fraction"] = frames ? static_cast<double>(unseen_floor) / frames : 0.0;
  m["translating_fraction"] = frames ? static_cast<double>(translating) / frames : 0.0;
  m["distance_m"] = distance;
  AddControllerCounts(controller, &m);
  m["coverage_seen"] = coverage.seen_fraction();
  m["coverage_visited"] = coverage.visited_fraction();
  m["reachable_cells"] = coverage.reachable();
  m["coverage_cell_m"] = o.coverage_cell_m;
  m["coverage_range_m"] = o.coverage_range_m;
  m["segment_ms_mean"] = frames ? 1000.0 * segment_s / frames : 0.0;
  m["control_ms_mean"] = frames ? 1000.0 * control_s / frames : 0.0;
  m["render_fps"] = source.frames_rendered() / std::max(source.sim_seconds_spent(), 1e-9);
  m["width"] = camera.width;
  m["height"] = camera.height;
  events.Write(s.time(), "run_end", {{"frames", frames}, {"collisions", s.collisions()}, {"recoveries", recoveries_logged}});
  if (Status st = WriteJsonAtomically(out / "metrics.json", m); !st) return st.error();
  if (o.progress) {
    char line[240];
    std::snprintf(line, sizeof(line),
                  "done: %.0f sim s in %.1f wall s, %d collisions, moving %.3f, coverage seen %.3f visited %.3f, "
                  "%d recoveries, %.1f m",
                  s.time(), wall, s.collisions(), m["moving_fraction"].get<double>(), coverage.seen_fraction(),
                  coverage.visited_fraction(), controller.recoveries(), distance);
    progress.Finish(line);
  }
  return m;
}

}  // namespace tenax
