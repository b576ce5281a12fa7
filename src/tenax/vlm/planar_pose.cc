#include "tenax/vlm/planar_pose.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

namespace tenax {
namespace {

constexpr double kDeg = M_PI / 180.0;

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The floor frame F at the keyframe: z along up, x along the optical axis flattened onto the
// floor, y = z × x. Rows of R_F_K.
Eigen::Matrix3d FloorFromKeyframe(const Eigen::Vector3d& up_K) {
  const Eigen::Vector3d z = up_K.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - z.z() * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX() - z.x() * z;  // looking straight up or down
  x.normalize();
  Eigen::Matrix3d R_F_K;
  R_F_K.row(0) = x.transpose();
  R_F_K.row(1) = z.cross(x).transpose();
  R_F_K.row(2) = z.transpose();
  return R_F_K;
}

Eigen::Matrix3d Yaw(double theta) { return Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

}  // namespace

CameraUp EstimateCameraUp(const std::vector<Sim3>& S_M_K, const std::vector<int>& submap, const CameraUpOptions& o) {
  CameraUp out;
  struct Turn {
    Eigen::Vector3d axis;
    double angle;
  };
  std::vector<Turn> turns;
  std::vector<Eigen::Vector3d> moves;  // unit displacements, in the first keyframe's frame
  std::vector<double> move_lengths;
  const size_t n = std::min(S_M_K.size(), submap.size());
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Quaterniond q_M_I = S_M_K[i].rotation();
    for (size_t j = i + 1; j < n && j <= i + static_cast<size_t>(o.pair_span); ++j) {
      if (submap[j] != submap[i]) continue;
      const Eigen::AngleAxisd aa(q_M_I.inverse() * S_M_K[j].rotation());
      if (aa.angle() > o.min_turn_deg * kDeg) {
        Eigen::Vector3d axis = aa.axis();
        if (axis.y() > 0) axis = -axis;  // up is against the image's y axis
        turns.push_back({axis, aa.angle()});
      }
      const Eigen::Vector3d d = q_M_I.inverse() * (S_M_K[j].translation() - S_M_K[i].translation());
      if (d.norm() > 0) {
        moves.push_back(d.normalized());
        move_lengths.push_back(d.norm() / S_M_K[i].scale());
      }
    }
  }
  out.turns = static_cast<int>(turns.size());
  if (out.turns < o.min_turns) return out;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Turn& t : turns) sum += t.angle * t.axis;
  out.up_C = sum.normalized();
  std::vector<double> deviation;
  for (const Turn& t : turns) deviation.push_back(std::acos(std::clamp(t.axis.dot(out.up_C), -1.0, 1.0)) / kDeg);
  out.axis_deviation_deg = Median(deviation);
  // Displacements shorter than the median are mostly turns on the spot: their direction is noise.
  const double long_enough = Median(move_lengths);
  std::vector<double> elevation;
  for (size_t k = 0; k < moves.size(); ++k) {
    if (move_lengths[k] >= long_enough)
      elevation.push_back(std::asin(std::min(1.0, std::abs(moves[k].dot(out.up_C)))) / kDeg);
  }
  out.elevation_deg = elevation.empty() ? 90.0 : Median(elevation);
  out.planar = out.axis_deviation_deg <= o.max_axis_deviation_deg && out.elevation_deg <= o.max_elevation_deg;
  return out;
}

