#pragma once
// The ground-robot prior for relocalisation: a camera fixed on a robot that drives on a floor
// only turns about the floor's normal and stays at one height, so a query image taken from the
// same robot differs from a map keyframe by a heading and a position on the floor — 3 degrees of
// freedom, not 6. Two 2-D–3-D correspondences determine such a pose (P3P needs three, plus a
// fourth to choose among its roots), which makes RANSAC workable at the inlier ratios that
// descriptor matching without a ratio test gives on repeated textures (a few per cent).
//
//   CameraUp up = EstimateCameraUp(S_M_K, submap_of_keyframe);       // once per map
//   if (up.planar) {
//     PlanarPose p = SolvePlanarPoseRansac(p_K, x_Q, up.up_C, {.threshold_px = 4, .focal_px = f});
//     if (p.ok) Use(p.T_Q_K);   // query camera <- keyframe camera, in the keyframe's units
//   }
//
// Written by hand: OpenCV's and OpenGV's solvers are for the general 6-DoF (or known-rotation)
// case; the planar two-point solver is a few lines.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "tenax/geometry/se3.h"

namespace tenax {

// The camera's up direction in its own frame (the floor's normal, seen from the camera), from
// the keyframes: the rotation between two keyframes of one submap that differ in heading is a
// turn about that axis (expressed in either camera's frame). The axes of keyframe pairs that
// turned by more than min_turn_deg are averaged (weighted by the angle, signed against the
// image's y axis, which points down). The motion is planar when those axes agree (median
// deviation ≤ max_axis_deviation_deg) and the pairs' displacements lie in the plane (median
// elevation ≤ max_elevation_deg) — a ground robot; a hand-held camera is not.
struct CameraUp {
  Eigen::Vector3d up_C = -Eigen::Vector3d::UnitY();
  bool planar = false;
  int turns = 0;                      // keyframe pairs that turned enough to give an axis
  double axis_deviation_deg = 180.0;  // median angle between a pair's axis and up_C
  double elevation_deg = 90.0;        // median angle of a pair's displacement out of the plane
};

struct CameraUpOptions {
  double min_turn_deg = 10.0;
  int pair_span = 10;  // each keyframe is paired with the next pair_span keyframes of its submap
  int min_turns = 5;
  double max_axis_deviation_deg = 5.0;
  double max_elevation_deg = 5.0;
};

// S_M_K: camera → submap frame per keyframe, in keyframe order; submap: the submap of each.
CameraUp EstimateCameraUp(const std::vector<Sim3>& S_M_K, const std::vector<int>& submap,
                          const CameraUpOptions& options = {});

struct PlanarPoseOptions {
  double threshold_px = 4.0;  // inlier: reprojection error below this, pixels at focal_px
  double focal_px = 500.0;
  int iterations = 3000;
  int min_inliers = 10;
  // A sample's point whose bearing is closer to the horizon than this gives no distance.
  double min_elevation_deg = 2.0;
  uint64_t seed = 0;  // the sampler's (deterministic)
};

struct PlanarPose {
  bool ok = false;
  SE3 T_Q_K;                 // keyframe camera → query camera
  std::vector<int> inliers;  // indices into the correspondences
};

// p_K: 3-D points in the keyframe's camera frame; x_Q: their normalized image coordinates in the
// query; up_K: the up direction in the keyframe's camera frame (the query's camera is the same
// camera turned about it, at the same height).
PlanarPose SolvePlanarPoseRansac(const std::vector<Eigen::Vector3d>& p_K, const std::vector<Eigen::Vector2d>& x_Q,
                                 const Eigen::Vector3d& up_K, const PlanarPoseOptions& options);

// How far the pose T_Q_K is from the planar prior: the tilt of the query's up axis against the
// keyframe's (degrees) and the height of the query's centre above the keyframe's along up_K (in
// the keyframe's units).
struct PlanarDeviation {
  double tilt_deg = 0.0;
  double height = 0.0;
};
PlanarDeviation DeviationFromPlanar(const SE3& T_Q_K, const Eigen::Vector3d& up_K);

}  // namespace tenax
