#include "tenax/explore/explore_runner.h"

#include <chrono>
#include <cstdio>
#include <map>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tenax/common/atomic_file.h"
#include "tenax/common/event_log.h"
#include "tenax/common/progress.h"
#include "tenax/explore/closed_loop.h"
#include "tenax/explore/coverage.h"
#include "tenax/explore/held_command_driver.h"
#include "tenax/explore/map_grading.h"
#include "tenax/explore/relocalization_runner.h"
#include "tenax/geometry/alignment.h"
#include "tenax/geometry/trajectory.h"
#include "tenax/io/tum_dataset_writer.h"
#include "tenax/report/html_report.h"
#include "tenax/report/plot.h"
#include "tenax/report/png_file.h"
#include "tenax/sim/floor_plan.h"
#include "tenax/sim/free_space.h"
#include "tenax/sim/query_renderer.h"
#include "tenax/sim/sim_frame_source.h"
#include "tenax/vlm/map_file.h"

namespace tenax {
namespace fs = std::filesystem;

namespace {

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string Fixed(const nlohmann::json& m, const char* key, const char* format = "%.3f") {
  if (!m.contains(key) || m[key].is_null()) return "n/a";
  if (m[key].is_boolean()) return m[key].get<bool>() ? "yes" : "no";
  if (m[key].is_string()) return m[key].get<std::string>();
  if (m[key].is_number_integer()) return std::to_string(m[key].get<long long>());
  return cv::format(format, m[key].get<double>());
}

// What made a turn on the spot (see weak_tracking_spin_frames): the free-floor check, the obstacle
// memory, a scripted turn (recovery, re-orientation, stuck or confined), a blocked corridor.
const char* WeakSpinCause(const ControlCommand& c) {
  if (c.unseen_floor_stop) return "unseen_floor";
  if (c.memory_stop) return "memory";
  if (c.mode == ControlCommand::Mode::kRecovery) return "turn";
  if (c.mode == ControlCommand::Mode::kBlocked) return "blocked";
  return "other";
}

// "0.46 (189) / 0.06 (36) / 0.01 (75)": success rate (queries) in complete, low and unscored cells.
std::string ByCell(const nlohmann::json& m) {
  if (!m.contains("reloc_by_cell")) return "n/a";
  std::string text;
  for (const char* kind : {"complete", "low", "unscored"}) {
    const nlohmann::json& c = m["reloc_by_cell"][kind];
    text += (text.empty() ? "" : " / ") + Fixed(c, "success_rate", "%.2f") + " (" + Fixed(c, "queries") + ")";
  }
  return text;
}

// The map's keyframes, each submap placed in the world by its keyframes' ground truth, as one
// layer of dots per submap over the floor plan (largest submaps first colours).
std::vector<PlanCells> KeyframeLayers(const VisualMap& map) {
  std::map<int, std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>> by_submap;
  for (const auto& k : map.keyframes) {
    if (k.T_W_C_truth) by_submap[k.submap].emplace_back(k.S_M_K.translation(), k.T_W_C_truth->translation());
  }
  // Not the path's blue nor a marker's colour; the largest submap first.
  const struct {
    cv::Scalar colour;
    const char* name;
  } palette[] = {{{0, 140, 255}, "orange"},
                 {{170, 50, 170}, "purple"},
                 {{150, 150, 0}, "teal"},
                 {{0, 170, 170}, "olive"},
                 {{120, 120, 120}, "grey"}};
  std::vector<std::pair<size_t, int>> order;
  for (const auto& [s, list] : by_submap) order.emplace_back(list.size(), s);
  std::sort(order.rbegin(), order.rend());
  std::vector<PlanCells> layers;
  for (size_t i = 0; i < order.size(); ++i) {
    const auto& list = by_submap[order[i].second];
    if (list.size() < 3) continue;
    std::vector<Eigen::Vector3d> est, truth;
    for (const auto& [e, t] : list) est.push_back(e), truth.push_back(t);
    auto S = AlignUmeyama(est, truth, true);
    if (!S) continue;
    PlanCells c{0.06, {}, palette[std::min<size_t>(i, 4)].colour, ""};
    // The legend line (floor_plan.h): "keyframes by submap: orange 0; purple 3; ...; grey the rest".
    if (i < 4) {
      c.label =
          std::string(i == 0 ? "keyframes by submap: " : "") + palette[i].name + " " + std::to_string(order[i].second);
    } else if (i == 4) {
      c.label = "grey the rest";
    }
    for (const auto& e : est) c.centres.push_back((*S * e).head<2>());
    layers.push_back(std::move(c));
  }
  return layers;
}

}  // namespace

ExploreOptions::ExploreOptions() {
  slam.front_end.mode = ExecutionMode::kPmc;
  slam.front_end.ground_motion.enabled = true;
  slam.front_end.floor_scale = true;
}

Result<nlohmann::json> RunExplore(const ExploreOptions& o, const fs::path& out) {
  if (!(o.max_seconds > 0)) return Error{"--seconds must be positive"};
  std::string why;
  if (!o.controller.Check(&why)) return Error{"controller options: " + why};
  if (!o.slam.completeness.Check(&why)) return Error{"termination options: " + why};
  if (Status s = EnsureDirectory(out / "plots"); !s) return s.error();
  auto parts = MakeClosedLoopParts(o.world, o.sim, o.segmenter, o.segmenter_options, o.faults);
  if (!parts) return parts.error();
  auto& segmenter = parts->segmenter;
  FaultSchedule& faults = parts->faults;
  const SimOptions& sim_options = parts->sim_options;
  auto& sim = parts->sim;
  EventLog events;
  if (Status s = events.Open(out / "events.jsonl"); !s) return s.error();
  events.Write(0.0, "run_start",
               {{"command", "explore"},
                {"world", o.world.string()},
                {"segmenter", o.segmenter},
                {"lighting", sim_options.lighting},
                {"seed", o.seed},
                {"realtime", o.realtime},
                {"max_seconds", o.max_seconds}});
  if (o.random_start) {
    std::mt19937_64 rng(o.seed);
    const auto start = SampleFreePose(sim->world(), sim_options.robot.body_radius_m + 0.3, rng);
    if (!start) return Error{o.world.string() + ": no free start pose found"};
    sim->Teleport(start->x, start->y, start->yaw);
    events.Write(0.0, "random_start", {{"x", start->x}, {"y", start->y}, {"yaw", start->yaw}});
  }
  const PinholeCamera camera = sim->camera();
  const double dt = 1.0 / sim_options.camera.fps;
  CoverageGrid coverage(sim->world(), o.coverage_cell_m, sim_options.robot.body_radius_m,
                        sim->T_W_B().translation().head<2>());
  Command held;
  SimulatorFrameSource source(std::move(sim), std::make_unique<HeldCommandDriver>(&held), std::move(faults),
                              o.max_seconds, &events);
  const Simulator& s = source.simulator();
  ActiveControllerOptions co = MountedController(o.controller, sim_options);
  co.seed = o.seed;
  ActiveController controller(camera, co);

  SlamOptions so = o.slam;
  so.progress = false;
  so.dataset_name = "explore " + o.world_name;
  so.ground_masks = o.segmenter;
  so.save_map = (out / "map.tnx").string();
  ApplyCameraMount(MountOf(sim_options.camera), o.slam.front_end.ground_motion.enabled, o.slam.front_end.floor_scale,
                   &so.front_end);
  const int control_height =
      std::max(8, static_cast<int>(std::lround(static_cast<double>(camera.height) * o.control_width / camera.width)));
  // The segmenter runs once per frame: its mask goes to the VLM (metric scale from the floor) and,
  // reduced, to the controller.
  int masked_frame = -1;
  cv::Mat mask, small;
  std::optional<Error> failure;
  auto segment = [&](const Frame& f) -> const cv::Mat& {
    if (f.index != masked_frame) {
      masked_frame = f.index;
      auto m = segmenter->Segment({f.image, f.ground_mask});
      if (!m) {
        failure = m.error();
        mask = cv::Mat::zeros(f.image.size(), CV_8U);
      } else {
        mask = *m;
      }
      cv::resize(mask, small, cv::Size(o.control_width, control_height), 0, 0, cv::INTER_NEAREST);
    }
    return mask;
  };
  std::optional<TumDatasetWriter> recording;
  if (!o.record.empty()) {
    if (auto st = EnsureDirectory(o.record); !st) return st.error();
    if (auto st = WriteFileAtomically(o.record / "options.yaml", SimOptionsToYaml(sim_options)); !st) {
      return st.error();
    }
    auto w = TumDatasetWriter::Create(o.record, camera, true, false);
    if (!w) return w.error();
    recording.emplace(std::move(*w));
  }
  ProgressLine progress("explore", 5.0);
  const auto wall0 = std::chrono::steady_clock::now();
  int frames = 0, weak_frames = 0, tracked = -1, keyframes_seen = 0;
  // Control frames that turned on the spot while tracking was weak, by what stopped the robot
  // (issue 7 asks for arcs, not spins, then).
  std::map<std::string, int> weak_spins;
  std::string vlm_state = "initializing";
  std::vector<PlanMarker> markers;
  std::vector<double> cov_t, cov_seen, cov_visited;
  IncompletePlace place;
  SlamHooks hooks;
  hooks.events = &events;
  hooks.realtime = o.realtime;
  hooks.ground_mask = [&](const Frame& f) { return segment(f); };
  hooks.after_frame = [&](const Frame& f, const TrackResult* r, const CompletenessEvaluator& completeness) {
    segment(f);
    if (recording && f.T_W_C) {
      if (auto st = recording->Add(f.t, f.image, f.ground_mask, cv::Mat(), *f.T_W_C); !st) failure = st.error();
    }
    if (r) {
      tracked = r->state == TrackingState::kOk || r->state == TrackingState::kWeak ? r->tracked : 0;
      vlm_state = TrackingStateName(r->state);
      keyframes_seen += r->keyframe;
    }
    TrackingHealth health;
    health.tracked_features = tracked;
    health.place_incomplete = place.Incomplete(f.t, completeness);
    const ControlCommand c = controller.Step(small, health, dt);
    held = {c.v, c.omega};
    ++frames;
    weak_frames += c.weak_tracking;
    if (c.weak_tracking && c.v == 0.0 && c.omega != 0.0) ++weak_spins[WeakSpinCause(c)];
    const SimFrame& truth = source.last_rendered();
    const Eigen::Vector3d p = truth.T_W_B.translation();
    if (c.recovery_started) {
      events.Write(f.t, "recovery_start", {{"reason", "no ground"}, {"x", p.x()}, {"y", p.y()}});
      markers.push_back({p.x(), p.y(), PlanMarker::Kind::kRecovery});
    }
    WriteControllerEvents(events, f.t, c, p);
    coverage.AddView(truth.ground_mask, truth.depth_m, camera, truth.T_W_C, o.coverage_range_m);
    coverage.AddVisit(p.head<2>(), sim_options.robot.body_radius_m);
    if (frames % static_cast<int>(sim_options.camera.fps) == 1) {
      cov_t.push_back(f.t);
      cov_seen.push_back(coverage.seen_fraction());
      cov_visited.push_back(coverage.visited_fraction());
    }
    if (o.progress) {
      const double wall = Seconds(wall0, std::chrono::steady_clock::now());
      progress.Update(cv::format("t %.0f/%.0f s  %.1f fps  vlm %s  kf %d  coverage %.2f  n_grid %.2f%s  collisions %d",
                                 f.t, o.max_seconds, frames / std::max(wall, 1e-9), vlm_state.c_str(), keyframes_seen,
                                 coverage.seen_fraction(), completeness.last_grid().n_grid,
                                 completeness.density().satisfied() ? " (dense)" : "", s.collisions()));
    }
    return (o.stop_on_completeness && completeness.complete()) || failure.has_value();
  };
  auto vlm = RunSlam(source, so, out, hooks);
  if (!vlm) return vlm.error();
  if (failure) return *failure;
  if (recording) {
    if (auto st = recording->Finish(); !st) return st.error();
  }
  const double wall = Seconds(wall0, std::chrono::steady_clock::now());
  nlohmann::json m = *vlm;
  const bool complete = m.value("completeness_complete", false);
  const std::string terminated_by = complete && o.stop_on_completeness ? "completeness" : "time";
  events.Write(s.time(), "termination", {{"by", terminated_by}, {"sim_seconds", s.time()}});
  if (auto st = WriteTumTrajectory(out / "trajectory_true.txt", source.BaseTrajectory()); !st) return st.error();

  m["command"] = "explore";
  m["world"] = o.world.string();
  m["segmenter"] = o.segmenter;
  m["lighting"] = sim_options.lighting;
  m["seed"] = o.seed;
  m["realtime"] = o.realtime;
  m["terminated_by"] = terminated_by;
  m["sim_seconds"] = s.time();
  m["wall_seconds"] = wall;
  m["realtime_factor"] = s.time() / std::max(wall, 1e-9);
  m["control_frames"] = frames;
  m["collisions"] = s.collisions();
  AddControllerCounts(controller, &m);
  m["weak_tracking_control_frames"] = weak_frames;
  m["weak_tracking_spin_frames"] = weak_spins;
  m["distance_m"] = source.DrivenDistance();
  m["coverage_seen"] = coverage.seen_fraction();
  m["coverage_visited"] = coverage.visited_fraction();
  m["frames_dropped_sim"] = source.frames_dropped();

  // The saved map, for the grading by cell below and the pictures.
  auto saved = LoadVisualMap(out / "map.tnx");
  if (!saved) return saved.error();
  // Relocalisation in the map left behind, on independent images.
  if (o.queries > 0) {
    QueryOptions q;
    q.world = o.world;
    q.count = o.queries;
    q.seed = o.query_seed.value_or(o.seed + 1000);
    q.progress = false;
    q.sim = o.sim;
    auto qm = RenderQueries(q, out / "queries");
    if (!qm) return qm.error();
    auto qs = OpenDataset("tum:" + (out / "queries").string(), std::nullopt);
    if (!qs) return qs.error();
    RelocalizationRunOptions ro;
    ro.map = out / "map.tnx";
    ro.vocabulary = o.slam.vocabulary;
    ro.progress = false;
    ro.dataset_name = "queries";
    auto rm = RunRelocalization(**qs, ro, out / "relocalization");
    if (!rm) return rm.error();
    for (const char* k : {"success_rate", "strict_success_rate", "success_rate_near", "near_queries", "localized",
                          "success_rate_global"}) {
      m[std::string("reloc_") + k] = (*rm)[k];
    }
    m["reloc_queries"] = o.queries;
    // Does the termination condition's grid predict where the map relocalises? The saved map
    // graded again (its final poses), the queries counted by their cell (map_grading.h). An
    // analysis after the run: when it cannot be done, the metrics say why and the rest is written.
    MapGradingOptions go;
    go.completeness = o.slam.completeness;
    go.relocalization = out / "relocalization";
    go.name = o.world_name;
    if (auto grade = GradeMap(*saved, go, out / "map_grade")) {
      m["reloc_by_cell"] = (*grade)["reloc_by_cell"];
    } else {
      m["reloc_by_cell_error"] = grade.error().message;
    }
  }

  // Pictures: the true path with the map's keyframes per submap over the floor plan, coverage.
  std::vector<PlanCells> layers = {{coverage.cell(), coverage.Centres(0), cv::Scalar(245, 245, 245), ""},
                                   {coverage.cell(), coverage.Centres(1), cv::Scalar(200, 235, 200), ""}};
  for (PlanCells& l : KeyframeLayers(*saved)) layers.push_back(std::move(l));
  for (const PlanMarker& mk : source.PlanMarkers()) markers.push_back(mk);
  if (auto st =
          WritePng(out / "plots" / "topdown.png", DrawFloorPlan(s.world(), source.PathXY(), markers, 80.0, layers));
      !st) {
    return st.error();
  }
  if (auto st = WritePng(out / "plots" / "coverage.png",
                         PlotSeries({{"seen", cov_t, cov_seen, cv::Scalar(60, 160, 40)},
                                     {"visited", cov_t, cov_visited, cv::Scalar(200, 90, 20)}},
                                    "coverage of the reachable floor", "simulated time (s)", "fraction", 0.0, 1.0));
      !st) {
    return st.error();
  }
  events.Write(s.time(), "run_end", {{"terminated_by", terminated_by}, {"collisions", s.collisions()}});
  if (auto st = WriteJsonAtomically(out / "metrics.json", m); !st) return st.error();

  // report.html: the figures, the fault-tolerance events, the pictures.
  HtmlReport report("tenax explore: " + o.world_name + " (" + sim_options.lighting + ", seed " +
                    std::to_string(o.seed) + ")");
  report.AddTable(
      "Result", {{"terminated by", terminated_by},
                 {"simulated seconds", Fixed(m, "sim_seconds", "%.1f")},
                 {"wall seconds", Fixed(m, "wall_seconds", "%.1f")},
                 {"coverage seen", Fixed(m, "coverage_seen")},
                 {"collisions", Fixed(m, "collisions")},
                 {"mapping availability", Fixed(m, "mapping_availability")},
                 {"ATE after merging (% of path)", Fixed(m, "ate_percent_of_path", "%.2f")},
                 {"keyframes", Fixed(m, "keyframes")},
                 {"submaps created / merged / final",
                  Fixed(m, "submaps_created") + " / " + Fixed(m, "submaps_merged") + " / " + Fixed(m, "submaps_final")},
                 {"completeness: coarse at (s)", Fixed(m, "completeness_coarse_at_s", "%.1f")},
                 {"completeness: n_grid", Fixed(m, "completeness_n_grid")},
                 {"completeness", Fixed(m, "completeness_reason")},
                 {"relocalisation success (all queries)", Fixed(m, "reloc_success_rate")},
                 {"relocalisation success (near the map)", Fixed(m, "reloc_success_rate_near")},
                 {"relocalisation success in complete / low / unscored cells", ByCell(m)}});
  std::vector<std::pair<std::string, std::string>> counts;
  const std::pair<const char*, const char*> table1[] = {{"tracking_lost", "VLM: tracking lost"},
                                                        {"submap_created", "VLM: new submap"},
                                                        {"tracking_reacquired", "VLM: found again in the same map"},
                                                        {"match_ambiguous", "VLM: not resumed at a look-alike"},
                                                        {"submaps_merged", "VLM: submaps merged"},
                                                        {"submap_discarded", "VLM: young submap discarded"},
                                                        {"merge_rejected", "VLM: merge candidate rejected"},
                                                        {"loop_switched_off", "VLM: loop switched off"},
                                                        {"relocalized", "VLM: relocalised"},
                                                        {"recovery_start", "A-C: no ground, recovery rotation"},
                                                        {"stuck_turn_start", "A-C: stuck, turn"},
                                                        {"confined_turn_start", "A-C: confined, turn"},
                                                        {"collision", "A-C: collision"},
                                                        {"frame_dropped", "frame dropped"},
                                                        {"fault_start", "injected fault"},
                                                        {"completeness_coarse", "T-C: coarse test holds"},
                                                        {"completeness_reached", "T-C: map complete"},
                                                        {"termination", "termination"}};
  for (const auto& [type, label] : table1) {
    auto it = events.counts().find(type);
    counts.emplace_back(label, std::to_string(it == events.counts().end() ? 0 : it->second));
  }
  report.AddTable("Fault-tolerance events (paper Table 1)", counts);
  report.AddImage("Map and path", "plots/topdown.png",
                  "the true floor plan, the robot's true path (blue), coverage (grey: reachable, green: seen), the "
                  "map's keyframes placed per submap (one colour per submap)");
  report.AddImage("Estimate against ground truth", "plots/top_view.png", "the VLM's trajectory, aligned per submap");
  report.AddImage("Localisation error over time (Fig. 14)", "plots/error_over_time.png",
                  "with tracking losses, loop closures and merges marked");
  report.AddImage("Completeness grid (Fig. 8)", "plots/completeness_grid.png", "cell scores and keyframe headings");
  report.AddImage("Density windows (Fig. 16)", "plots/density_windows.png", "keyframes per N_edge edges");
  report.AddImage("Grid score (Fig. 17)", "plots/grid_score.png", "n_grid over time");
  report.AddImage("Coverage over time", "plots/coverage.png", "reachable floor seen and visited");
  report.AddImage("Relocalisation queries", "relocalization/plots/queries.png",
                  "independent images located in the map");
  report.AddImage("Relocalisation by completeness", "map_grade/plots/queries_on_grid.png",
                  "the queries over the final map's completeness grid (green: located within 0.5 m)");
  if (auto st = WriteFileAtomically(out / "report.html", report.Html(out)); !st) return st.error();
  if (o.progress) {
    progress.Finish(cv::format("done: %s after %.0f sim s (%.0f wall s), coverage %.2f, %d collisions, reloc %s",
                               terminated_by.c_str(), s.time(), wall, coverage.seen_fraction(), s.collisions(),
                               Fixed(m, "reloc_success_rate", "%.2f").c_str()));
  }
  return m;
}

}  // namespace tenax
