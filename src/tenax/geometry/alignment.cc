#include "tenax/geometry/alignment.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <string>

namespace tenax {

Result<Sim3> AlignUmeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                          bool with_scale) {
  if (src.size() != dst.size()) {
    return Error{"alignment: " + std::to_string(src.size()) + " source points but " +
                 std::to_string(dst.size()) + " destination points"};
  }
  if (src.size() < 3) return Error{"alignment: needs at least 3 point pairs, got " + std::to_string(src.size())};
  Eigen::Matrix3Xd A(3, src.size()), B(3, dst.size());
  for (size_t i = 0; i < src.size(); ++i) {
    A.col(i) = src[i];
    B.col(i) = dst[i];
  }
  // Collinear or coincident points leave the rotation about their line undetermined.
  const Eigen::Matrix3Xd centred = A.colwise() - A.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred);
  const Eigen::Vector3d sv = svd.singularValues();
  if (sv(0) < 1e-12 || sv(1) < 1e-9 * sv(0)) {
    return Error{"alignment: the source points are collinear or coincident; the rotation is undetermined"};
  }
  const Eigen::Matrix4d S = Eigen::umeyama(A, B, with_scale);
  if (!S.allFinite()) return Error{"alignment: Eigen::umeyama returned a non-finite transform"};
  return Sim3::FromMatrix(S);
}

double AlignedRmse(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                   const Sim3& S_dst_src) {
  if (src.empty()) return 0.0;
  double sum = 0.0;
  for (size_t i = 0; i < src.size(); ++i) sum += (dst[i] - S_dst_src * src[i]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(src.size()));
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace tenax
