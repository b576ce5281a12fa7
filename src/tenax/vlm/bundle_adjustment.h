#pragma once
// Reprojection-error optimisation with Ceres: motion-only refinement of one camera pose against
// fixed points, and (local) bundle adjustment of several poses and points together. Poses are
// T_C_W (world to camera, OpenCV axes); observations are normalized image coordinates (z = 1) and
// residuals are scaled by a focal length, so thresholds are in pixels. Robust (Huber) loss.
// Optionally the ground robot's motion prior (ground_motion_prior.h) ties pairs of poses.
//
//   BaProblem p;  p.poses = {...}; p.points = {...}; p.observations = {{pose, point, x}, ...};
//   BaStats s = SolveBundleAdjustment(&p, BaOptions{});

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Dense>

#include "tenax/geometry/se3.h"
#include "tenax/vlm/ground_motion_prior.h"

namespace tenax {

struct BaOptions {
  double focal_px = 500.0;
  double huber_px = 2.5;
  int max_iterations = 10;
  int threads = 1;
};

struct BaStats {
  double initial_rmse_px = 0.0, final_rmse_px = 0.0;
  int iterations = 0;
  bool converged = false;
};

struct BaProblem {
  struct Observation {
    int pose = 0, point = 0;
    Eigen::Vector2d x;  // normalized
  };
  std::vector<SE3> poses;        // T_C_W
  std::vector<bool> pose_fixed;  // same size as poses (missing = free)
  std::vector<Eigen::Vector3d> points;
  std::vector<bool> point_fixed;
  std::vector<Observation> observations;
  std::vector<double> residual_px;  // per observation, after solving
  // Pairs of poses (a before b, dt seconds apart) that the ground motion prior ties, when
  // ground.enabled; its rise and slide count only when `metric` (the poses' units are metres).
  struct MotionPair {
    int pose_a = 0, pose_b = 0;
    double dt = 0.0;
  };
  std::vector<MotionPair> motion_pairs;
  GroundMotionPrior ground;
  bool metric = false;
  // The map's up direction in its frame, when known and ground.enabled: each free pose's camera up
  // axis (-ground.FloorNormalInCamera()) is tied to it (ground.sigma_level_deg).
  std::optional<Eigen::Vector3d> up_W;
  // Measured lengths between two poses' camera centres, in the poses' units, each with its
  // standard deviation (the floor's motion between keyframes: floor_scale.h). Huber beyond 3 sigma.
  struct Baseline {
    int pose_a = 0, pose_b = 0;
    double length = 0.0, sigma = 0.0;
  };
  std::vector<Baseline> baselines;
};

// The previous frame's pose for a motion-only refinement under the ground motion prior.
struct PreviousPose {
  SE3 T_C_W;
  double dt = 0.0;  // seconds from it to the refined pose
  GroundMotionPrior ground;
  bool metric = false;
  std::optional<Eigen::Vector3d> up_W;  // the map's up (BaProblem::up_W)
};

BaStats SolveBundleAdjustment(BaProblem* problem, const BaOptions& options);

// Motion-only: refines T_C_W against fixed points; fills `residual_px` per pair when given. With
// `previous` (and its prior enabled), the ground motion prior ties the pose to that fixed one.
BaStats RefinePose(SE3* T_C_W, const std::vector<Eigen::Vector3d>& points_W, const std::vector<Eigen::Vector2d>& x,
                   const BaOptions& options, std::vector<double>* residual_px = nullptr,
                   const PreviousPose* previous = nullptr);

// The information matrix JᵀJ (σ = 1 px) of T_C_W observed through these fixed points, in Ceres's
// tangent space: rotation as EigenQuaternionManifold's left perturbation, then translation.
Eigen::Matrix<double, 6, 6> PoseInformation(const SE3& T_C_W, const std::vector<Eigen::Vector3d>& points_W,
                                            const std::vector<Eigen::Vector2d>& x, double focal_px);

}  // namespace tenax
