#pragma once
// Which of a run's final submaps the camera saw from (nearly) the same pose — by the ground
// truth. Two submaps that never merged either were seen again (the camera stood where the other
// submap's keyframes stood) and recognition or the merge rules missed it, or were never seen
// again from a pose recognition could bridge; this tells the two apart.
//
//   std::vector<SubmapRevisit> r = SubmapRevisits(keyframes, RevisitOptions{});
//   // r[i]: submaps a < b, how many keyframes of one stand near a keyframe of the other
//
// A keyframe stands near another when the distance between the cameras in metres over
// `metres`, plus their relative rotation angle over `degrees`, is at most `near` (the offset that
// `tenax relocalize --diagnose` reports; queries within a quarter of the 1 m + 30° bound were
// located 10 of 11 times in session 21's maps).

#include <vector>

#include "tenax/geometry/se3.h"

namespace tenax {

struct KeyframeTruth {
  int submap = 0;
  SE3 T_W_C;  // the true camera pose
};

struct RevisitOptions {
  double metres = 1.0, degrees = 30.0;
  double near = 0.25;
};

struct SubmapRevisit {
  int a = 0, b = 0;      // submap ids, a < b
  int keyframes = 0;     // keyframes of either submap with a keyframe of the other near them
  double closest = 0.0;  // the smallest offset between a keyframe of a and one of b
};

// Every pair of submaps with at least one keyframe near one of the other, by (a, b).
std::vector<SubmapRevisit> SubmapRevisits(const std::vector<KeyframeTruth>& keyframes, const RevisitOptions& options);

}  // namespace tenax
