#pragma once
// `tenax slam`: the VLM front-end over a recorded dataset (or any FrameSource), with the outputs
// every run writes: trajectory.txt and keyframes.txt (TUM), events.jsonl (initialisation, weak
// and lost tracking with reasons, bad frames), plots/top_view.png (estimate against ground truth)
// constraints.jsonl (every sequential and loop constraint the builder tried), and metrics.json
// (frames, keyframes, fps, per-stage times, losses, keyframe layers, constraints, ATE after Sim(3)
// alignment, ATE after SE(3) alignment when the map is metric, RPE, scale error).
//
// The back-end (back_end.h) keeps the keyframes in submaps: after a loss the front-end starts a
// new map (a segment) and the back-end a new submap; verified loops between submaps merge them.
// trajectory.txt holds every localised frame in its final submap's frame (its pose relative to
// its reference keyframe, placed on that keyframe's final pose); trajectory_front_end.txt the
// front-end's poses in their segments' frames. The ATE aligns each final submap (and, for the
// "before merging" figures, each segment) of at least 10 poses on its own and pools the errors.
// With submaps off, the front-end keeps one map and only relocalises in it after a loss.
// The termination condition (termination/completeness.h) follows the graph: every keyframe the
// back-end receives counts its verified constraints for the density test, and every few keyframes
// the largest submap's keyframes are graded by the distribution test; plots/completeness_grid.png,
// density_windows.png and grid_score.png (Figs. 8, 16, 17) and completeness_* metrics.
// With save_map, the final map (keyframes with features and ground truth where known, points,
// submaps, pose graph, the vocabulary's identity) is written in the map.tnx format.

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "tenax/common/event_log.h"
#include "tenax/common/result.h"
#include "tenax/control/ground_segmenter.h"
#include "tenax/io/frame_source.h"
#include "tenax/sim/sim_options.h"
#include "tenax/termination/completeness.h"
#include "tenax/vlm/front_end.h"

namespace tenax {

struct SlamOptions {
  FrontEndOptions front_end;  // front_end.mode: serial, pfb or pmc
  // The bag-of-words vocabulary for layer 2 and place recognition (a shipped file is found from
  // the working folder, the install or the source tree); empty: none (no layer 2, no loops).
  std::string vocabulary = "models/orb_vocabulary.tnxv";
  bool progress = true;
  std::string dataset_name;  // for metrics.json
  bool submaps = true;       // false: one map, relocalisation only after a loss
  BackEndOptions back_end;
  // Robustness experiment: wrong loop constraints planted (between random keyframe pairs at
  // least 30 keyframes apart) so that they are this fraction of all loop constraints.
  double false_loop_fraction = 0.0;
  uint64_t false_loop_seed = 1;
  // The termination condition, evaluated on the graph as it grows (in a replay it cannot stop the
  // run: the metrics say when it would have).
  CompletenessOptions completeness;
  std::string save_map;  // non-empty: the final map is saved there (map.tnx format)
  // Where the floor masks for the metric scale come from: "dataset" (the recording's own, e.g. a
  // simulator's true masks; none for most real datasets) or a segmenter run on every frame
  // ("classical", "cnn", "onnx:FILE"; control/ground_segmenter.h), as on the robot. A caller's
  // SlamHooks::ground_mask takes precedence and names its source here.
  std::string ground_masks = "dataset";
  SegmenterOptions segmenter;
};

// What a caller that closes a loop around the VLM (tenax explore) adds to a run.
struct SlamHooks {
  EventLog* events = nullptr;  // the run's log, shared with the caller (else out/events.jsonl)
  // The ground mask the VLM's metric scale uses, from the frame (a segmenter's instead of the
  // recorded one); empty function: the frame's own mask.
  std::function<cv::Mat(const Frame&)> ground_mask;
  // After every frame, tracked or dropped (`result` null): true ends the run there (the frames
  // left are not read).
  std::function<bool(const Frame& frame, const TrackResult* result, const CompletenessEvaluator& completeness)>
      after_frame;
  // Wall-clock pacing: the frame source is read no faster than its timestamps, and a frame that
  // arrives while the VLM is still behind (its processing ended after the frame's time) is
  // dropped for the VLM ("frame_dropped" event, frames_dropped_vlm) but still goes to after_frame.
  bool realtime = false;
};

// Runs the front-end over every frame of `source` and writes the outputs into `out`.
Result<nlohmann::json> RunSlam(FrameSource& source, const SlamOptions& options, const std::filesystem::path& out,
                               const SlamHooks& hooks = {});

// The camera's place on the robot recorded with a simulator dataset (DIR/options.yaml, as written
// by `tenax simulate`), if there is one: its height above the floor, and (has_pose) how far ahead
// of the wheel axle it sits and how far it is pitched down.
struct CameraMount {
  double height_m = 0.0;
  bool has_pose = false;
  double forward_m = 0.0, pitch_deg = 0.0;
};
std::optional<CameraMount> RecordedCameraMount(const std::filesystem::path& dataset_dir);
// The simulated robot's camera mount.
CameraMount MountOf(const SimCameraOptions& camera);
// The mount in the front-end's options: its height (the metric scale from the floor) and, when
// its pose is known too, the ground motion prior (enabled unless `prior` is false) and the scale
// from the floor's motion (unless `floor_scale` is false).
void ApplyCameraMount(const CameraMount& mount, bool prior, bool floor_scale, FrontEndOptions* front_end);

}  // namespace tenax