PlanarPose SolvePlanarPoseRansac(const std::vector<Eigen::Vector3d>& p_K, const std::vector<Eigen::Vector2d>& x_Q,
                                 const Eigen::Vector3d& up_K, const PlanarPoseOptions& o) {
  PlanarPose out;
  const size_t n = std::min(p_K.size(), x_Q.size());
  if (n < 2 || static_cast<int>(n) < o.min_inliers) return out;
  const Eigen::Matrix3d R_F_K = FloorFromKeyframe(up_K);
  std::vector<Eigen::Vector3d> P(n);  // points in F
  std::vector<Eigen::Vector2d> q(n);  // the point on the floor plane seen from the query, in its level frame
  std::vector<size_t> usable;         // correspondences whose bearing gives a distance
  const double min_tan = std::tan(o.min_elevation_deg * kDeg);
  for (size_t i = 0; i < n; ++i) {
    P[i] = R_F_K * p_K[i];
    const Eigen::Vector3d b = R_F_K * Eigen::Vector3d(x_Q[i].x(), x_Q[i].y(), 1.0);  // level bearing
    const double horizontal = b.head<2>().norm();
    if (horizontal < 1e-9) continue;
    const double tan_elevation = b.z() / horizontal;
    if (std::abs(tan_elevation) < min_tan || P[i].z() * tan_elevation <= 0) continue;
    q[i] = (P[i].z() / tan_elevation) * b.head<2>() / horizontal;
    usable.push_back(i);
  }
  if (usable.size() < 2) return out;
  const double threshold = o.threshold_px / o.focal_px;
  auto pose_of = [&](double theta, const Eigen::Vector2d& c) {
    const Eigen::Matrix3d R_Q_F = R_F_K.transpose() * Yaw(-theta);  // the query's level frame is F turned by θ
    const Eigen::Vector3d t = -(R_Q_F * Eigen::Vector3d(c.x(), c.y(), 0.0));
    return SE3(R_Q_F * R_F_K, t);
  };
  auto inliers_of = [&](const SE3& T_Q_K, std::vector<int>* which) {
    const Eigen::Matrix3d R = T_Q_K.R();
    const Eigen::Vector3d t = T_Q_K.translation();
    int count = 0;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d p = R * p_K[i] + t;
      if (p.z() <= 0) continue;
      if ((p.head<2>() / p.z() - x_Q[i]).norm() > threshold) continue;
      ++count;
      if (which) which->push_back(static_cast<int>(i));
    }
    return count;
  };
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<size_t> pick(0, usable.size() - 1);
  int best = 0;
  SE3 best_pose;
  int needed = o.iterations;
  for (int it = 0; it < needed; ++it) {
    const size_t a = usable[pick(rng)], b = usable[pick(rng)];
    if (a == b) continue;
    const Eigen::Vector2d dq = q[b] - q[a], dP = P[b].head<2>() - P[a].head<2>();
    const double lq = dq.norm(), lP = dP.norm();
    // A rigid motion keeps the pair's distance: reject inconsistent samples before scoring them.
    if (lq < 1e-9 || lP < 1e-9 || lP / lq > 1.5 || lq / lP > 1.5) continue;
    const double theta = std::atan2(dq.x() * dP.y() - dq.y() * dP.x(), dq.dot(dP));
    const Eigen::Matrix2d Rz = Yaw(theta).topLeftCorner<2, 2>();
    const Eigen::Vector2d c = 0.5 * ((P[a].head<2>() - Rz * q[a]) + (P[b].head<2>() - Rz * q[b]));
    const SE3 T_Q_K = pose_of(theta, c);
    const int count = inliers_of(T_Q_K, nullptr);
    if (count <= best) continue;
    best = count;
    best_pose = T_Q_K;
    // Adaptive stop: enough samples that two inliers were drawn together with 99 % confidence.
    const double w = static_cast<double>(best) / usable.size();
    const double p_good = std::min(0.999999, w * w);
    if (p_good > 0) {
      needed = std::min(o.iterations, static_cast<int>(std::ceil(std::log(0.01) / std::log(1.0 - p_good))));
    }
  }
  if (best < o.min_inliers) return out;
  out.T_Q_K = best_pose;
  inliers_of(best_pose, &out.inliers);
  out.ok = true;
  return out;
}

PlanarDeviation DeviationFromPlanar(const SE3& T_Q_K, const Eigen::Vector3d& up_K) {
  PlanarDeviation d;
  const Eigen::Vector3d u = up_K.normalized();
  // The query's up axis (the same camera, so up_K in its own frame) seen from the keyframe.
  const Eigen::Vector3d up_of_query_in_K = T_Q_K.rotation().inverse() * u;
  d.tilt_deg = std::acos(std::clamp(up_of_query_in_K.dot(u), -1.0, 1.0)) / kDeg;
  const Eigen::Vector3d centre_K = T_Q_K.Inverse().translation();
  d.height = centre_K.dot(u);
  return d;
}

}  // namespace tenax
