#pragma once
// `tenax relocalize`: kidnapped relocalisation of every frame of a dataset (independent images,
// no prior) in a saved map, scored against the frames' ground truth.
//
//   RelocalizationRunOptions o;  o.map = "out/map.tnx";
//   Result<nlohmann::json> m = RunRelocalization(source, o, "out/reloc");
//
// A located query is scored in the world by placing its submap there with a Sim(3) alignment to
// the saved ground-truth poses of the submap's keyframes nearest to the estimate: the error is the relocalisation's,
// not the map's drift elsewhere (a wrong place stays wrong: its neighbours are elsewhere). success_rate_global places
// each submap with all its keyframes instead (a robot using the map as it is). A query located in a submap without
// ground truth counts as localised but cannot be scored. Outputs: relocalization.jsonl (per query: localised or why
// not, submap, keyframe, inliers, position and rotation errors, whether it is near the map),
// trajectory.txt (the localised queries in the world frame, TUM), events.jsonl, plots/queries.png
// (queries over the map's keyframes: green success, orange localised but off, red failed) and
// metrics.json: queries, localized, localized_rate, success_rate (position error < 0.5 m, over
// all queries: the paper's measure), strict_success_rate (< 0.1 m and < 5°), and the same over
// the queries "near" the map (within near_distance_m and near_angle_deg of a keyframe's true
// pose), near_retrieval_rate (near queries for which place recognition proposed a near
// keyframe), ms_mean / ms_median per query.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tenax/common/result.h"
#include "tenax/io/frame_source.h"
#include "tenax/vlm/relocalizer.h"

namespace tenax {

struct RelocalizationRunOptions {
  std::filesystem::path map;
  std::string vocabulary = "models/orb_vocabulary.tnxv";
  RelocalizerOptions relocalizer;
  double success_m = 0.5;  // the paper's success: position error below this
  double strict_m = 0.1, strict_deg = 5.0;
  double near_distance_m = 1.0, near_angle_deg = 30.0;
  // The located submap placed by its keyframes nearest to the estimate: at least this many, and
  // more until their true positions spread local_spread_m (standard deviation along their
  // principal axis: keyframes of a turn on the spot do not fix a scale).
  int local_keyframes = 20;
  double local_spread_m = 0.3;
  // Diagnosis of the near queries' failures: each is also verified against its nearest keyframes
  // (by ground truth, up to relocalizer.candidates) instead of place recognition's proposals;
  // metrics add near_verified_rate (the share verification alone located within success_m).
  bool diagnose_near = false;
  bool progress = true;
  std::string dataset_name;
};

Result<nlohmann::json> RunRelocalization(FrameSource& queries, const RelocalizationRunOptions& options,
                                         const std::filesystem::path& out);

}  // namespace tenax
