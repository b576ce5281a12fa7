#include "tenax/vlm/pure_rotation.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "tenax/geometry/alignment.h"

namespace tenax {
namespace {

// The rotation R minimising sum |c_i - R r_i|^2 over the given pairs (no centroids: bearings).
Eigen::Matrix3d BestRotation(const std::vector<Eigen::Vector3d>& r, const std::vector<Eigen::Vector3d>& c,
                             const std::vector<int>& use) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (const int i : use) M += c[i] * r[i].transpose();
  return NearestRotation(M);
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

std::vector<int> InliersOf(const Eigen::Matrix3d& R, const std::vector<Eigen::Vector3d>& r,
                           const std::vector<Eigen::Vector3d>& c, double threshold) {
  std::vector<int> in;
  for (size_t i = 0; i < r.size(); ++i) {
    if (AngleBetween(c[i], R * r[i]) < threshold) in.push_back(static_cast<int>(i));
  }
  return in;
}

}  // namespace

PureRotation FitPureRotation(const std::vector<Eigen::Vector3d>& bearings_R,
                             const std::vector<Eigen::Vector3d>& bearings_C, const PureRotationOptions& options) {
  PureRotation fit;
  const size_t n = std::min(bearings_R.size(), bearings_C.size());
  if (n < 2 || static_cast<int>(n) < options.min_inliers) return fit;
  std::vector<Eigen::Vector3d> r(n), c(n);
  for (size_t i = 0; i < n; ++i) {
    r[i] = bearings_R[i].normalized();
    c[i] = bearings_C[i].normalized();
  }
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(n) - 1);
  std::vector<int> best;
  for (int it = 0; it < options.iterations; ++it) {
    const int a = pick(rng), b = pick(rng);
    if (a == b || r[a].cross(r[b]).norm() < 1e-3) continue;  // two pairs fix a rotation unless parallel
    std::vector<int> in = InliersOf(BestRotation(r, c, {a, b}), r, c, options.threshold_rad);
    if (in.size() > best.size()) best = std::move(in);
    if (best.size() == n) break;
  }
  if (best.size() < 2) return fit;
  // Refined on the inliers, which are then counted again.
  const Eigen::Matrix3d R = BestRotation(r, c, best);
  best = InliersOf(R, r, c, options.threshold_rad);
  fit.R_C_R = Eigen::Quaterniond(R).normalized();
  fit.inliers = static_cast<int>(best.size());
  double sum = 0.0;
  for (const int i : best) sum += std::pow(AngleBetween(c[i], R * r[i]), 2);
  fit.rms_rad = best.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(best.size()));
  fit.ok = fit.inliers >= options.min_inliers &&
           static_cast<double>(fit.inliers) >= options.min_inlier_share * static_cast<double>(n);
  return fit;
}

}  // namespace tenax
