#include "tenax/vlm/point_support.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace tenax {

std::unordered_map<int, PointSupport> MeasurePointSupport(const VisualMap& map) {
  std::unordered_map<int, const VisualMapPoint*> points;
  for (const VisualMapPoint& p : map.points) points[p.id] = &p;
  std::unordered_map<int, std::vector<Eigen::Vector3d>> rays;  // point -> unit rays from the observing centres
  std::unordered_map<int, PointSupport> out;
  for (const VisualMapKeyframe& k : map.keyframes) {
    const Sim3 S_K_M = k.S_M_K.Inverse();
    const Eigen::Vector3d centre_M = k.S_M_K.translation();
    for (size_t f = 0; f < k.keypoints.size() && f < k.point_of_feature.size(); ++f) {
      auto it = k.point_of_feature[f] >= 0 ? points.find(k.point_of_feature[f]) : points.end();
      if (it == points.end() || it->second->submap != k.submap) continue;
      PointSupport& s = out[it->first];
      ++s.observations;
      const Eigen::Vector3d p_C = S_K_M * it->second->p_M;
      double error = 1e9;  // behind the camera: as bad as it gets
      if (p_C.z() > 0) {
        const auto uv = map.camera.Project(p_C);
        if (uv) error = std::hypot(uv->x() - k.keypoints[f].pt.x, uv->y() - k.keypoints[f].pt.y);
      }
      s.max_reprojection_px = std::max(s.max_reprojection_px, error);
      const Eigen::Vector3d ray = it->second->p_M - centre_M;
      if (ray.norm() > 0) rays[it->first].push_back(ray.normalized());
    }
  }
  for (auto& [id, r] : rays) {
    // The widest pair: O(n²) over a point's observations (tens), which is cheap next to loading.
    double min_cos = 1.0;
    for (size_t a = 0; a < r.size(); ++a) {
      for (size_t b = a + 1; b < r.size(); ++b) min_cos = std::min(min_cos, r[a].dot(r[b]));
    }
    out[id].parallax_deg = std::acos(std::clamp(min_cos, -1.0, 1.0)) * 180.0 / M_PI;
  }
  return out;
}

}  // namespace tenax
