// The tenax command line: exit codes (0 ok, 1 failure, 2 usage) and config validation.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

namespace {
namespace fs = std::filesystem;

int RunTenax(const std::string& args) {
  const std::string cmd = std::string(TENAX_BINARY) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Cli, HelpIsOkAndUsageErrorsAreTwo) {
  EXPECT_EQ(RunTenax("--help"), 0);
  EXPECT_EQ(RunTenax("simulate --help"), 0);
  EXPECT_EQ(RunTenax(""), 2);
  EXPECT_EQ(RunTenax("simulate"), 2);                          // --out missing
  EXPECT_EQ(RunTenax("simulate --out /tmp/x --lighting dusk"), 2);
  EXPECT_EQ(RunTenax("frobnicate"), 2);
}

TEST(Cli, FailuresAreOne) {
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_test";
  fs::create_directories(dir);
  EXPECT_EQ(RunTenax("simulate --world no_such_world --seconds 1 --out " + dir.string()), 1);
  std::ofstream(dir / "typo.yaml") << "camera:\n  widht: 320\n";
  EXPECT_EQ(RunTenax("simulate --config " + (dir / "typo.yaml").string() + " --seconds 1 --out " + dir.string()), 1);
  EXPECT_EQ(RunTenax("dataset check --dataset tum:/nonexistent --out " + dir.string()), 1);
  // tenax explore's config may set the termination condition; a bad value or key is refused
  // before anything runs, and tenax drive (no termination) does not know the section.
  std::ofstream(dir / "completeness.yaml") << "completeness:\n  distribution:\n    samples: frames\n";
  std::ofstream(dir / "cell.yaml") << "completeness:\n  distribution:\n    cell_size: 0\n";
  for (const char* bad : {"completeness.yaml", "cell.yaml"}) {
    EXPECT_EQ(RunTenax("explore --config " + (dir / bad).string() + " --seconds 1 --out " + (dir / "x").string()), 1);
  }
  EXPECT_EQ(RunTenax("drive --config " + (dir / "cell.yaml").string() + " --seconds 1 --out " + (dir / "x").string()),
            1);
}

TEST(Cli, ConfigFileSetsOptionsAndShortRunSucceeds) {
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_cfg";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "cfg.yaml") << "seconds: 0.5\ncamera:\n  width: 96\n  height: 72\n";
  ASSERT_EQ(RunTenax("simulate --config " + (dir / "cfg.yaml").string() + " --out " + (dir / "out").string()), 0);
  std::ifstream metrics(dir / "out" / "metrics.json");
  std::string text((std::istreambuf_iterator<char>(metrics)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"width\": 96"), std::string::npos) << text;
  EXPECT_NE(text.find("\"frames\": 8"), std::string::npos) << text;
  EXPECT_EQ(RunTenax("world generate --seed 4 --out " + (dir / "w.xml").string()), 0);
  EXPECT_EQ(RunTenax("simulate --world " + (dir / "w.xml").string() + " --seconds 0.3 --width 64 --height 48 --out " +
                (dir / "gen").string()),
            0);
}

TEST(Cli, DatasetCheckReadsSharedSequences) {
  const fs::path data = fs::path(TENAX_SOURCE_DIR) / ".." / "shared" / "data";
  if (!fs::exists(data)) GTEST_SKIP() << "../shared/data not present";
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_dataset";
  fs::remove_all(dir);
  ASSERT_EQ(RunTenax("dataset check --dataset " + (data / "tum_fr3_cabinet58").string() + " --out " + dir.string()), 0);
  std::ifstream metrics(dir / "metrics.json");
  std::string text((std::istreambuf_iterator<char>(metrics)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"frames\": 58"), std::string::npos) << text;
  std::ofstream(dir / "bad.yaml") << "gt_max_gap: 1\n";
  EXPECT_EQ(RunTenax("dataset check --dataset " + (data / "tum_fr3_cabinet58").string() + " --config " +
                     (dir / "bad.yaml").string() + " --out " + dir.string()),
            1);
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A camera that stands still (the EuRoC excerpt: the MAV waits on the ground) gives no parallax,
// so no first map: the run still ends cleanly, says why there is no map, and its frames keep the
// orientations their tracks give (a pure rotation of the first frame's): every frame at the first
// one's centre, the true centres within a few millimetres of it, the orientations within a
// fraction of a degree.
TEST(Cli, SlamOnAStillCameraSaysWhyItNeverInitialisedAndKeepsItsOrientation) {
  const fs::path data = fs::path(TENAX_SOURCE_DIR) / ".." / "shared" / "data" / "euroc_v101_first30";
  if (!fs::exists(data)) GTEST_SKIP() << "../shared/data not present";
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_still";
  fs::remove_all(dir);
  ASSERT_EQ(RunTenax("slam --dataset euroc:" + data.string() + " --out " + dir.string()), 0);
  const nlohmann::json m = nlohmann::json::parse(ReadText(dir / "metrics.json"));
  EXPECT_EQ(m["frames_localized"], 0);
  EXPECT_EQ(m["never_initialised_reason"].get<std::string>().rfind("waiting for parallax", 0), 0u) << m.dump(1);
  EXPECT_EQ(m["frames_orientation_only"], 30);
  ASSERT_TRUE(m["ate_rmse_m"].is_number()) << m.dump(1);
  EXPECT_LT(m["ate_rmse_m"].get<double>(), 0.005);
  EXPECT_LT(m["rotation_rmse_deg"].get<double>(), 0.5);
  std::ifstream trajectory(dir / "trajectory.txt");
  int poses = 0;
  for (std::string line; std::getline(trajectory, line);) poses += !line.empty() && line[0] != '#';
  EXPECT_EQ(poses, 30);
}

// A short simulator recording tracked in each mode: same trajectory, the files every run writes.
TEST(Cli, SlamModesGiveTheSameTrajectoryAndWriteTheirOutputs) {
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_slam";
  fs::remove_all(dir);
  ASSERT_EQ(RunTenax("simulate --seconds 6 --width 320 --height 240 --no-depth --seed 3 --out " + (dir / "rec").string()), 0);
  std::string first, first_constraints;
  for (const char* mode : {"serial", "pfb", "pmc"}) {
    const fs::path out = dir / mode;
    ASSERT_EQ(RunTenax(std::string("slam --dataset tum:") + (dir / "rec").string() + " --mode " + mode + " --out " + out.string()),
              0);
    for (const char* f : {"metrics.json", "events.jsonl", "trajectory.txt", "keyframes.txt", "constraints.jsonl",
                          "plots/top_view.png"}) {
      EXPECT_TRUE(fs::exists(out / f)) << mode << ": " << f;
    }
    const std::string metrics = ReadText(out / "metrics.json");
    EXPECT_NE(metrics.find(std::string("\"mode\": \"") + mode + "\""), std::string::npos) << metrics;
    EXPECT_NE(metrics.find("\"constraints_sequential_verified\""), std::string::npos);
    const std::string trajectory = ReadText(out / "trajectory.txt");
    EXPECT_GT(trajectory.size(), 1000u);
    if (first.empty()) first = trajectory;
    EXPECT_EQ(trajectory, first) << mode;
    // The same constraints, up to the time each took to build.
    const std::string constraints =
        std::regex_replace(ReadText(out / "constraints.jsonl"), std::regex("\"build_ms\":[-0-9.e+]+"), "");
    EXPECT_NE(constraints.find("\"kind\":\"sequential\""), std::string::npos);
    if (first_constraints.empty()) first_constraints = constraints;
    EXPECT_EQ(constraints, first_constraints) << mode;
  }
  // The local-map search can be turned off (the session-10 front-end: KLT tracks only).
  EXPECT_NE(ReadText(dir / "serial" / "metrics.json").find("\"points_refound\""), std::string::npos);
  ASSERT_EQ(RunTenax("slam --dataset tum:" + (dir / "rec").string() + " --local-map-search off --out " +
                     (dir / "no_search").string()),
            0);
  EXPECT_NE(ReadText(dir / "no_search" / "metrics.json").find("\"points_refound\": 0,"), std::string::npos);
  EXPECT_EQ(RunTenax("slam --dataset tum:" + (dir / "rec").string() + " --local-map-search maybe --out " +
                     (dir / "x").string()),
            2);
  EXPECT_EQ(RunTenax("slam --dataset tum:" + (dir / "rec").string() + " --mode fast --out " + (dir / "x").string()), 2);
  EXPECT_EQ(RunTenax("slam --dataset tum:" + (dir / "rec").string() + " --vocabulary /nonexistent.tnxv --out " +
                     (dir / "x").string()),
            1);
}

TEST(Cli, VocabularyBuildWritesAVocabularyThatSlamLoads) {
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_vocabulary";
  fs::remove_all(dir);
  ASSERT_EQ(RunTenax("simulate --seconds 3 --width 320 --height 240 --no-depth --out " + (dir / "rec").string()), 0);
  ASSERT_EQ(RunTenax("vocabulary build --images " + (dir / "rec" / "rgb").string() + " --every 3 --branching 4 --levels 3 --out " +
                     (dir / "v.tnxv").string()),
            0);
  EXPECT_TRUE(fs::exists(dir / "v.tnxv"));
  EXPECT_EQ(RunTenax("slam --dataset tum:" + (dir / "rec").string() + " --vocabulary " + (dir / "v.tnxv").string() +
                     " --out " + (dir / "slam").string()),
            0);
  EXPECT_EQ(RunTenax("vocabulary build --out " + (dir / "w.tnxv").string()), 1);  // nothing to train on
  EXPECT_EQ(RunTenax("vocabulary build --images /nonexistent --out " + (dir / "w.tnxv").string()), 1);
}

}  // namespace

double MetricOf(const std::string& metrics, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(metrics, m, std::regex("\"" + key + "\": ([-0-9.e+]+)"))) return -1e300;
  return std::stod(m[1]);
}

