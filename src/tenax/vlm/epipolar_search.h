#pragma once
// Matches between the free keypoints of two keyframes whose relative pose is known, for
// triangulating new map points (ORB-SLAM's SearchForTriangulation): a keypoint of A may only match
// a keypoint of B that lies on its epipolar line in B, at a comparable pyramid level, away from
// the epipole (where depth is ill-conditioned), with a descriptor close enough and clearly better
// than the second-best candidate on the line. Each keypoint of B keeps its best partner.
//
//   EpipolarView a{&kf_a.features, x_a, free_a}, b{&kf_b.features, x_b, free_b};
//   for (auto [i, j] : MatchAlongEpipolarLines(a, b, T_B_A, focal_px, 1.2f, {})) Triangulate(i, j);
//
// Written by hand: OpenCV's matchers know no epipolar constraint, and the line test with the
// descriptor test is a short loop over B's keypoints.

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tenax/geometry/se3.h"
#include "tenax/vlm/features.h"

namespace tenax {

struct EpipolarSearchOptions {
  // A candidate lies within this of the line, pixels at focal_px, times scale_factor^octave of
  // B's keypoint (sqrt of chi-square 3.84: 95 % of 1-pixel noise on one axis).
  double max_line_distance_px = 1.96;
  // Keypoints of B closer than this to the epipole (pixels, times scale_factor^octave) are left out.
  double min_epipole_distance_px = 10.0;
  int max_descriptor_distance = 50;  // bits
  double ratio = 0.8;                // best below ratio x second-best on the line
  int max_octave_difference = 1;
};

// One keyframe's side: its features, the normalized coordinates of every keypoint and which
// keypoints may be matched (free: not yet a map point's). All three have one entry per keypoint.
struct EpipolarView {
  const Features* features = nullptr;
  const std::vector<Eigen::Vector2d>* x = nullptr;
  const std::vector<std::uint8_t>* free = nullptr;
};

// Pairs (keypoint of A, keypoint of B), A's index ascending. T_B_A maps A's camera frame into
// B's. Nothing comes back when the two centres coincide (no epipolar geometry).
std::vector<std::pair<int, int>> MatchAlongEpipolarLines(const EpipolarView& a, const EpipolarView& b, const SE3& T_B_A,
                                                         double focal_px, float scale_factor,
                                                         const EpipolarSearchOptions& options = {});

}  // namespace tenax
