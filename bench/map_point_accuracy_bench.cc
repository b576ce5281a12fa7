// How accurate is a saved map's local structure? For each keyframe of a map made from a
// simulator recording with depth (tenax simulate writes depth/ by default), each of its features
// that carries a map point: the point's depth in the keyframe's camera against the rendered true
// depth at the feature's pixel. The ratio true / estimated, divided by the keyframe's median ratio
// (the map's local scale, which the scale error measures elsewhere), is the point's relative depth
// error: the noise of the structure the relocaliser and the loop closures match against.
//
//   build/tenax simulate --world lab --seconds 180 --seed 7 --out out/walk
//   build/tenax slam --dataset tum:out/walk --save-map out/walk_map.tnx --out out/slam
//   build/bench/map_point_accuracy_bench --map out/walk_map.tnx --dataset out/walk

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench_util.h"

#include "tenax/geometry/alignment.h"
#include "tenax/io/frame_source.h"
#include "tenax/vlm/map_file.h"
#include "tenax/vlm/map_refinement.h"
#include "tenax/vlm/point_support.h"

namespace {

using tenax::bench::Quantile;

// The rendered depth at a feature's pixel (nearest), or 0 outside the image or where there is none.
float TrueDepthAt(const cv::Mat& depth_m, const cv::Point2f& px) {
  const int u = static_cast<int>(std::lround(px.x)), v = static_cast<int>(std::lround(px.y));
  if (u < 0 || v < 0 || u >= depth_m.cols || v >= depth_m.rows) return 0.0f;
  const float z = depth_m.at<float>(v, u);
  return z > 0.05f ? z : 0.0f;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"relative depth error of a saved map's points against the simulator's rendered depth"};
  std::string map_path, dataset;
  int min_points = 20;
  app.add_option("--map", map_path, "map.tnx made from the dataset")->required();
  app.add_option("--dataset", dataset, "the simulator recording (TUM layout with depth/)")->required();
  app.add_option("--min-points", min_points, "keyframes with fewer points of known depth are skipped")
      ->capture_default_str();
  double min_parallax_deg = 0.0, max_reprojection_px = 0.0;
  app.add_option("--min-parallax-deg", min_parallax_deg,
                 "only points whose observing keyframes' rays span at least this angle")
      ->capture_default_str();
  app.add_option("--max-reprojection-px", max_reprojection_px,
                 "only points that reproject within this in every observing keyframe (0: all)")
      ->capture_default_str();
  std::string true_depth_map;
  app.add_option("--true-depth-map", true_depth_map,
                 "also save the map with every point moved to the rendered depth along its first observation "
                 "(in the keyframe's local scale): what relocalisation would do with exact structure");
  int refine_iterations = 0;
  app.add_option("--refine", refine_iterations,
                 "first adjust the whole map (map_refinement.h) with this many iterations (0: as saved)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  auto map = tenax::LoadVisualMap(map_path);
  if (!map) {
    std::fprintf(stderr, "%s\n", map.error().message.c_str());
    return 1;
  }
  // The keyframes' trajectory error (largest submap, Sim(3)-aligned to the truth), before and after.
  auto keyframe_ate = [&]() {
    std::map<int, int> count;
    for (const auto& k : map->keyframes) ++count[k.submap];
    int largest = -1;
    for (const auto& [s, n] : count) {
      if (largest < 0 || n > count[largest]) largest = s;
    }
    std::vector<Eigen::Vector3d> est, truth;
    for (const auto& k : map->keyframes) {
      if (k.submap != largest || !k.T_W_C_truth) continue;
      est.push_back(k.S_M_K.translation());
      truth.push_back(k.T_W_C_truth->translation());
    }
    auto S = tenax::AlignUmeyama(est, truth, true);
    return S ? tenax::AlignedRmse(est, truth, *S) : NAN;
  };
  std::printf("keyframe ATE (largest submap) as saved: %.4f m\n", keyframe_ate());
  if (refine_iterations > 0) {
    tenax::MapRefinementOptions ro;
    ro.ba.max_iterations = refine_iterations;
    ro.ba.threads = 2;
    const tenax::MapRefinementStats st = tenax::RefineVisualMap(&*map, ro);
    std::printf("refined: %d observations (%d left out), median %.2f -> %.2f px, within 3 px %.3f -> %.3f, %.1f s\n",
                st.observations, st.outliers, st.initial_median_px, st.final_median_px, st.initial_within_3px,
                st.final_within_3px, st.seconds);
    std::printf("keyframe ATE (largest submap) refined: %.4f m\n", keyframe_ate());
  }
  std::map<long, const tenax::VisualMapKeyframe*> keyframe_at;  // by time in ms
  for (const auto& k : map->keyframes) keyframe_at[std::lround(k.t * 1000.0)] = &k;
  std::unordered_map<int, const tenax::VisualMapPoint*> points;
  for (const auto& p : map->points) points[p.id] = &p;
  const std::unordered_map<int, tenax::PointSupport> support = tenax::MeasurePointSupport(*map);
  long candidates = 0, passed = 0;
  auto passes = [&](int id) {
    auto it = support.find(id);
    ++candidates;
    if (it == support.end()) return false;
    if (it->second.parallax_deg < min_parallax_deg) return false;
    if (max_reprojection_px > 0 && it->second.max_reprojection_px > max_reprojection_px) return false;
    ++passed;
    return true;
  };

  tenax::DatasetOptions options;
  options.read_depth = true;
  options.read_masks = false;
  auto source = tenax::OpenDataset("tum:" + dataset, std::nullopt, options);
  if (!source) {
    std::fprintf(stderr, "%s\n", source.error().message.c_str());
    return 1;
  }
  std::vector<double> errors, scales, points_per_keyframe;
  int keyframes = 0;
  std::unordered_map<int, Eigen::Vector3d> moved;  // --true-depth-map: point id -> p_M
  while (true) {
    auto next = (*source)->Next();
    if (!next) {
      std::fprintf(stderr, "%s\n", next.error().message.c_str());
      return 1;
    }
    if (!*next) break;
    const tenax::Frame& f = **next;
    auto it = keyframe_at.find(std::lround(f.t * 1000.0));
    if (it == keyframe_at.end() || f.depth_m.empty()) continue;
    const tenax::VisualMapKeyframe& k = *it->second;
    const tenax::Sim3 S_K_M = k.S_M_K.Inverse();
    std::vector<double> ratios;
    for (size_t i = 0; i < k.keypoints.size(); ++i) {
      auto p = k.point_of_feature[i] >= 0 ? points.find(k.point_of_feature[i]) : points.end();
      if (p == points.end() || p->second->submap != k.submap || !passes(p->first)) continue;
      const double z = (S_K_M * p->second->p_M).z();
      const float truth = TrueDepthAt(f.depth_m, k.keypoints[i].pt);
      if (z > 0 && truth > 0) ratios.push_back(truth / z);
    }
    if (static_cast<int>(ratios.size()) < min_points) continue;
    ++keyframes;
    const double scale = Quantile(ratios, 0.5);
    scales.push_back(scale);
    points_per_keyframe.push_back(static_cast<double>(ratios.size()));
    for (double r : ratios) errors.push_back(std::abs(r / scale - 1.0));
    if (true_depth_map.empty()) continue;
    for (size_t i = 0; i < k.keypoints.size(); ++i) {
      auto p = k.point_of_feature[i] >= 0 ? points.find(k.point_of_feature[i]) : points.end();
      if (p == points.end() || p->second->submap != k.submap || moved.count(p->first)) continue;
      const float truth = TrueDepthAt(f.depth_m, k.keypoints[i].pt);
      if (truth <= 0) continue;
      const Eigen::Vector3d ray = map->camera.Unproject({k.keypoints[i].pt.x, k.keypoints[i].pt.y});
      moved[p->first] = k.S_M_K * (ray * (truth / scale));
    }
  }
  if (!true_depth_map.empty()) {
    for (auto& p : map->points) {
      if (auto it = moved.find(p.id); it != moved.end()) p.p_M = it->second;
    }
    if (auto st = tenax::SaveVisualMap(*map, true_depth_map); !st) {
      std::fprintf(stderr, "%s\n", st.error().message.c_str());
      return 1;
    }
    std::printf("saved %s: %zu of %zu points moved to the rendered depth\n", true_depth_map.c_str(), moved.size(),
                map->points.size());
  }
  if (errors.empty()) {
    std::fprintf(stderr, "no keyframe of %s matched a frame with depth in %s\n", map_path.c_str(), dataset.c_str());
    return 1;
  }
  auto share_above = [&](double t) {
    return static_cast<double>(std::count_if(errors.begin(), errors.end(), [&](double e) { return e > t; })) /
           static_cast<double>(errors.size());
  };
  std::printf(
      "| keyframes | points / keyframe (median) | median error | p75 | p90 | > 10 %% | > 20 %% | local scale p10–p90 "
      "|\n");
  std::printf("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n");
  std::printf("| %d | %.0f | %.3f | %.3f | %.3f | %.2f | %.2f | %.3f–%.3f |\n", keyframes,
              Quantile(points_per_keyframe, 0.5), Quantile(errors, 0.5), Quantile(errors, 0.75), Quantile(errors, 0.9),
              share_above(0.1), share_above(0.2), Quantile(scales, 0.1), Quantile(scales, 0.9));
  return 0;
}
