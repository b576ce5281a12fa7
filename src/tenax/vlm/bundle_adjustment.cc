#include "tenax/vlm/bundle_adjustment.h"

#include <cmath>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "tenax/vlm/ground_motion_error.h"

namespace tenax {
namespace {

struct Reprojection {
  Reprojection(const Eigen::Vector2d& x, double f) : x_(x), f_(f) {}
  template <typename T>
  bool operator()(const T* q, const T* t, const T* p, T* r) const {
    // q: Eigen order (x, y, z, w); ceres::QuaternionRotatePoint wants (w, x, y, z).
    const T qw[4] = {q[3], q[0], q[1], q[2]};
    T pc[3];
    ceres::QuaternionRotatePoint(qw, p, pc);
    pc[0] += t[0];
    pc[1] += t[1];
    pc[2] += t[2];
    if (pc[2] < T(1e-6)) pc[2] = T(1e-6);  // behind the camera: a large residual, not a NaN
    r[0] = T(f_) * (pc[0] / pc[2] - T(x_.x()));
    r[1] = T(f_) * (pc[1] / pc[2] - T(x_.y()));
    return true;
  }
  Eigen::Vector2d x_;
  double f_;
};

// The ground motion prior's four errors, each divided by its standard deviation.
struct GroundMotionCost {
  GroundMotionCost(const SE3& T_B_C, const Eigen::Vector4d& weights) : T_B_C_(T_B_C), w_(weights) {}
  template <typename T>
  bool operator()(const T* q_a, const T* t_a, const T* q_b, const T* t_b, T* r) const {
    GroundMotionErrorT(q_a, t_a, q_b, t_b, T_B_C_, r);
    for (int i = 0; i < 4; ++i) r[i] *= T(w_[i]);
    return true;
  }
  SE3 T_B_C_;
  Eigen::Vector4d w_;
};

// The camera's up axis u_C against the map's up u_W seen from the camera (R_C_W u_W), divided by
// the level prior's standard deviation: for small angles the components are the tilt in radians.
struct LevelCost {
  LevelCost(const Eigen::Vector3d& up_C, const Eigen::Vector3d& up_W, double weight)
      : up_C_(up_C), up_W_(up_W), w_(weight) {}
  template <typename T>
  bool operator()(const T* q, T* r) const {
    const T qw[4] = {q[3], q[0], q[1], q[2]};
    const T u_W[3] = {T(up_W_.x()), T(up_W_.y()), T(up_W_.z())};
    T u[3];
    ceres::QuaternionRotatePoint(qw, u_W, u);
    for (int i = 0; i < 3; ++i) r[i] = T(w_) * (u[i] - T(up_C_[i]));
    return true;
  }
  Eigen::Vector3d up_C_, up_W_;
  double w_;
};

// A metric length between two camera centres (c = -R^T t), divided by its standard deviation.
struct BaselineCost {
  BaselineCost(double length, double sigma) : length_(length), sigma_(sigma) {}
  template <typename T>
  bool operator()(const T* q_a, const T* t_a, const T* q_b, const T* t_b, T* r) const {
    auto centre = [](const T* q, const T* t, T* c) {
      const T q_inverse[4] = {q[3], -q[0], -q[1], -q[2]};  // (w, x, y, z) of R^T
      const T minus_t[3] = {-t[0], -t[1], -t[2]};
      ceres::QuaternionRotatePoint(q_inverse, minus_t, c);
    };
    T c_a[3], c_b[3];
    centre(q_a, t_a, c_a);
    centre(q_b, t_b, c_b);
    const T dx = c_b[0] - c_a[0], dy = c_b[1] - c_a[1], dz = c_b[2] - c_a[2];
    r[0] = (ceres::sqrt(dx * dx + dy * dy + dz * dz + T(1e-18)) - T(length_)) / T(sigma_);
    return true;
  }
  double length_, sigma_;
};

// Beyond this many standard deviations the prior's pull stops growing (a pose that was wrong
// does not drag its neighbour along).
constexpr double kPriorHuberSigmas = 3.0;

double Residual(const SE3& T, const Eigen::Vector3d& p, const Eigen::Vector2d& x, double f) {
  const Eigen::Vector3d c = T * p;
  if (c.z() <= 1e-6) return 1e6;
  return f * (c.head<2>() / c.z() - x).norm();
}

}  // namespace

BaStats SolveBundleAdjustment(BaProblem* pb, const BaOptions& o) {
  BaStats s;
  const size_t n_pose = pb->poses.size();
  std::vector<Eigen::Vector4d> q(n_pose);
  std::vector<Eigen::Vector3d> t(n_pose);
  for (size_t i = 0; i < n_pose; ++i) {
    q[i] = pb->poses[i].rotation().coeffs();
    t[i] = pb->poses[i].translation();
  }
  ceres::Problem problem;
  double sum0 = 0.0;
  for (const auto& ob : pb->observations) {
    auto* cost = new ceres::AutoDiffCostFunction<Reprojection, 2, 4, 3, 3>(new Reprojection(ob.x, o.focal_px));
    problem.AddResidualBlock(cost, new ceres::HuberLoss(o.huber_px), q[ob.pose].data(), t[ob.pose].data(),
                             pb->points[ob.point].data());
    const double e = Residual(pb->poses[ob.pose], pb->points[ob.point], ob.x, o.focal_px);
    sum0 += e * e;
  }
  if (pb->observations.empty()) return s;
  if (pb->ground.enabled) {
    const SE3 T_B_C = pb->ground.T_B_C();
    for (const auto& m : pb->motion_pairs) {
      if (!(m.dt <= pb->ground.max_dt_s)) continue;
      auto* cost = new ceres::AutoDiffCostFunction<GroundMotionCost, 4, 4, 3, 4, 3>(
          new GroundMotionCost(T_B_C, pb->ground.Weights(m.dt, pb->metric)));
      problem.AddResidualBlock(cost, new ceres::HuberLoss(kPriorHuberSigmas), q[m.pose_a].data(), t[m.pose_a].data(),
                               q[m.pose_b].data(), t[m.pose_b].data());
    }
  }
  if (pb->ground.enabled && pb->up_W && pb->ground.LevelWeight() > 0.0) {
    const Eigen::Vector3d up_C = -pb->ground.FloorNormalInCamera(), up_W = pb->up_W->normalized();
    for (size_t i = 0; i < n_pose; ++i) {
      if (i < pb->pose_fixed.size() && pb->pose_fixed[i]) continue;
      if (!problem.HasParameterBlock(q[i].data())) continue;
      auto* cost =
          new ceres::AutoDiffCostFunction<LevelCost, 3, 4>(new LevelCost(up_C, up_W, pb->ground.LevelWeight()));
      problem.AddResidualBlock(cost, new ceres::HuberLoss(pb->ground.LevelHuberSigmas()), q[i].data());
    }
  }
  for (const auto& b : pb->baselines) {
    if (!(b.sigma > 0) || b.pose_a == b.pose_b) continue;
    auto* cost = new ceres::AutoDiffCostFunction<BaselineCost, 1, 4, 3, 4, 3>(new BaselineCost(b.length, b.sigma));
    problem.AddResidualBlock(cost, new ceres::HuberLoss(kPriorHuberSigmas), q[b.pose_a].data(), t[b.pose_a].data(),
                             q[b.pose_b].data(), t[b.pose_b].data());
  }
  for (size_t i = 0; i < n_pose; ++i) {
    if (!problem.HasParameterBlock(q[i].data())) continue;
    problem.SetManifold(q[i].data(), new ceres::EigenQuaternionManifold);
    if (i < pb->pose_fixed.size() && pb->pose_fixed[i]) {
      problem.SetParameterBlockConstant(q[i].data());
      problem.SetParameterBlockConstant(t[i].data());
    }
  }
  for (size_t j = 0; j < pb->points.size() && j < pb->point_fixed.size(); ++j) {
    if (pb->point_fixed[j] && problem.HasParameterBlock(pb->points[j].data())) {
      problem.SetParameterBlockConstant(pb->points[j].data());
    }
  }
  bool all_points_fixed = pb->point_fixed.size() == pb->points.size();
  for (size_t j = 0; all_points_fixed && j < pb->point_fixed.size(); ++j) all_points_fixed = pb->point_fixed[j];
  ceres::Solver::Options so;
  // Motion-only (points fixed): a 6-parameter problem, dense is fastest; otherwise the Schur
  // complement over the points.
  so.linear_solver_type = all_points_fixed ? ceres::DENSE_QR : ceres::SPARSE_SCHUR;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = o.threads;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  for (size_t i = 0; i < n_pose; ++i) {
    Eigen::Quaterniond qq(q[i].w(), q[i].x(), q[i].y(), q[i].z());
    pb->poses[i] = SE3(qq.normalized(), t[i]);
  }
  pb->residual_px.resize(pb->observations.size());
  double sum1 = 0.0;
  for (size_t k = 0; k < pb->observations.size(); ++k) {
    const auto& ob = pb->observations[k];
    pb->residual_px[k] = Residual(pb->poses[ob.pose], pb->points[ob.point], ob.x, o.focal_px);
    sum1 += pb->residual_px[k] * pb->residual_px[k];
  }
  const double n = static_cast<double>(pb->observations.size());
  s.initial_rmse_px = std::sqrt(sum0 / n);
  s.final_rmse_px = std::sqrt(sum1 / n);
  s.iterations = static_cast<int>(summary.iterations.size());
  s.converged = summary.termination_type == ceres::CONVERGENCE;
  return s;
}

BaStats RefinePose(SE3* T_C_W, const std::vector<Eigen::Vector3d>& points_W, const std::vector<Eigen::Vector2d>& x,
                   const BaOptions& o, std::vector<double>* residual_px, const PreviousPose* previous) {
  BaProblem pb;
  pb.poses = {*T_C_W};
  if (previous && previous->ground.enabled) {
    pb.poses.push_back(previous->T_C_W);
    pb.pose_fixed = {false, true};
    pb.motion_pairs.push_back({1, 0, previous->dt});
    pb.ground = previous->ground;
    pb.metric = previous->metric;
    pb.up_W = previous->up_W;
  }
  pb.points = points_W;
  pb.point_fixed.assign(points_W.size(), true);
  pb.observations.reserve(x.size());
  for (size_t i = 0; i < x.size(); ++i) pb.observations.push_back({0, static_cast<int>(i), x[i]});
  const BaStats s = SolveBundleAdjustment(&pb, o);
  *T_C_W = pb.poses[0];
  if (residual_px) *residual_px = pb.residual_px;
  return s;
}

Eigen::Matrix<double, 6, 6> PoseInformation(const SE3& T_C_W, const std::vector<Eigen::Vector3d>& points_W,
                                            const std::vector<Eigen::Vector2d>& x, double focal_px) {
  Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Zero();
  if (points_W.empty() || points_W.size() != x.size()) return info;
  Eigen::Vector4d q = T_C_W.rotation().coeffs();
  Eigen::Vector3d t = T_C_W.translation();
  std::vector<Eigen::Vector3d> p = points_W;
  ceres::Problem problem;
  for (size_t i = 0; i < p.size(); ++i) {
    auto* cost = new ceres::AutoDiffCostFunction<Reprojection, 2, 4, 3, 3>(new Reprojection(x[i], focal_px));
    problem.AddResidualBlock(cost, nullptr, q.data(), t.data(), p[i].data());
    problem.SetParameterBlockConstant(p[i].data());
  }
  problem.SetManifold(q.data(), new ceres::EigenQuaternionManifold);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = {q.data(), t.data()};
  ceres::CRSMatrix J;
  if (!problem.Evaluate(eo, nullptr, nullptr, nullptr, &J)) return info;
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(J.num_rows, J.num_cols);
  for (int r = 0; r < J.num_rows; ++r) {
    for (int k = J.rows[r]; k < J.rows[r + 1]; ++k) dense(r, J.cols[k]) = J.values[k];
  }
  if (dense.cols() == 6) info = dense.transpose() * dense;
  return info;
}

}  // namespace tenax