// A kidnap back to the start: with submaps a new one starts at the loss and merges with the first
// when the start is recognised; without, the one map relocalises. Same input, same output.
TEST(Cli, SlamStartsASubmapAtAKidnapAndMergesItOrRelocalisesWithout) {
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_submaps";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "kidnap.yaml") << "faults:\n  - {type: kidnap, at: 8.0, to: spawn}\n";
  ASSERT_EQ(RunTenax("simulate --seconds 16 --width 320 --height 240 --no-depth --seed 3 --faults " +
                     (dir / "kidnap.yaml").string() + " --out " + (dir / "rec").string()),
            0);
  const std::string dataset = " --dataset tum:" + (dir / "rec").string();
  ASSERT_EQ(RunTenax("slam" + dataset + " --submaps on --out " + (dir / "on").string()), 0);
  const std::string on = ReadText(dir / "on" / "metrics.json");
  EXPECT_GE(MetricOf(on, "tracking_lost_count"), 1) << on;
  EXPECT_GE(MetricOf(on, "submaps_created"), 2) << on;
  EXPECT_GE(MetricOf(on, "submaps_merged"), 1) << on;
  EXPECT_EQ(MetricOf(on, "submaps_final"), 1) << on;
  EXPECT_GE(MetricOf(on, "mapping_availability"), 0.95) << on;
  EXPECT_LT(MetricOf(on, "ate_percent_of_path"), 2.0) << on;
  EXPECT_GE(MetricOf(on, "points_fused"), 10) << on;  // the start's points, seen again from the new submap
  // The recording's options.yaml gives the camera's mount, so the ground motion prior is on.
  EXPECT_NE(on.find("\"ground_motion_prior\": true"), std::string::npos) << on;
  const std::string events = ReadText(dir / "on" / "events.jsonl");
  for (const char* type : {"\"tracking_lost\"", "\"submap_created\"", "\"submaps_merged\""}) {
    EXPECT_NE(events.find(type), std::string::npos) << type;
  }
  for (const char* f : {"trajectory_front_end.txt", "map_points.ply", "plots/error_over_time.png"}) {
    EXPECT_TRUE(fs::exists(dir / "on" / f)) << f;
  }
  ASSERT_EQ(RunTenax("slam" + dataset + " --submaps on --out " + (dir / "again").string()), 0);
  EXPECT_EQ(ReadText(dir / "again" / "trajectory.txt"), ReadText(dir / "on" / "trajectory.txt"));

  ASSERT_EQ(RunTenax("slam" + dataset + " --submaps off --out " + (dir / "off").string()), 0);
  const std::string off = ReadText(dir / "off" / "metrics.json");
  EXPECT_EQ(MetricOf(off, "submaps_created"), 1) << off;
  EXPECT_GE(MetricOf(off, "relocalizations"), 1) << off;
  EXPECT_NE(ReadText(dir / "off" / "events.jsonl").find("\"relocalized\""), std::string::npos);
  EXPECT_EQ(RunTenax("slam" + dataset + " --loop-robustness magic --out " + (dir / "x").string()), 2);
}

