// tenax relocalize: kidnapped relocalisation of a dataset's frames in a saved map.

#include <filesystem>
#include <memory>

#include "commands.h"
#include "tenax/explore/relocalization_runner.h"
#include "tenax/io/frame_source.h"

namespace tenax::app {

void AddRelocalizeCommand(CLI::App& app, Action* action) {
  struct Args {
    std::string map, dataset, camera, out, vocabulary = "models/orb_vocabulary.tnxv";
    int candidates = 10;
    int max_features = RelocalizerOptions{}.features.max_features;
    bool diagnose = false;
    std::string ground_robot_prior = "auto";
    int min_inliers = RelocalizerOptions{}.planar_min_inliers;
    int min_off_plane = RelocalizerOptions{}.min_off_plane_inliers;
    int prefer_off_plane = RelocalizerOptions{}.prefer_off_plane_inliers;
    int projection_rounds = RelocalizerOptions{}.constraints.projection_rounds;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("relocalize", "Locate independent images (no prior) in a saved map");
  cmd->add_option("--map", a->map, "a map saved by tenax slam --save-map or tenax explore (map.tnx)")->required();
  cmd->add_option("--dataset", a->dataset,
                  "the query images: tum:DIR (e.g. from tenax simulate --queries), images:DIR, ...")
      ->required();
  cmd->add_option("--camera", a->camera, "calibration file (default: found in the dataset folder)");
  cmd->add_option("--vocabulary", a->vocabulary, "the vocabulary the map was built with")->capture_default_str();
  cmd->add_option("--candidates", a->candidates, "keyframes place recognition proposes per query")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-features", a->max_features, "ORB features detected in each query (at 640 x 480)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--ground-robot-prior", a->ground_robot_prior,
                  "auto: when the map's keyframes moved as a ground robot does, verify candidates over heading and "
                  "floor position (two-point RANSAC) and require level poses; off: the general 6-DoF verification")
      ->check(CLI::IsMember({"auto", "off"}))
      ->capture_default_str();
  cmd->add_option("--min-inliers", a->min_inliers,
                  "inliers a candidate's pose needs under the ground-robot prior (fewer: more queries located, more "
                  "of them wrong)")
      ->check(CLI::Range(4, 1000))
      ->capture_default_str();
  cmd->add_option("--min-off-plane-inliers", a->min_off_plane,
                  "inliers a pose needs off the plane that holds most of its inliers (0: off); refuses poses resting "
                  "on one periodic floor or wall alone, at the cost of right poses that do too")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--prefer-off-plane-inliers", a->prefer_off_plane,
                  "when some candidate's pose has this many inliers off its dominant plane, candidates with fewer "
                  "neither win nor make it ambiguous (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--projection-rounds", a->projection_rounds,
                  "rounds of matching the map's points by projection after a candidate's seed pose (each further one "
                  "with the refined pose, in a 4-px window)")
      ->check(CLI::Range(1, 5))
      ->capture_default_str();
  cmd->add_flag("--diagnose", a->diagnose,
                "also verify each query near the map against its truly nearest keyframes (near_verified_rate)");
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->callback([=] {
    *action = [=]() -> int {
      auto source = OpenDatasetArgs(a->dataset, a->camera);
      if (!source) return Fail(source.error().message);
      RelocalizationRunOptions o;
      o.map = a->map;
      o.vocabulary = a->vocabulary;
      o.relocalizer.candidates = a->candidates;
      o.relocalizer.features.max_features = a->max_features;
      o.relocalizer.ground_robot_prior = a->ground_robot_prior == "auto";
      o.relocalizer.planar_min_inliers = a->min_inliers;
      o.relocalizer.min_off_plane_inliers = a->min_off_plane;
      o.relocalizer.prefer_off_plane_inliers = a->prefer_off_plane;
      o.relocalizer.constraints.projection_rounds = a->projection_rounds;
      o.dataset_name = a->dataset;
      o.diagnose_near = a->diagnose;
      auto m = RunRelocalization(**source, o, a->out);
      if (!m) return Fail(m.error().message);
      return 0;
    };
  });
}

}  // namespace tenax::app
