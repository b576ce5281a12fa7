#include "tenax/vlm/plane_support.h"

#include <algorithm>
#include <random>

#include <Eigen/Geometry>

namespace tenax {

// Written here: Debian's OpenCV (4.6) has no 3-D plane RANSAC, PCL is not a dependency, and this
// is a count over a few dozen points.
int PointsOffDominantPlane(const std::vector<Eigen::Vector3d>& points, double band, int iterations) {
  if (points.size() < 4) return 0;
  std::mt19937 rng(7);
  std::uniform_int_distribution<size_t> pick(0, points.size() - 1);
  size_t most_on = 0;
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Vector3d& a = points[pick(rng)];
    const Eigen::Vector3d n = (points[pick(rng)] - a).cross(points[pick(rng)] - a);
    if (n.norm() < 1e-12) continue;
    const Eigen::Vector3d unit = n.normalized();
    size_t on = 0;
    for (const Eigen::Vector3d& p : points) on += std::abs(unit.dot(p - a)) <= band;
    most_on = std::max(most_on, on);
  }
  return static_cast<int>(points.size() - most_on);
}

}  // namespace tenax
