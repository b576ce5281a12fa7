#include "tenax/vlm/pose_graph.h"

#include <cmath>

#include <ceres/ceres.h>

#include "tenax/common/result.h"

namespace tenax {
namespace {

// r = √Ω [t_E; 2 vec(q_E); log s_E], E = S_ij⁻¹ · S_i · S_j⁻¹; optionally times a switch.
struct Sim3EdgeResidual {
  Sim3EdgeResidual(const Sim3& S_i_j, const Matrix7d& sqrt_information)
      : q_m(S_i_j.rotation()), t_m(S_i_j.translation()), log_s_m(std::log(S_i_j.scale())), sqrt_info(sqrt_information) {}

  template <typename T>
  void Error(const T* qi, const T* ti, const T* li, const T* qj, const T* tj, const T* lj, T* r) const {
    using Quat = Eigen::Quaternion<T>;
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Quat> q_i(qi), q_j(qj);
    const Eigen::Map<const Vec3> t_i(ti), t_j(tj);
    const T s_i = exp(li[0]), s_j = exp(lj[0]);
    // S_i · S_j⁻¹ = (q_i q_j⁻¹, t_i − (s_i/s_j) R_i R_j⁻¹ t_j, s_i / s_j)
    const Quat q_est = q_i * q_j.conjugate();
    const Vec3 t_est = t_i - (s_i / s_j) * (q_est * t_j);
    // E = S_ij⁻¹ · est = (q_m⁻¹ q_est, (1/s_m) R_m⁻¹ (t_est − t_m), s_est / s_m)
    const Quat q_m_inv = q_m.conjugate().template cast<T>();
    const Quat q_e = q_m_inv * q_est;
    const Vec3 t_e = T(std::exp(-log_s_m)) * (q_m_inv * (t_est - t_m.template cast<T>()));
    Eigen::Matrix<T, 7, 1> e;
    e << t_e, T(2.0) * q_e.vec(), li[0] - lj[0] - T(log_s_m);
    Eigen::Map<Eigen::Matrix<T, 7, 1>> out(r);
    out = sqrt_info.template cast<T>() * e;
  }

  template <typename T>
  bool operator()(const T* qi, const T* ti, const T* li, const T* qj, const T* tj, const T* lj, T* r) const {
    Error(qi, ti, li, qj, tj, lj, r);
    return true;
  }

