#pragma once
// Multi-constraint building (paper Sec. 4.1, Fig. 5): for a new keyframe, the constraint to the
// last keyframe and loop-closure constraints to K reference keyframes from place recognition,
// each geometrically verified, built one after the other or in parallel (oneTBB). Each
// constraint is a pure function of two immutable keyframe views, so the serial and parallel
// builds give the same constraints.
//
//   std::vector<Constraint> c = BuildConstraints(camera, current, {&last, &ref1, &ref2}, opts, parallel);
//
// Verification: 2-D features of the new keyframe matched to 3-D map points of the reference (by
// shared map point for the sequential constraint; for a loop by ORB descriptor — nearest
// neighbour, ratio test — for a seed pose, then by projection with it), PnP RANSAC, Ceres
// motion-only refinement of the relative pose; verified when enough inliers remain. The information matrix is JᵀJ of
// the refinement's pixel residuals (σ = 1 px) in the tangent space of T_Ccur_Cref (rotation as a left perturbation,
// then translation). The scale ratio between the two maps comes from the depths of matches that are 3-D in both (needed
// when the two keyframes are in different submaps).

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/geometry/se3.h"

namespace tenax {

// What the constraint builder needs of one keyframe, copied when the keyframe is made.
struct KeyframeView {
  int id = -1;
  int segment = 0;  // the map (submap) the keyframe belongs to
  double t = 0.0;
  SE3 T_C_W;        // in its segment's frame
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;                 // one 32-byte row per keypoint
  std::vector<int> point_of_feature;   // map point id per keypoint, or -1
  std::vector<Eigen::Vector3d> p_C;    // per keypoint: the map point in this camera's frame (when >= 0)
};

enum class ConstraintKind { kSequential, kLoop };
const char* ConstraintKindName(ConstraintKind k);

struct Constraint {
  ConstraintKind kind = ConstraintKind::kSequential;
  int from = -1;  // the new keyframe
  int to = -1;    // the last keyframe or a reference keyframe
  bool verified = false;
  std::string reason;  // why not verified
  int matches = 0;     // 2-D–3-D correspondences tried
  int inliers = 0;
  int projected = 0;   // loops: reference points the seed pose puts in the image (by projection)
  SE3 T_to_from;       // T_Cref_Ccur, in the reference map's units
  double scale = 1.0;  // cur-map units -> ref-map units (S_Cref_Ccur = T_to_from with this scale)
  bool scale_known = false;
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  double rmse_px = 0.0;
  double build_ms = 0.0;
  // The inlier correspondences as (feature of `from`, feature of `to`) — the same map point seen
  // by both keyframes (for re-seeding tracks, and for fusing points when maps merge).
  std::vector<std::pair<int, int>> inlier_features;
  // The same pairs as map point ids (from's, to's), where both features carry a point: two ids for
  // one physical point when the keyframes are in different maps (the back-end fuses them).
  std::vector<std::pair<int, int>> inlier_points;
};

struct ConstraintOptions {
  double ratio = 0.8;           // nearest / second-nearest descriptor distance
  int max_descriptor_distance = 64;
  int min_matches = 20;
  int min_inliers = 30;
  // Loops, in two stages (as ORB-SLAM's loop closing does): a seed pose from the ratio-test
  // matches (at least seed_min_inliers PnP inliers), then every reference point projected with it
  // and matched to the closest-described keypoint within guided_radius_px (at 640 px width);
  // PnP on those must reach min_inliers. 0: one stage only.
  int seed_min_matches = 20;
  int seed_min_inliers = 20;
  double guided_radius_px = 10.0;
  // Rounds of matching by projection after a seed pose (1: one). Each further round projects the
  // points again with the refined pose, within refined_radius_px (at 640 px width), and refines.
  int projection_rounds = 1;
  double refined_radius_px = 4.0;
  double threshold_px = 3.0;
  int ransac_iterations = 200;
  int min_scale_pairs = 10;
};

// `reference` with its local map: its own features first (their indices unchanged), then each
// point of `neighbours` (keyframes of the same map, T_C_W in its frame) that it does not hold, put
// in its camera frame with that neighbour's keypoint and descriptor. A loop verified against it
// has more of the place's points than one keyframe holds (the relocaliser's local maps,
// ORB-SLAM's loop closing over the candidate's covisible keyframes).
KeyframeView WithNeighbourPoints(const KeyframeView& reference,
                                 const std::vector<std::shared_ptr<const KeyframeView>>& neighbours);

// One constraint from `current` to `reference`.
Constraint BuildConstraint(const PinholeCamera& camera, const KeyframeView& current, const KeyframeView& reference,
                           ConstraintKind kind, const ConstraintOptions& options);

// A loop constraint from a seed pose found elsewhere (T_cur_ref, e.g. the relocaliser's planar
// RANSAC): every reference point projected with it and matched, PnP RANSAC on those matches,
// refinement — the second stage of a loop's verification.
Constraint BuildConstraintFromSeed(const PinholeCamera& camera, const KeyframeView& current,
                                   const KeyframeView& reference, const SE3& T_cur_ref,
                                   const ConstraintOptions& options);

// The sequential constraint to references[0] (when `first_is_sequential`) and loop constraints to
// the others, in that order; `parallel` builds them concurrently on oneTBB's threads.
std::vector<Constraint> BuildConstraints(const PinholeCamera& camera, const KeyframeView& current,
                                         const std::vector<std::shared_ptr<const KeyframeView>>& references,
                                         bool first_is_sequential, const ConstraintOptions& options, bool parallel);

}  // namespace tenax