// The map a run saves relocalises independent images of the same place (the run's own frames,
// every 8th, as a separate dataset), `simulate --queries` renders query sets with their true
// poses, and a broken map file is a clear failure.
TEST(Cli, SavedMapRelocalisesImagesAndBadMapsFail) {
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_relocalize";
  fs::remove_all(dir);
  fs::create_directories(dir);
  ASSERT_EQ(
      RunTenax("simulate --seconds 16 --width 320 --height 240 --no-depth --seed 3 --out " + (dir / "rec").string()),
      0);
  ASSERT_EQ(RunTenax("slam --dataset tum:" + (dir / "rec").string() + " --save-map " + (dir / "map.tnx").string() +
                     " --out " + (dir / "slam").string()),
            0);
  ASSERT_TRUE(fs::exists(dir / "map.tnx"));
  const std::string slam = ReadText(dir / "slam" / "metrics.json");
  EXPECT_GE(MetricOf(slam, "map_keyframes"), 10) << slam;
  EXPECT_GE(MetricOf(slam, "completeness_evaluations"), 1) << slam;
  // The recording's options.yaml gives the mount: the floor's motion measures keyframe baselines.
  EXPECT_GE(MetricOf(slam, "floor_pairs_measured"), 1) << slam;
  for (const char* f : {"plots/completeness_grid.png", "plots/density_windows.png", "plots/grid_score.png"}) {
    EXPECT_TRUE(fs::exists(dir / "slam" / f)) << f;
  }
  // The run's own frames as queries: a separate dataset of every 8th frame.
  fs::create_directories(dir / "self");
  fs::create_symlink(dir / "rec" / "rgb", dir / "self" / "rgb");
  fs::copy_file(dir / "rec" / "camera.yaml", dir / "self" / "camera.yaml");
  fs::copy_file(dir / "rec" / "groundtruth.txt", dir / "self" / "groundtruth.txt");
  {
    std::ifstream in(dir / "rec" / "rgb.txt");
    std::ofstream out(dir / "self" / "rgb.txt");
    std::string line;
    for (int i = 0; std::getline(in, line); ++i) {
      if (line.empty() || line[0] == '#' || i % 8 == 0) out << line << "\n";
    }
  }
  // Without options.yaml the camera's mount is unknown: the ground motion prior cannot be asked for.
  EXPECT_EQ(RunTenax("slam --dataset tum:" + (dir / "self").string() + " --ground-motion-prior on --out " +
                     (dir / "no_mount").string()),
            1);
  EXPECT_EQ(RunTenax("slam --dataset tum:" + (dir / "self").string() + " --floor-scale on --out " +
                     (dir / "no_mount_floor").string()),
            1);
  ASSERT_EQ(RunTenax("relocalize --map " + (dir / "map.tnx").string() + " --dataset tum:" + (dir / "self").string() +
                     " --diagnose --out " + (dir / "reloc").string()),
            0);
  const std::string reloc = ReadText(dir / "reloc" / "metrics.json");
  EXPECT_GE(MetricOf(reloc, "queries"), 25) << reloc;
  EXPECT_GE(MetricOf(reloc, "success_rate"), 0.7) << reloc;
  EXPECT_GE(MetricOf(reloc, "strict_success_rate"), 0.5) << reloc;
  // Every frame of the run is near its own keyframes; place recognition proposes them, and
  // verification against them alone (--diagnose) locates the frames too.
  EXPECT_GE(MetricOf(reloc, "near_queries"), 25) << reloc;
  EXPECT_GE(MetricOf(reloc, "near_retrieval_rate"), 0.7) << reloc;
  EXPECT_GE(MetricOf(reloc, "near_verified_rate"), 0.7) << reloc;
  // The robot's keyframes turn about one axis and stay level: the ground-robot prior is used, and
  // the camera's estimated pitch is the simulated one (17° down).
  const nlohmann::json reloc_json = nlohmann::json::parse(reloc);
  EXPECT_TRUE(reloc_json["ground_robot_prior"].get<bool>()) << reloc;
  EXPECT_NEAR(std::asin(-reloc_json["camera_up"]["up_C"][2].get<double>()) * 180 / M_PI, 17.0, 1.5) << reloc;
  for (const char* f : {"relocalization.jsonl", "trajectory.txt", "events.jsonl", "plots/queries.png"}) {
    EXPECT_TRUE(fs::exists(dir / "reloc" / f)) << f;
  }
  // The precision settings keep the map's own frames: their poses rest on more than the floor.
  ASSERT_EQ(RunTenax("relocalize --map " + (dir / "map.tnx").string() + " --dataset tum:" + (dir / "self").string() +
                     " --min-off-plane-inliers 4 --projection-rounds 2 --out " + (dir / "reloc_precise").string()),
            0);
  const std::string precise = ReadText(dir / "reloc_precise" / "metrics.json");
  EXPECT_EQ(MetricOf(precise, "min_off_plane_inliers"), 4) << precise;
  EXPECT_EQ(MetricOf(precise, "projection_rounds"), 2) << precise;
  EXPECT_GE(MetricOf(precise, "success_rate"), 0.6) << precise;
  EXPECT_GE(MetricOf(precise, "precision"), MetricOf(reloc, "precision") - 0.05) << precise;
  // Rendered queries: N images with their poses.
  ASSERT_EQ(RunTenax("simulate --queries 12 --width 320 --height 240 --seed 4 --out " + (dir / "q").string()), 0);
  std::ifstream gt(dir / "q" / "groundtruth.txt");
  int poses = 0;
  for (std::string line; std::getline(gt, line);) poses += !line.empty() && line[0] != '#';
  EXPECT_EQ(poses, 12);
  ASSERT_EQ(RunTenax("relocalize --map " + (dir / "map.tnx").string() + " --dataset tum:" + (dir / "q").string() +
                     " --out " + (dir / "reloc_q").string()),
            0);
  EXPECT_EQ(MetricOf(ReadText(dir / "reloc_q" / "metrics.json"), "queries"), 12);
  ASSERT_EQ(RunTenax("relocalize --map " + (dir / "map.tnx").string() + " --dataset tum:" + (dir / "q").string() +
                     " --ground-robot-prior off --out " + (dir / "reloc_6dof").string()),
            0);
  EXPECT_FALSE(nlohmann::json::parse(ReadText(dir / "reloc_6dof" / "metrics.json"))["ground_robot_prior"].get<bool>());
  // A truncated map and a missing one fail with exit code 1.
  {
    std::ifstream in(dir / "map.tnx", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir / "cut.tnx", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  EXPECT_EQ(RunTenax("relocalize --map " + (dir / "cut.tnx").string() + " --dataset tum:" + (dir / "q").string() +
                     " --out " + (dir / "x").string()),
            1);
  EXPECT_EQ(RunTenax("relocalize --map " + (dir / "none.tnx").string() + " --dataset tum:" + (dir / "q").string() +
                     " --out " + (dir / "x").string()),
            1);
}

// The whole system for half a simulated minute: the controller drove, the VLM mapped, the
// termination condition followed the graph, a map was saved and relocalised in, the report was
// written — and the same seed gives the same run.
TEST(Cli, ExploreRunsEveryModuleAndIsDeterministic) {
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_explore";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string args = "explore --seconds 30 --width 320 --height 240 --queries 8 --seed 2 --out ";
  ASSERT_EQ(RunTenax(args + (dir / "a").string()), 0);
  const std::string m = ReadText(dir / "a" / "metrics.json");
  EXPECT_NE(m.find("\"terminated_by\": \"time\""), std::string::npos) << m;
  EXPECT_NEAR(MetricOf(m, "sim_seconds"), 30.0, 0.2) << m;
  EXPECT_GE(MetricOf(m, "control_frames"), 440) << m;  // the controller, every frame
  EXPECT_GE(MetricOf(m, "frames"), 440) << m;          // the VLM, every frame (lock-step)
  EXPECT_EQ(MetricOf(m, "frames_dropped_vlm"), 0) << m;
  EXPECT_GE(MetricOf(m, "keyframes"), 10) << m;
  EXPECT_GE(MetricOf(m, "completeness_evaluations"), 1) << m;  // the termination condition
  EXPECT_GT(MetricOf(m, "distance_m"), 1.0) << m;
  EXPECT_GT(MetricOf(m, "coverage_seen"), 0.1) << m;
  EXPECT_EQ(MetricOf(m, "collisions"), 0) << m;
  EXPECT_EQ(MetricOf(m, "reloc_queries"), 8) << m;
  EXPECT_GE(MetricOf(m, "mapping_availability"), 0.9) << m;
  for (const char* f :
       {"map.tnx", "trajectory.txt", "trajectory_true.txt", "events.jsonl", "report.html", "plots/topdown.png",
        "plots/coverage.png", "plots/completeness_grid.png", "plots/error_over_time.png", "relocalization/metrics.json",
        "queries/groundtruth.txt", "map_grade/plots/queries_on_grid.png"}) {
    EXPECT_TRUE(fs::exists(dir / "a" / f)) << f;
  }
  const std::string events = ReadText(dir / "a" / "events.jsonl");
  for (const char* type : {"\"run_start\"", "\"initialized\"", "\"termination\"", "\"map_saved\"", "\"run_end\""}) {
    EXPECT_NE(events.find(type), std::string::npos) << type;
  }
  EXPECT_NE(ReadText(dir / "a" / "report.html").find("data:image/png;base64,"), std::string::npos);
  // The saved map graded again by the termination condition, replayed.
  ASSERT_EQ(RunTenax("map grade --map " + (dir / "a" / "map.tnx").string() + " --out " + (dir / "grade").string()), 0);
  const std::string g = ReadText(dir / "grade" / "metrics.json");
  EXPECT_GE(MetricOf(g, "keyframes"), 10) << g;
  EXPECT_LE(MetricOf(g, "graded_keyframes"), MetricOf(g, "keyframes")) << g;
  EXPECT_GE(MetricOf(g, "completeness_cells_scored"), 1) << g;
  EXPECT_TRUE(fs::exists(dir / "grade" / "plots" / "completeness_grid.png"));
  // Its queries counted by the completeness of their cells: every one of the 8, once.
  EXPECT_NE(m.find("\"reloc_by_cell\""), std::string::npos) << m;
  ASSERT_EQ(RunTenax("map grade --map " + (dir / "a" / "map.tnx").string() + " --cell-margin 0.25 --relocalization " +
                     (dir / "a" / "relocalization").string() + " --out " + (dir / "grade3").string()),
            0);
  const std::string g3 = ReadText(dir / "grade3" / "metrics.json");
  EXPECT_DOUBLE_EQ(MetricOf(g3, "completeness_cell_margin"), 0.25) << g3;
  int counted = 0;
  for (const char* kind : {"complete", "low", "unscored"}) {
    const size_t at = g3.find("\"" + std::string(kind) + "\"");
    ASSERT_NE(at, std::string::npos) << kind;
    counted += static_cast<int>(MetricOf(g3.substr(at), "queries"));
  }
  EXPECT_EQ(counted, 8) << g3;
  EXPECT_EQ(RunTenax("map grade --map " + (dir / "none.tnx").string() + " --out " + (dir / "grade2").string()), 1);
  EXPECT_EQ(RunTenax("map grade --map " + (dir / "a" / "map.tnx").string() + " --heading-samples some --out " +
                     (dir / "grade2").string()),
            2);
  // The same seed, recorded this time: the same run, and its recording replays the VLM's part of
  // it with the masks the run's segmenter made.
  ASSERT_EQ(RunTenax(args + (dir / "b").string() + " --record " + (dir / "rec").string()), 0);
  EXPECT_EQ(ReadText(dir / "b" / "trajectory.txt"), ReadText(dir / "a" / "trajectory.txt"));
  EXPECT_EQ(ReadText(dir / "b" / "trajectory_true.txt"), ReadText(dir / "a" / "trajectory_true.txt"));
  ASSERT_EQ(RunTenax("slam --dataset tum:" + (dir / "rec").string() + " --mode pmc --ground-masks cnn --out " +
                     (dir / "replay").string()),
            0);
  EXPECT_EQ(ReadText(dir / "replay" / "trajectory.txt"), ReadText(dir / "a" / "trajectory.txt"));
  EXPECT_NE(ReadText(dir / "replay" / "metrics.json").find("\"ground_masks\": \"cnn\""), std::string::npos);
  EXPECT_EQ(RunTenax("slam --dataset tum:" + (dir / "rec").string() + " --ground-masks nonsense --out " +
                     (dir / "x").string()),
            1);
  EXPECT_EQ(RunTenax("explore --seconds 0 --out " + (dir / "x").string()), 2);
}

// --realtime paces the simulator by the wall clock: the run takes about as long as it simulates,
// and every frame reaches the controller, whether the VLM took it or dropped it.
TEST(Cli, ExploreInRealtimeKeepsPaceAndCountsDroppedFrames) {
  const fs::path dir = fs::temp_directory_path() / "tenax_cli_explore_realtime";
  fs::remove_all(dir);
  ASSERT_EQ(RunTenax("explore --seconds 6 --realtime --width 320 --height 240 --queries 0 --out " + dir.string()), 0);
  const std::string m = ReadText(dir / "metrics.json");
  EXPECT_NE(m.find("\"realtime\": true"), std::string::npos) << m;
  EXPECT_GE(MetricOf(m, "wall_seconds"), 5.0) << m;
  EXPECT_GE(MetricOf(m, "frames_dropped_vlm"), 0) << m;
  EXPECT_GE(MetricOf(m, "control_frames"), 85) << m;  // 6 s at 15 fps: the controller saw every frame
}