  Eigen::Quaterniond q_m;
  Eigen::Vector3d t_m;
  double log_s_m;
  Matrix7d sqrt_info;
};

struct SwitchedSim3EdgeResidual {
  explicit SwitchedSim3EdgeResidual(Sim3EdgeResidual edge) : edge(std::move(edge)) {}
  template <typename T>
  bool operator()(const T* qi, const T* ti, const T* li, const T* qj, const T* tj, const T* lj, const T* s,
                  T* r) const {
    edge.Error(qi, ti, li, qj, tj, lj, r);
    for (int k = 0; k < 7; ++k) r[k] *= s[0];
    return true;
  }
  Sim3EdgeResidual edge;
};

struct SwitchPrior {
  explicit SwitchPrior(double sigma) : inv_sigma(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* s, T* r) const {
    r[0] = T(inv_sigma) * (T(1.0) - s[0]);
    return true;
  }
  double inv_sigma;
};

Matrix7d SqrtInformation(const Matrix7d& information) {
  // Upper-triangular L^T with L L^T = Ω, so that |L^T e|² = eᵀ Ω e.
  const Eigen::LLT<Matrix7d> llt(0.5 * (information + information.transpose()));
  return llt.matrixU();
}

}  // namespace

const char* LoopRobustnessName(LoopRobustness r) {
  switch (r) {
    case LoopRobustness::kNone:
      return "none";
    case LoopRobustness::kSwitchable:
      return "switchable";
    case LoopRobustness::kCauchy:
      return "cauchy";
  }
  return "?";
}

std::optional<LoopRobustness> ParseLoopRobustness(const std::string& name) {
  for (LoopRobustness r : {LoopRobustness::kNone, LoopRobustness::kSwitchable, LoopRobustness::kCauchy}) {
    if (name == LoopRobustnessName(r)) return r;
  }
  return std::nullopt;
}

void PoseGraph::AddVertex(int id, const Sim3& S_K_M, bool fixed) {
  Vertex v;
  v.q = S_K_M.rotation().coeffs();
  v.t = S_K_M.translation();
  v.log_s = std::log(S_K_M.scale());
  v.fixed = fixed;
  vertices_[id] = v;
}

int PoseGraph::AddEdge(const PoseGraphEdge& edge) {
  TENAX_CHECK(vertices_.count(edge.i) && vertices_.count(edge.j), "pose graph edge between unknown vertices");
  edges_.push_back(edge);
  switches_.push_back(1.0);
  return static_cast<int>(edges_.size()) - 1;
}

Sim3 PoseGraph::vertex(int id) const {
  const Vertex& v = vertices_.at(id);
  return Sim3(Eigen::Quaterniond(v.q.w(), v.q.x(), v.q.y(), v.q.z()), v.t, std::exp(v.log_s));
}

PoseGraphReport PoseGraph::Optimize(const PoseGraphOptions& o) {
  PoseGraphReport report;
  if (vertices_.empty()) return report;
  ceres::Problem problem;
  for (size_t k = 0; k < edges_.size(); ++k) {
    const PoseGraphEdge& e = edges_[k];
    Vertex& a = vertices_.at(e.i);
    Vertex& b = vertices_.at(e.j);
    Sim3EdgeResidual residual(e.S_i_j, SqrtInformation(e.information));
    const bool loop = e.kind == PoseGraphEdge::kLoop;
    report.loops += loop;
    if (loop && o.loops == LoopRobustness::kSwitchable) {
      auto* cost = new ceres::AutoDiffCostFunction<SwitchedSim3EdgeResidual, 7, 4, 3, 1, 4, 3, 1, 1>(
          new SwitchedSim3EdgeResidual(residual));
      problem.AddResidualBlock(cost, nullptr, a.q.data(), a.t.data(), &a.log_s, b.q.data(), b.t.data(), &b.log_s,
                               &switches_[k]);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SwitchPrior, 1, 1>(new SwitchPrior(o.switch_prior_sigma)),
                               nullptr, &switches_[k]);
      problem.SetParameterLowerBound(&switches_[k], 0, 0.0);
      problem.SetParameterUpperBound(&switches_[k], 0, 1.0);
    } else {
      auto* cost = new ceres::AutoDiffCostFunction<Sim3EdgeResidual, 7, 4, 3, 1, 4, 3, 1>(new Sim3EdgeResidual(residual));
      ceres::LossFunction* loss = loop && o.loops == LoopRobustness::kCauchy ? new ceres::CauchyLoss(o.cauchy_scale) : nullptr;
      problem.AddResidualBlock(cost, loss, a.q.data(), a.t.data(), &a.log_s, b.q.data(), b.t.data(), &b.log_s);
    }
  }
  bool any_fixed = false;
  for (auto& [id, v] : vertices_) {
    if (!problem.HasParameterBlock(v.q.data())) continue;
    problem.SetManifold(v.q.data(), new ceres::EigenQuaternionManifold);
    if (v.fixed) {
      any_fixed = true;
      problem.SetParameterBlockConstant(v.q.data());
      problem.SetParameterBlockConstant(v.t.data());
      problem.SetParameterBlockConstant(&v.log_s);
    }
  }
  if (!any_fixed) {
    // The gauge: without a fixed vertex the graph floats (7 degrees of freedom); hold the first.
    for (auto& [id, v] : vertices_) {
      if (!problem.HasParameterBlock(v.q.data())) continue;
      problem.SetParameterBlockConstant(v.q.data());
      problem.SetParameterBlockConstant(v.t.data());
      problem.SetParameterBlockConstant(&v.log_s);
      break;
    }
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = o.threads;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  for (auto& [id, v] : vertices_) v.q.normalize();
  report.initial_cost = summary.initial_cost;
  report.final_cost = summary.final_cost;
  report.iterations = static_cast<int>(summary.iterations.size());
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  for (size_t k = 0; k < edges_.size(); ++k) {
    report.loops_switched_off += edges_[k].kind == PoseGraphEdge::kLoop && switches_[k] < 0.5;
  }
  return report;
}

}  // namespace tenax
