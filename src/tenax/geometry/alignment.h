#pragma once
// Least-squares alignment of two point sets (Umeyama 1991) through Eigen::umeyama.

#include <vector>

#include <Eigen/Core>

#include "tenax/common/result.h"
#include "tenax/geometry/se3.h"

namespace tenax {

// Finds S_dst_src minimising sum |dst_i - S_dst_src * src_i|^2. With `with_scale` false the scale
// is fixed to 1 (an SE(3) alignment). Needs at least 3 pairs that are not collinear; otherwise an
// Error says why.
Result<Sim3> AlignUmeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                          bool with_scale);

// The rotation R that maximises trace(R^T M) (M's projection onto SO(3) through its SVD): the
// last step of Kabsch's method with M = sum b_i a_i^T, and the chordal mean of rotations summed
// into M.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M);

// Root-mean-square of |dst_i - S * src_i| (the absolute trajectory error after alignment).
double AlignedRmse(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                   const Sim3& S_dst_src);

}  // namespace tenax
