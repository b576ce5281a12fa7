#pragma once
// Two-view initialisation of a monocular map: from matched normalized image points of two frames,
// the relative pose by model selection between a homography (planar or low-parallax scenes) and
// an essential matrix (general scenes) — neither, when a pure rotation explains the pairs better
// by Torr's GRIC (no parallax) — then triangulation with parallax, cheirality and reprojection
// checks. The translation has unit length (monocular scale is arbitrary).
//
//   auto init = InitializeTwoView(x0, x1, TwoViewOptions{});   // x*: normalized coords (z = 1)
//   if (init) { SE3 T_C1_C0 = init->T_C1_C0; init->points_C0[i] valid when init->good[i]; }

#include <string>
#include <vector>

#include <Eigen/Core>

#include "tenax/common/result.h"
#include "tenax/geometry/se3.h"

namespace tenax {

struct TwoViewOptions {
  double focal_px = 500.0;          // to turn pixel thresholds into normalized ones
  double ransac_threshold_px = 1.5;
  double min_parallax_deg = 1.0;    // median parallax of the triangulated points needed
  int min_points = 50;              // triangulated, checked points needed
  double max_reprojection_px = 4.0;
  // Homography chosen when its inliers are at least this share of (H + E) inliers (as ORB-SLAM's
  // score ratio R_H > 0.45 with inlier counts).
  double homography_ratio = 0.45;
  // Refused when a pure rotation about the camera's centre explains the pairs better than the
  // chosen model by Torr's GRIC (a robust residual sum plus a penalty per parameter and per data
  // dimension): a homography holds every rotation, so on a camera that only turned it fits noise
  // with its 5 extra parameters, and its "parallax" is made of that noise.
  bool refuse_pure_rotation = true;
};

struct TwoViewResult {
  SE3 T_C1_C0;                             // unit translation
  std::vector<Eigen::Vector3d> points_C0;  // per input pair; valid where good[i]
  std::vector<bool> good;
  int triangulated = 0;
  double median_parallax_deg = 0.0;
  bool used_homography = false;
  int inliers_h = 0, inliers_e = 0;
  double gric_h = 0, gric_e = 0, gric_rotation = 0;  // Torr's GRIC of each model (lower is better)
};

// Fails (with the reason) when there are too few pairs, too little parallax, or no model explains
// enough points.
Result<TwoViewResult> InitializeTwoView(const std::vector<Eigen::Vector2d>& x0, const std::vector<Eigen::Vector2d>& x1,
                                        const TwoViewOptions& options);

// Linear (DLT) triangulation of one point from two views given as T_Ci_W; normalized coords.
Eigen::Vector3d TriangulateDlt(const SE3& T_C0_W, const SE3& T_C1_W, const Eigen::Vector2d& x0,
                               const Eigen::Vector2d& x1);

// Parallax angle (rad) at point p_W between the rays from two camera centres.
double ParallaxRad(const Eigen::Vector3d& p_W, const Eigen::Vector3d& c0_W, const Eigen::Vector3d& c1_W);

}  // namespace tenax
