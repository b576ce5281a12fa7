#include "tenax/vlm/plane_support.h"

#include <algorithm>
#include <random>

#include <Eigen/Geometry>

namespace tenax {
namespace {

struct Plane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
  size_t on = 0;  // points within the band
};

// Written here: Debian's OpenCV (4.6) has no 3-D plane RANSAC, PCL is not a dependency, and this
// is a count over a few dozen points.
Plane DominantPlane(const std::vector<Eigen::Vector3d>& points, double band, int iterations) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<size_t> pick(0, points.size() - 1);
  Plane best;
  for (int it = 0; it < iterations; ++it) {
    const Eigen::Vector3d& a = points[pick(rng)];
    const Eigen::Vector3d n = (points[pick(rng)] - a).cross(points[pick(rng)] - a);
    if (n.norm() < 1e-12) continue;
    const Eigen::Vector3d unit = n.normalized();
    size_t on = 0;
    for (const Eigen::Vector3d& p : points) on += std::abs(unit.dot(p - a)) <= band;
    if (on > best.on) best = {a, unit, on};
  }
  return best;
}

}  // namespace

int PointsOffDominantPlane(const std::vector<Eigen::Vector3d>& points, double band, int iterations) {
  if (points.size() < 4) return 0;
  return static_cast<int>(points.size() - DominantPlane(points, band, iterations).on);
}

int PointsInFrontOfDominantPlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& viewpoint,
                                 double band, int iterations) {
  if (points.size() < 4) return 0;
  const Plane plane = DominantPlane(points, band, iterations);
  if (plane.on == 0) return 0;
  const double side = plane.normal.dot(viewpoint - plane.point) >= 0 ? 1.0 : -1.0;
  int in_front = 0;
  for (const Eigen::Vector3d& p : points) in_front += side * plane.normal.dot(p - plane.point) > band;
  return in_front;
}

}  // namespace tenax
