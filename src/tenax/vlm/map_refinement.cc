#include "tenax/vlm/map_refinement.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <unordered_map>

namespace tenax {
namespace {

double ErrorPx(const SE3& T_C_M, const Eigen::Vector3d& p_M, const Eigen::Vector2d& x, double focal_px) {
  const Eigen::Vector3d p = T_C_M * p_M;
  if (p.z() <= 1e-9) return 1e9;
  return focal_px * (p.head<2>() / p.z() - x).norm();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double ShareWithin(const std::vector<double>& v, double limit) {
  if (v.empty()) return 0.0;
  return static_cast<double>(std::count_if(v.begin(), v.end(), [&](double e) { return e <= limit; })) /
         static_cast<double>(v.size());
}

}  // namespace

MapRefinementStats RefineVisualMap(VisualMap* map, const MapRefinementOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  MapRefinementStats stats;
  BaOptions ba = o.ba;
  ba.focal_px = 0.5 * (map->camera.fx + map->camera.fy);
  std::unordered_map<int, size_t> point_index;
  for (size_t i = 0; i < map->points.size(); ++i) point_index[map->points[i].id] = i;
  std::map<int, std::vector<size_t>> keyframes_of;  // submap -> keyframe indices, in map order
  for (size_t i = 0; i < map->keyframes.size(); ++i) keyframes_of[map->keyframes[i].submap].push_back(i);
  std::vector<double> before, after;
  for (const auto& [submap, keyframes] : keyframes_of) {
    // Which points this submap's keyframes observe, and how often.
    std::unordered_map<size_t, int> seen;
    for (size_t k : keyframes) {
      for (int id : map->keyframes[k].point_of_feature) {
        auto it = id >= 0 ? point_index.find(id) : point_index.end();
        if (it != point_index.end() && map->points[it->second].submap == submap) ++seen[it->second];
      }
    }
    BaProblem p;
    std::unordered_map<size_t, int> slot;  // map point index -> problem point
    std::vector<size_t> point_of_slot;
    for (const auto& [i, n] : seen) {
      if (n < o.min_observations) continue;
      slot[i] = static_cast<int>(p.points.size());
      point_of_slot.push_back(i);
      p.points.push_back(map->points[i].p_M);
    }
    if (keyframes.size() < 3 || p.points.empty()) continue;
    // A Sim(3) keyframe S_K_M = (s, R, t) projects p_M as (R p_M + t / s): its SE(3) part.
    std::vector<double> scale;
    for (size_t r = 0; r < keyframes.size(); ++r) {
      const Sim3 S_K_M = map->keyframes[keyframes[r]].S_M_K.Inverse();
      scale.push_back(S_K_M.scale());
      p.poses.push_back(SE3(S_K_M.rotation(), S_K_M.translation() / S_K_M.scale()));
      p.pose_fixed.push_back(r < 2);
      const VisualMapKeyframe& k = map->keyframes[keyframes[r]];
      for (size_t f = 0; f < k.keypoints.size() && f < k.point_of_feature.size(); ++f) {
        auto pi = k.point_of_feature[f] >= 0 ? point_index.find(k.point_of_feature[f]) : point_index.end();
        if (pi == point_index.end()) continue;
        auto s = slot.find(pi->second);
        if (s == slot.end()) continue;
        const Eigen::Vector2d x = map->camera.Unproject({k.keypoints[f].pt.x, k.keypoints[f].pt.y}).head<2>();
        const double e = ErrorPx(p.poses.back(), p.points[s->second], x, ba.focal_px);
        if (e > o.max_initial_error_px) {
          ++stats.outliers;
          continue;
        }
        before.push_back(e);
        p.observations.push_back({static_cast<int>(r), s->second, x});
      }
    }
    p.point_fixed.assign(p.points.size(), false);
    SolveBundleAdjustment(&p, ba);
    after.insert(after.end(), p.residual_px.begin(), p.residual_px.end());
    for (size_t r = 0; r < keyframes.size(); ++r) {
      const SE3& T = p.poses[r];
      map->keyframes[keyframes[r]].S_M_K = Sim3(T.rotation(), T.translation() * scale[r], scale[r]).Inverse();
    }
    for (size_t j = 0; j < p.points.size(); ++j) map->points[point_of_slot[j]].p_M = p.points[j];
    ++stats.submaps;
    stats.keyframes += static_cast<int>(keyframes.size());
    stats.points += static_cast<int>(p.points.size());
    stats.observations += static_cast<int>(p.observations.size());
  }
  stats.initial_median_px = Median(before);
  stats.final_median_px = Median(after);
  stats.initial_within_3px = ShareWithin(before, 3.0);
  stats.final_within_3px = ShareWithin(after, 3.0);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace tenax
