#include "tenax/vlm/pose_graph.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace tenax {
namespace {

// Keyframes on a circle (radius 3 m), each looking along its direction of travel.
std::vector<SE3> CirclePoses(int n) {
  std::vector<SE3> T_W_K;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * M_PI * k / n;
    const Eigen::Quaterniond q(Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ()));
    T_W_K.emplace_back(q, Eigen::Vector3d(3.0 * std::cos(a), 3.0 * std::sin(a), 0.0));
  }
  return T_W_K;
}

struct DriftedGraph {
  std::vector<SE3> truth;      // T_W_K
  std::vector<Sim3> drifted;   // S_K_M from monocular odometry whose steps grow by `drift` each
  double scale_at_end = 1.0;   // map units per metre at the last keyframe
};

// Odometry with scale drift: each step's length is multiplied by drift^k; rotations are exact.
DriftedGraph MakeDrifted(int n, double drift) {
  DriftedGraph g;
  g.truth = CirclePoses(n);
  Eigen::Vector3d c = g.truth[0].translation();
  double s = 1.0;
  for (int k = 0; k < n; ++k) {
    if (k > 0) {
      s *= drift;
      c += s * (g.truth[k].translation() - g.truth[k - 1].translation());
    }
    g.drifted.push_back(Sim3(SE3(g.truth[k].rotation(), c).Inverse()));
  }
  g.scale_at_end = s;
  return g;
}

// Sequential edges from the odometry, and the loop last -> first as a loop constraint measures it:
// the true relative pose, in the first keyframe's (true) units, with the map-scale ratio.
PoseGraph BuildGraph(const DriftedGraph& g) {
  PoseGraph pg;
  const int n = static_cast<int>(g.drifted.size());
  for (int k = 0; k < n; ++k) pg.AddVertex(k, g.drifted[k], k == 0);
  for (int k = 1; k < n; ++k) {
    pg.AddEdge({k - 1, k, g.drifted[k - 1] * g.drifted[k].Inverse(), Matrix7d::Identity(), PoseGraphEdge::kSequential});
  }
  const SE3 T_0_last = g.truth[0].Inverse() * g.truth[n - 1];
  const Sim3 S_0_last(T_0_last.rotation(), T_0_last.translation(), 1.0 / g.scale_at_end);
  pg.AddEdge({0, n - 1, S_0_last, 10.0 * Matrix7d::Identity(), PoseGraphEdge::kLoop});
  return pg;
}

double PositionRmse(const PoseGraph& pg, const std::vector<SE3>& truth) {
  double sum = 0.0;
  for (size_t k = 0; k < truth.size(); ++k) {
    const Eigen::Vector3d c = pg.vertex(static_cast<int>(k)).Inverse().translation();
    sum += (c - truth[k].translation()).squaredNorm();
  }
  return std::sqrt(sum / truth.size());
}

TEST(PoseGraph, ALoopCorrectsScaleDrift) {
  const DriftedGraph g = MakeDrifted(40, 1.01);
  PoseGraph pg = BuildGraph(g);
  const double before = PositionRmse(pg, g.truth);
  const PoseGraphReport r = pg.Optimize(PoseGraphOptions{});
  const double after = PositionRmse(pg, g.truth);
  EXPECT_GT(before, 0.5);           // 47 % scale drift over the circle
  EXPECT_LT(after, 0.1 * before) << "before " << before << " after " << after;
  EXPECT_LT(r.final_cost, r.initial_cost);
  // The last keyframe's vertex now carries the drift the loop measured: metres of the corrected
  // map to its own (inflated) units.
  EXPECT_NEAR(pg.vertex(39).scale(), g.scale_at_end, 0.05);
  EXPECT_EQ(r.loops_switched_off, 0);
  EXPECT_GT(pg.switch_value(39), 0.9);
}

TEST(PoseGraph, SwitchesTurnOffPlantedFalseLoops) {
  const DriftedGraph g = MakeDrifted(40, 1.01);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> pick(0, 39);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto build = [&](bool with_false) {
    PoseGraph pg = BuildGraph(g);
    rng.seed(5);
    for (int f = 0; with_false && f < 8; ++f) {
      int i = pick(rng), j = pick(rng);
      if (std::abs(i - j) < 5) j = (i + 20) % 40;
      // A wrong pair: a plausible-looking but false relative pose (as a mismatched place would give).
      const Sim3 wrong(Eigen::Quaterniond(Eigen::AngleAxisd(u(rng), Eigen::Vector3d::UnitZ())),
                       Eigen::Vector3d(u(rng), u(rng), 0.0), 1.0);
      pg.AddEdge({i, j, wrong, 10.0 * Matrix7d::Identity(), PoseGraphEdge::kLoop});
    }
    return pg;
  };
  PoseGraph clean = build(false);
  clean.Optimize(PoseGraphOptions{});
  const double clean_rmse = PositionRmse(clean, g.truth);

  PoseGraph switched = build(true);
  const PoseGraphReport r = switched.Optimize(PoseGraphOptions{});
  const double switched_rmse = PositionRmse(switched, g.truth);
  EXPECT_GE(r.loops_switched_off, 7) << "of 8 false loops";
  EXPECT_GT(switched.switch_value(39), 0.5);  // the true loop stays on
  EXPECT_LT(switched_rmse, 1.1 * clean_rmse + 0.02) << switched_rmse << " vs " << clean_rmse;

  PoseGraphOptions plain;
  plain.loops = LoopRobustness::kNone;
  PoseGraph unprotected = build(true);
  unprotected.Optimize(plain);
  EXPECT_GT(PositionRmse(unprotected, g.truth), 3.0 * switched_rmse);  // the false loops bend the map
}

TEST(PoseGraph, SameGraphSameResult) {
  const DriftedGraph g = MakeDrifted(20, 1.02);
  PoseGraph a = BuildGraph(g), b = BuildGraph(g);
  a.Optimize(PoseGraphOptions{});
  b.Optimize(PoseGraphOptions{});
  for (int k = 0; k < 20; ++k) EXPECT_EQ(a.vertex(k).Matrix(), b.vertex(k).Matrix());
}

}  // namespace
}  // namespace tenax
