// How well does the floor's image motion give a baseline's metric length (vlm/floor_scale.h)?
// For pairs of frames of a simulator recording (masks, ground truth and options.yaml's camera
// mount), the true relative rotation and translation direction are given, optionally perturbed,
// and the estimated length is compared with the true one.
//
//   build/tenax simulate --world corridor --seconds 120 --seed 3 --no-depth --out out/walk_corridor
//   build/bench/floor_scale_bench --dataset out/walk_corridor [--gap 6] [--every 10]
//       [--rotation-noise-deg 0.2] [--direction-noise-deg 2] [--normal-noise-deg 0.5]
//       [--ground-masks dataset|classical|cnn|onnx:FILE] [--poses OUT/trajectory.txt]
//       [--refine planar|pose|none]
// With --poses the rotation and the direction come from an estimated trajectory (a tenax slam
// run's, in one submap's frame) instead of the truth: how its errors bias the lengths.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <Eigen/Geometry>
#include "bench_util.h"

#include "tenax/control/ground_segmenter.h"
#include "tenax/explore/slam_runner.h"
#include "tenax/geometry/trajectory.h"
#include "tenax/io/frame_source.h"
#include "tenax/vlm/floor_scale.h"
#include "tenax/vlm/ground_motion_prior.h"

namespace {

using tenax::bench::Quantile;

// A rotation by `deg` degrees about a random axis.
Eigen::Matrix3d RandomTurn(std::mt19937_64* rng, double deg) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized();
  return Eigen::AngleAxisd(deg * M_PI / 180.0, axis).toRotationMatrix();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"metric baseline lengths from the floor's homography, against a simulator recording's truth"};
  std::string dataset;
  int gap = 6, every = 10;
  double rotation_noise_deg = 0.0, direction_noise_deg = 0.0, normal_noise_deg = 0.0, min_true_m = 0.0;
  uint64_t seed = 1;
  std::string ground_masks = "dataset", poses, refine = "planar";
  app.add_option("--dataset", dataset, "a tenax simulate recording (TUM layout, masks, options.yaml)")->required();
  app.add_option("--gap", gap, "frames between the two views of a pair")->capture_default_str();
  app.add_option("--every", every, "a pair starts at every n-th frame")->capture_default_str();
  app.add_option("--rotation-noise-deg", rotation_noise_deg, "relative rotation given off by this (random axis)")
      ->capture_default_str();
  app.add_option("--direction-noise-deg", direction_noise_deg, "translation direction given off by this")
      ->capture_default_str();
  app.add_option("--normal-noise-deg", normal_noise_deg, "floor normal given off by this")->capture_default_str();
  app.add_option("--min-true-m", min_true_m, "pairs whose true baseline is shorter are left out")
      ->capture_default_str();
  app.add_option("--seed", seed, "of the perturbations")->capture_default_str();
  app.add_option("--ground-masks", ground_masks,
                 "the floor masks: dataset (the recording's true ones) or a segmenter's (classical, cnn, onnx:FILE)")
      ->capture_default_str();
  app.add_option("--poses", poses,
                 "a TUM trajectory (e.g. a tenax slam run's) whose relative rotations and directions are used "
                 "instead of the truth's; pairs it has no pose for are left out");
  app.add_option("--refine", refine,
                 "after the length search: planar (the default, FloorScaleOptions::planar_refine), pose (the whole "
                 "pose, refine_pose) or none (the length alone)")
      ->check(CLI::IsMember({"planar", "pose", "none"}))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::map<double, tenax::SE3> estimate;
  if (!poses.empty()) {
    auto t = tenax::ReadTumTrajectory(poses);
    if (!t) {
      std::fprintf(stderr, "%s\n", t.error().message.c_str());
      return 1;
    }
    for (const auto& p : *t) estimate[p.t] = p.T_W_X;
  }

  const auto mount = tenax::RecordedCameraMount(dataset);
  if (!mount || !mount->has_pose) {
    std::fprintf(stderr, "%s/options.yaml: no camera mount (height_m, forward_m, pitch_deg)\n", dataset.c_str());
    return 1;
  }
  tenax::GroundMotionPrior prior;
  prior.forward_m = mount->forward_m;
  prior.height_m = mount->height_m;
  prior.pitch_deg = mount->pitch_deg;
  const Eigen::Vector3d n_C_true = prior.FloorNormalInCamera();

  auto source = tenax::OpenDataset("tum:" + dataset, std::nullopt);
  if (!source) {
    std::fprintf(stderr, "%s\n", source.error().message.c_str());
    return 1;
  }
  const tenax::PinholeCamera camera = (*source)->camera();
  std::unique_ptr<tenax::GroundSegmenter> segmenter;
  if (ground_masks != "dataset") {
    auto made = tenax::MakeGroundSegmenter(ground_masks, {});
    if (!made) {
      std::fprintf(stderr, "--ground-masks %s: %s\n", ground_masks.c_str(), made.error().message.c_str());
      return 1;
    }
    segmenter = std::move(*made);
  }
  tenax::FloorScaleOptions options;
  options.planar_refine = refine == "planar";
  options.refine_pose = refine == "pose";
  struct Kept {
    tenax::SE3 T_W_C;
    std::optional<tenax::SE3> T_W_C_estimated;
    tenax::FloorView view;
  };
  std::map<int, Kept> kept;  // frames that start or end a pair
  std::mt19937_64 rng(seed);
  std::vector<double> errors, signed_errors, translation_flow, ms;
  std::map<std::string, int> failures;
  int pairs = 0;
  while (true) {
    auto next = (*source)->Next();
    if (!next) {
      std::fprintf(stderr, "%s\n", next.error().message.c_str());
      return 1;
    }
    if (!*next) break;
    const tenax::Frame& f = **next;
    if (!f.T_W_C || f.ground_mask.empty()) continue;
    const bool starts = f.index % every == 0, ends = f.index >= gap && (f.index - gap) % every == 0;
    if (!starts && !ends) continue;
    cv::Mat mask = f.ground_mask;
    if (segmenter) {
      auto m = segmenter->Segment({f.image, f.ground_mask});
      if (!m) {
        std::fprintf(stderr, "%s: %s\n", f.source_name.c_str(), m.error().message.c_str());
        return 1;
      }
      mask = *m;
    }
    std::optional<tenax::SE3> estimated;
    if (auto it = estimate.find(f.t); it != estimate.end()) estimated = it->second;
    kept[f.index] = {*f.T_W_C, estimated, tenax::PrepareFloorView(f.image, mask, options)};
    if (!ends || !kept.count(f.index - gap)) continue;
    const Kept& a = kept.at(f.index - gap);
    const Kept& b = kept.at(f.index);
    tenax::SE3 T_B_A = b.T_W_C.Inverse() * a.T_W_C;
    const double true_m = T_B_A.translation().norm();
    if (true_m < min_true_m) {
      kept.erase(f.index - gap);
      continue;
    }
    if (!poses.empty() && !(a.T_W_C_estimated && b.T_W_C_estimated)) {
      kept.erase(f.index - gap);
      continue;
    }
    ++pairs;
    const tenax::SE3 T_B_A_used = poses.empty() ? T_B_A : b.T_W_C_estimated->Inverse() * *a.T_W_C_estimated;
    Eigen::Matrix3d R = T_B_A_used.R();
    Eigen::Vector3d t = T_B_A_used.translation();
    if (rotation_noise_deg > 0) R = RandomTurn(&rng, rotation_noise_deg) * R;
    if (direction_noise_deg > 0) t = RandomTurn(&rng, direction_noise_deg) * t;
    const Eigen::Vector3d n_C =
        normal_noise_deg > 0 ? Eigen::Vector3d(RandomTurn(&rng, normal_noise_deg) * n_C_true) : n_C_true;
    const auto t0 = std::chrono::steady_clock::now();
    // The translation in an arbitrary map unit (x 7.3): only its direction is used.
    auto fit =
        tenax::EstimateFloorBaseline(a.view, b.view, camera, tenax::SE3(R, t * 7.3), n_C, mount->height_m, options);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    kept.erase(f.index - gap);
    if (!fit) {
      const std::string& m = fit.error().message;
      ++failures[m.substr(0, std::min(m.size(), m.find_first_of("0123456789")))];
      continue;
    }
    signed_errors.push_back(fit->baseline_m / true_m - 1.0);
    errors.push_back(std::abs(signed_errors.back()));
    translation_flow.push_back(fit->translation_flow_px);
  }
  int within3 = 0, within10 = 0;
  for (double e : errors) {
    within3 += e <= 0.03;
    within10 += e <= 0.10;
  }
  std::printf("%s: %d pairs (gap %d frames), %zu measured\n", dataset.c_str(), pairs, gap, errors.size());
  std::printf("  |length / true - 1|: median %.4f, p75 %.4f, p90 %.4f; within 3 %%: %d, within 10 %%: %d\n",
              Quantile(errors, 0.5), Quantile(errors, 0.75), Quantile(errors, 0.9), within3, within10);
  std::printf("  length / true - 1: p10 %+.4f, median %+.4f, p90 %+.4f\n", Quantile(signed_errors, 0.1),
              Quantile(signed_errors, 0.5), Quantile(signed_errors, 0.9));
  std::printf("  translation flow (median px) %.1f; ms per pair: median %.2f\n", Quantile(translation_flow, 0.5),
              Quantile(ms, 0.5));
  for (const auto& [why, count] : failures) std::printf("  not measured (%d): %s\n", count, why.c_str());
  return 0;
}
