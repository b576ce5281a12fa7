#pragma once
// PnP RANSAC on normalized image coordinates (OpenCV's solvePnPRansac with identity intrinsics, so
// distortion is undone once) whose inliers must lie in front of the camera: OpenCV's inlier test
// ignores depth, and a mirrored pose "explaining" points behind the camera was seen on planar
// structure. Shared by frame tracking and constraint verification.
//
//   PnpInFront r = SolvePnpInFront(points_W, x, {.threshold_px = 2.5, .focal_px = f});
//   if (r.ok) Use(r.T_C_W, r.inliers);

#include <vector>

#include <Eigen/Core>

#include "tenax/geometry/se3.h"

namespace tenax {

struct PnpOptions {
  double threshold_px = 2.5;  // RANSAC inlier threshold, pixels at focal_px
  double focal_px = 500.0;
  int iterations = 100;
  int method = 0;             // a cv::SolvePnPMethod (0: SOLVEPNP_ITERATIVE)
  int min_inliers = 6;        // fewer RANSAC inliers: not ok
  // > 0: also drop inliers whose reprojection under the returned pose (which OpenCV refines after
  // its inlier test) exceeds this many pixels.
  double recheck_px = 0.0;
};

struct PnpInFront {
  bool ok = false;        // RANSAC succeeded with at least min_inliers
  int ransac_inliers = 0; // OpenCV's inlier count
  SE3 T_C_W;
  std::vector<int> inliers;  // indices of RANSAC inliers in front of the camera (and rechecked)
};

PnpInFront SolvePnpInFront(const std::vector<Eigen::Vector3d>& points_W, const std::vector<Eigen::Vector2d>& x,
                           const PnpOptions& options);

}  // namespace tenax
