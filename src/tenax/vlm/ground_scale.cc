#include "tenax/vlm/ground_scale.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>

namespace tenax {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Eigen::Vector4d FitPlane(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Vector3d n = es.eigenvectors().col(0);  // smallest eigenvalue
  return {n.x(), n.y(), n.z(), -n.dot(mean)};
}

}  // namespace

Result<GroundScale> EstimateGroundScale(const std::vector<Eigen::Vector3d>& g, const std::vector<Eigen::Vector3d>& centres,
                                        double camera_height_m, int min_points, uint64_t seed) {
  if (!(camera_height_m > 0)) return Error{"ground scale: camera height unknown"};
  if (static_cast<int>(g.size()) < min_points) {
    return Error{"ground scale: " + std::to_string(g.size()) + " floor points, need " + std::to_string(min_points)};
  }
  if (centres.empty()) return Error{"ground scale: no keyframes"};
  // The inlier band is relative to the scene's own size: 2 % of the spread of the point cloud's
  // distance from the cameras, so it does not depend on the arbitrary monocular unit.
  std::vector<double> dist;
  for (const auto& p : g) dist.push_back((p - centres.back()).norm());
  const double band = 0.02 * Median(dist);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, g.size() - 1);
  Eigen::Vector4d best_plane = Eigen::Vector4d::Zero();
  int best = 0;
  for (int it = 0; it < 200; ++it) {
    const Eigen::Vector3d a = g[pick(rng)], b = g[pick(rng)], c = g[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) continue;
    n.normalize();
    const double d = -n.dot(a);
    int count = 0;
    for (const auto& p : g) count += std::abs(n.dot(p) + d) < band;
    if (count > best) {
      best = count;
      best_plane = {n.x(), n.y(), n.z(), d};
    }
  }
  if (best < 0.6 * static_cast<double>(g.size())) {
    return Error{"ground scale: only " + std::to_string(best) + " of " + std::to_string(g.size()) +
                 " floor points lie on one plane"};
  }
  std::vector<Eigen::Vector3d> in;
  for (const auto& p : g) {
    if (std::abs(best_plane.head<3>().dot(p) + best_plane.w()) < band) in.push_back(p);
  }
  Eigen::Vector4d plane = FitPlane(in);
  std::vector<double> h;
  int positive = 0;
  for (const auto& c : centres) {
    const double s = plane.head<3>().dot(c) + plane.w();
    positive += s > 0;
    h.push_back(s);
  }
  if (positive != 0 && positive != static_cast<int>(centres.size())) {
    return Error{"ground scale: the keyframes are on both sides of the fitted floor"};
  }
  if (positive == 0) {
    plane = -plane;
    for (double& x : h) x = -x;
  }
  GroundScale r;
  r.height_map = Median(h);
  if (!(r.height_map > 0)) return Error{"ground scale: the cameras lie on the fitted floor"};
  r.scale = camera_height_m / r.height_map;
  r.plane = plane;
  r.inliers = static_cast<int>(in.size());
  return r;
}

bool MayApplyScaleCorrection(double correction, bool scale_confirmed, std::optional<double> refused_before,
                             double max_correction, double tolerance) {
  if (!scale_confirmed || std::abs(std::log(correction)) <= std::log(max_correction)) return true;
  return refused_before && std::abs(std::log(correction / *refused_before)) < std::log(tolerance);
}

}  // namespace tenax
