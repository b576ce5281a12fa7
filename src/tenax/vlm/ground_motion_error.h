#pragma once
// The ground motion prior's error (ground_motion_prior.h) as a template for Ceres's automatic
// differentiation; included by .cc files only (Ceres is a private dependency of the module).

#include <cmath>

#include <ceres/rotation.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "tenax/geometry/se3.h"

namespace tenax {

// The base's roll, pitch (radians), rise and slide (map units) from camera pose a to camera pose
// b, both T_C_W, with the camera at T_B_C on the base. T is double or a Ceres Jet; q are
// quaternions in Eigen's order (x, y, z, w), t translations.
template <typename T>
void GroundMotionErrorT(const T* q_a, const T* t_a, const T* q_b, const T* t_b, const SE3& T_B_C, T* e) {
  using Quat = Eigen::Quaternion<T>;
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  const Eigen::Map<const Quat> R_a(q_a), R_b(q_b);
  const Eigen::Map<const Vec3> p_a(t_a), p_b(t_b);
  const Quat R_B_C = T_B_C.rotation().cast<T>();
  const Vec3 t_B_C = T_B_C.translation().cast<T>();
  // T_Ca_Cb = T_Ca_W * T_Cb_W^-1, then T_Ba_Bb = T_B_C * T_Ca_Cb * T_B_C^-1.
  const Quat R_ab = R_a * R_b.conjugate();
  const Vec3 t_ab = p_a - R_ab * p_b;
  const Quat R_base = R_B_C * R_ab * R_B_C.conjugate();
  const Vec3 t_base = R_B_C * t_ab + t_B_C - R_base * t_B_C;
  const T wxyz[4] = {R_base.w(), R_base.x(), R_base.y(), R_base.z()};
  T aa[3];
  ceres::QuaternionToAngleAxis(wxyz, aa);
  using std::cos;
  using std::sin;
  const T half = aa[2] / T(2);
  e[0] = aa[0];
  e[1] = aa[1];
  e[2] = t_base.z();
  e[3] = t_base.y() * cos(half) - t_base.x() * sin(half);
}

}  // namespace tenax
