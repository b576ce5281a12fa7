// tenax slam: the VLM front-end over a dataset, with trajectory, events, plots and metrics.

#include <filesystem>
#include <memory>
#include <optional>

#include "commands.h"
#include "completeness_args.h"
#include "fault_tolerance_args.h"
#include "tenax/explore/slam_runner.h"
#include "tenax/io/frame_source.h"

namespace tenax::app {

void AddSlamCommand(CLI::App& app, Action* action) {
  struct Args {
    std::string dataset, camera, mode = "serial", out, vocabulary = "models/orb_vocabulary.tnxv";
    std::string submaps = "on", loops = "switchable", save_map, local_map_search = "on", ground_prior = "auto",
                ba_ground_lengths = "on", floor_scale = "auto", ground_masks = "dataset", ground_classes;
    CompletenessFlags completeness;
    double camera_height = -1.0, false_loops = 0.0;
    std::optional<double> camera_forward, camera_pitch;
    int max_features = 0, threads = 0, triangulation_neighbours = -1;
    int merge_off_plane_points = BackEndOptions{}.merge_min_off_plane_points;
    int merge_hold_keyframes = BackEndOptions{}.merge_hold_keyframes;
    int merge_hold_confirmations = BackEndOptions{}.merge_hold_confirmations;
    int merge_local_map_keyframes = BackEndOptions{}.merge_local_map_keyframes;
    FaultToleranceFlags fault_tolerance;
    double merge_plane_band = BackEndOptions{}.merge_plane_band;
    int loop_local_map_keyframes = FrontEndOptions{}.loop_local_map_keyframes;
    std::string metric_loop_scale = BackEndOptions{}.metric_loops_unit_scale ? "one" : "measured";
    uint64_t seed = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("slam", "Monocular visual localization and mapping over a dataset");
  cmd->add_option("--dataset", a->dataset, "tum:DIR, euroc:DIR, kitti:DIR, images:DIR, video:FILE, or a DIR with FORMAT")
      ->required();
  cmd->add_option("--camera", a->camera, "calibration file (default: found in the dataset folder)");
  cmd->add_option("--mode", a->mode,
                  "serial (one thread), pfb (front-end and back-end threads) or pmc (pfb + constraints in parallel)")
      ->check(CLI::IsMember({"serial", "pfb", "pmc"}))
      ->capture_default_str();
  cmd->add_option("--camera-height", a->camera_height,
                  "camera height above a flat floor, metres, to make the map metric (needs ground masks; default: "
                  "the recording's options.yaml if any, else unknown)");
  cmd->add_option("--camera-forward", a->camera_forward,
                  "metres the optical centre sits ahead of a ground robot's wheel axle (default: the recording's "
                  "options.yaml if any)");
  cmd->add_option("--camera-pitch", a->camera_pitch,
                  "degrees the optical axis points below the horizontal on a ground robot (default: the recording's "
                  "options.yaml if any)");
  cmd->add_option("--ground-motion-prior", a->ground_prior,
                  "the ground robot's motion prior (no tilt, no rise, no sideways slide; docs/VLM.md, step 4): on, "
                  "off, or auto (on when the camera's height, forward offset and pitch are known)")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  cmd->add_option("--ba-ground-lengths", a->ba_ground_lengths,
                  "with the prior and the floor's scale, the local bundle adjustment ties each keyframe's rise and "
                  "sideways slide to the one before it too, not only its tilt (docs/VLM.md, step 4)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--floor-scale", a->floor_scale,
                  "the metric scale from the floor's image motion between keyframes (docs/VLM.md, step 9): on, off, "
                  "or auto (on when the camera's height, forward offset and pitch are known); without it, from "
                  "the floor points alone")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  cmd->add_option("--ground-masks", a->ground_masks,
                  "the floor masks for the metric scale: dataset (the recording's own), or a segmenter run on "
                  "every frame: classical, cnn (the shipped model) or onnx:FILE")
      ->capture_default_str();
  cmd->add_option("--ground-classes", a->ground_classes,
                  "with onnx:FILE, the output classes that are ground (e.g. 3,4)");
  cmd->add_option("--vocabulary", a->vocabulary, "bag-of-words vocabulary for layer 2 and place recognition, or 'none'")
      ->capture_default_str();
  cmd->add_option("--threads", a->threads,
                  "pmc: threads for the parallel constraints and BA (default: the machine's cores - 1)");
  cmd->add_option("--max-features", a->max_features, "ORB features per keyframe at 640x480 (default 1000)");
  cmd->add_option("--triangulation-neighbours", a->triangulation_neighbours,
                  "covisible keyframes each keyframe also triangulates new points with (epipolar search, a third "
                  "keyframe to confirm; default 0: points from KLT tracks only; 5 was measured)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option(
         "--submaps", a->submaps,
         "on: a new submap at each tracking loss, merged on recognised places; off: one map, relocalisation only")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--local-map-search", a->local_map_search,
                  "on: at each keyframe the local map's untracked points are searched by projection (found again); "
                  "off: KLT tracks only")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->add_option("--loop-robustness", a->loops, "loop edges in the pose graph: switchable, cauchy or none")
      ->check(CLI::IsMember({"switchable", "cauchy", "none"}))
      ->capture_default_str();
  cmd->add_option("--metric-loop-scale", a->metric_loop_scale,
                  "a loop between two metric keyframes: scale ratio one (the floor scales both), or the ratio the "
                  "constraint measured from its points' depths")
      ->check(CLI::IsMember({"one", "measured"}))
      ->capture_default_str();
  cmd->add_option("--merge-hold-keyframes", a->merge_hold_keyframes,
                  "keyframes a ready merge waits while loop candidates keep coming; it happens only if its alignment "
                  "still leads then (0: merge as soon as ready)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--merge-hold-confirmations", a->merge_hold_confirmations,
                  "keyframes that must support a held merge's alignment after its hold began (0: no such test)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--loop-local-map-keyframes", a->loop_local_map_keyframes,
                  "a loop candidate of another map is verified against its local map: the points of its map's "
                  "keyframes within this many ids of it (0: its own points only)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--merge-local-map-keyframes", a->merge_local_map_keyframes,
                  "a merge candidate is verified again against the older keyframe's local map (its submap's "
                  "keyframes within this many ids), whose matches off the floor count for the off-plane test "
                  "(0: the loop's own matches only)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--merge-plane-band", a->merge_plane_band,
                  "how far from the plane that holds most of a loop's matched points, as a fraction of their "
                  "median depth, a point must lie to count as off the plane")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--merge-off-plane-points", a->merge_off_plane_points,
                  "matched points off their dominant plane (the floor) that one of two submaps' agreeing loops "
                  "must have before they merge, unless the loops come from two visits: a periodic floor fits a "
                  "shifted pose as well as the true one (0: no such test)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--plant-false-loops", a->false_loops,
                  "robustness experiment: plant wrong loop constraints as this fraction of all loops (0 to 0.9)")
      ->check(CLI::Range(0.0, 0.9));
  cmd->add_option("--seed", a->seed, "seed of the planted false loops")->capture_default_str();
  cmd->add_option("--save-map", a->save_map, "save the final map there (map.tnx format)");
  AddCompletenessFlags(cmd, &a->completeness);
  AddFaultToleranceFlags(cmd, &a->fault_tolerance);
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->callback([=] {
    *action = [=]() -> int {
      auto source = OpenDatasetArgs(a->dataset, a->camera);
      if (!source) return Fail(source.error().message);
      SlamOptions o;
      o.front_end.mode = *ParseExecutionMode(a->mode);
      o.vocabulary = a->vocabulary == "none" ? "" : a->vocabulary;
      o.front_end.mapping_threads = a->threads;
      o.dataset_name = a->dataset;
      o.submaps = a->submaps == "on";
      o.front_end.search_local_map = a->local_map_search == "on";
      o.back_end.graph.loops = *ParseLoopRobustness(a->loops);
      o.back_end.merge_min_off_plane_points = a->merge_off_plane_points;
      o.back_end.merge_hold_keyframes = a->merge_hold_keyframes;
      o.back_end.merge_hold_confirmations = a->merge_hold_confirmations;
      o.back_end.merge_local_map_keyframes = a->merge_local_map_keyframes;
      ApplyFaultToleranceFlags(a->fault_tolerance, &o.front_end, &o.back_end);
      o.back_end.merge_plane_band = a->merge_plane_band;
      o.front_end.loop_local_map_keyframes = a->loop_local_map_keyframes;
      o.back_end.metric_loops_unit_scale = a->metric_loop_scale == "one";
      o.false_loop_fraction = a->false_loops;
      o.false_loop_seed = a->seed;
      if (a->max_features > 0) o.front_end.features.max_features = a->max_features;
      if (a->triangulation_neighbours >= 0) o.front_end.triangulation_neighbours = a->triangulation_neighbours;
      o.save_map = a->save_map;
      o.ground_masks = a->ground_masks;
      if (o.ground_masks == "oracle") {
        return Fail("--ground-masks oracle: the dataset's own masks are --ground-masks dataset");
      }
      if (!a->ground_classes.empty()) {
        if (const auto error = ParseGroundClasses(a->ground_classes, &o.segmenter.cnn.ground_classes)) {
          return Fail(*error);
        }
      }
      ApplyCompletenessFlags(a->completeness, &o.completeness);
      // The camera's mount: the flags over the recording's options.yaml.
      CameraMount mount = RecordedCameraMount(DatasetLocation(a->dataset)).value_or(CameraMount{});
      if (a->camera_height >= 0) mount.height_m = a->camera_height;
      const bool recorded_pose = mount.has_pose;
      if (a->camera_forward) mount.forward_m = *a->camera_forward;
      if (a->camera_pitch) mount.pitch_deg = *a->camera_pitch;
      mount.has_pose = (recorded_pose || a->camera_forward) && (recorded_pose || a->camera_pitch);
      const bool mount_known = mount.height_m > 0 && mount.has_pose;
      if (a->ground_prior == "on" && !mount_known) {
        return Fail(
            "--ground-motion-prior on needs the camera's place on the robot: --camera-height, "
            "--camera-forward and --camera-pitch (or a recording's options.yaml)");
      }
      if (a->floor_scale == "on" && !mount_known) {
        return Fail(
            "--floor-scale on needs the camera's place on the robot: --camera-height, --camera-forward and "
            "--camera-pitch, or a recording whose options.yaml gives them");
      }
      ApplyCameraMount(mount, a->ground_prior != "off", a->floor_scale != "off", &o.front_end);
      o.front_end.ba_ground_lengths = a->ba_ground_lengths == "on";
      if (const std::string why = o.front_end.ground_motion.Check();
          o.front_end.ground_motion.enabled && !why.empty()) {
        return Fail("the camera's mount: " + why);
      }
      auto m = RunSlam(**source, o, a->out);
      if (!m) return Fail(m.error().message);
      return 0;
    };
  });
}

}  // namespace tenax::app
