#pragma once
// A camera that only turns about its optical centre (or stands still) sees every point move by
// one rotation of its bearing, whatever its depth: b_C = R_C_R b_R. Before a monocular map can
// begin (two-view initialisation needs parallax), such frames still have an orientation — the
// no-drift answer for a camera that stands still, and the heading of one that turns in place.
//
//   PureRotation fit = FitPureRotation(bearings_R, bearings_C, {.threshold_rad = 2.0 / fx});
//   if (fit.ok) Use(fit.R_C_R);   // else the tracks hold parallax: the camera moved
//
// Written by hand: OpenCV and Eigen solve the rotation of point sets about their centroids
// (Kabsch/Umeyama with translation) and homographies with 8 degrees of freedom, which also fit a
// plane seen from a moving camera; the rotation-only RANSAC is a few lines around a 3x3 SVD.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tenax {

struct PureRotationOptions {
  double threshold_rad = 0.004;  // inlier: angle between b_C and R b_R below this (2 px at 500 px)
  int iterations = 100;
  // The fit holds when at least this share of the pairs, and min_inliers of them, are inliers:
  // a moving camera's parallax leaves the far points fitting and the near ones out.
  double min_inlier_share = 0.8;
  int min_inliers = 20;
};

struct PureRotation {
  bool ok = false;
  Eigen::Quaterniond R_C_R = Eigen::Quaterniond::Identity();  // reference bearings -> current
  int inliers = 0;
  double rms_rad = 0.0;  // angular residual over the inliers
};

// bearings_R[i] and bearings_C[i]: one point's bearing in the reference and the current camera
// (any length; normalised here). Deterministic (a fixed seed).
PureRotation FitPureRotation(const std::vector<Eigen::Vector3d>& bearings_R,
                             const std::vector<Eigen::Vector3d>& bearings_C, const PureRotationOptions& options = {});

}  // namespace tenax
