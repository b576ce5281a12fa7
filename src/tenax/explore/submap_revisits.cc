#include "tenax/explore/submap_revisits.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <Eigen/Geometry>

namespace tenax {

std::vector<SubmapRevisit> SubmapRevisits(const std::vector<KeyframeTruth>& keyframes, const RevisitOptions& o) {
  struct Pair {
    std::set<size_t> near;  // keyframe indices
    double closest = std::numeric_limits<double>::infinity();
  };
  std::map<std::pair<int, int>, Pair> pairs;
  const double degrees_per_radian = 180.0 / M_PI;
  for (size_t i = 0; i < keyframes.size(); ++i) {
    for (size_t j = i + 1; j < keyframes.size(); ++j) {
      const KeyframeTruth &p = keyframes[i], &q = keyframes[j];
      if (p.submap == q.submap) continue;
      const double metres = (p.T_W_C.translation() - q.T_W_C.translation()).norm();
      const double angle = Eigen::AngleAxisd(p.T_W_C.rotation().inverse() * q.T_W_C.rotation()).angle();
      const double offset = metres / o.metres + angle * degrees_per_radian / o.degrees;
      Pair& pair = pairs[{std::min(p.submap, q.submap), std::max(p.submap, q.submap)}];
      pair.closest = std::min(pair.closest, offset);
      if (offset <= o.near) pair.near.insert(i), pair.near.insert(j);
    }
  }
  std::vector<SubmapRevisit> out;
  for (const auto& [ab, pair] : pairs) {
    if (pair.near.empty()) continue;
    out.push_back({ab.first, ab.second, static_cast<int>(pair.near.size()), pair.closest});
  }
  return out;
}

}  // namespace tenax
