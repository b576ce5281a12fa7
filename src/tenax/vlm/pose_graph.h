#pragma once
// A Sim(3) pose graph over keyframes (paper Sec. 4.2), solved with Ceres: vertices are keyframe
// poses S_K_M (submap frame M to keyframe K, with scale, so that monocular scale drift can be
// corrected), edges are relative measurements S_i_j = S_i_M · S_j_M⁻¹ with a 7 × 7 information
// matrix. Loop edges can be switchable (Sünderhauf and Protzel, "Switchable constraints for
// robust pose graph SLAM", IROS 2012): a switch variable s ∈ [0, 1] per loop scales its residual
// and a prior (1 − s)/σ pulls it to 1, so a loop that contradicts the rest of the graph turns
// itself off. A robust loss (Cauchy) on loop edges is the alternative.
//
//   PoseGraph g;
//   g.AddVertex(0, S_0_M, /*fixed=*/true);  g.AddVertex(1, S_1_M);
//   g.AddEdge({0, 1, S_0_1, info, PoseGraphEdge::kSequential});
//   PoseGraphReport r = g.Optimize(PoseGraphOptions{});
//
// Residual of an edge (i, j): E = S_ij_meas⁻¹ · S_i_M · S_j_M⁻¹, r = √Ω [t_E; 2·vec(q_E); log s_E]
// (the Ceres pose-graph example's error, with the log-scale added): zero when the measurement
// holds, near the sim(3) logarithm for small errors.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tenax/geometry/se3.h"

namespace tenax {

using Matrix7d = Eigen::Matrix<double, 7, 7>;

struct PoseGraphEdge {
  enum Kind { kSequential, kLoop };
  int i = -1, j = -1;
  Sim3 S_i_j;  // measured: maps points of keyframe j into keyframe i
  Matrix7d information = Matrix7d::Identity();  // order: translation, rotation, log-scale
  Kind kind = kSequential;
};

enum class LoopRobustness { kNone, kSwitchable, kCauchy };
const char* LoopRobustnessName(LoopRobustness r);  // "none", "switchable", "cauchy"
std::optional<LoopRobustness> ParseLoopRobustness(const std::string& name);

struct PoseGraphOptions {
  LoopRobustness loops = LoopRobustness::kSwitchable;
  double switch_prior_sigma = 1.0;  // of the switch prior; Sünderhauf and Protzel use 1
  double cauchy_scale = 1.0;        // residual units (whitened)
  int max_iterations = 100;
  int threads = 1;
};

struct PoseGraphReport {
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
  int loops = 0;
  int loops_switched_off = 0;  // switch below 0.5 after solving
};

class PoseGraph {
 public:
  void AddVertex(int id, const Sim3& S_K_M, bool fixed = false);
  // Returns the edge's index (for its switch). Both vertices must exist.
  int AddEdge(const PoseGraphEdge& edge);
  PoseGraphReport Optimize(const PoseGraphOptions& options);

  Sim3 vertex(int id) const;
  bool has_vertex(int id) const { return vertices_.count(id) > 0; }
  // The switch of a loop edge after the last Optimize (1 before; 1 for edges that have none).
  double switch_value(int edge) const { return switches_.at(edge); }
  const std::vector<PoseGraphEdge>& edges() const { return edges_; }
  int vertex_count() const { return static_cast<int>(vertices_.size()); }

 private:
  struct Vertex {
    Eigen::Vector4d q;   // Eigen order x, y, z, w
    Eigen::Vector3d t;
    double log_s = 0.0;
    bool fixed = false;
  };
  std::map<int, Vertex> vertices_;
  std::vector<PoseGraphEdge> edges_;
  std::vector<double> switches_;
};

}  // namespace tenax
