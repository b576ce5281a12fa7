#pragma once
// Rigid transforms SE(3) and similarities Sim(3) on Eigen. Naming follows DESIGN.md: T_a_b maps a
// point in frame b into frame a (p_a = T_a_b * p_b); S_a_b likewise for similarities. Tangent
// vectors are ordered translation first: se(3) = [rho; phi], sim(3) = [rho; phi; sigma] with
// phi the rotation vector (radians) and sigma = log(scale).
//
//   SE3 T_W_C(q, t);
//   Eigen::Vector3d p_W = T_W_C * p_C;
//   SE3 T_C_W = T_W_C.Inverse();
//   SE3 halfway = Interpolate(T_W_A, T_W_B, 0.5);

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tenax {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector7d = Eigen::Matrix<double, 7, 1>;

// The skew-symmetric matrix of v: Hat(v) * w = v x w.
Eigen::Matrix3d Hat(const Eigen::Vector3d& v);
// Rotation from a rotation vector (axis * angle, radians) and back; Log returns angles in [0, pi].
Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& phi);
Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q);

// A rigid transform: p -> R p + t. The quaternion is kept unit-norm.
class SE3 {
 public:
  SE3() : q_(Eigen::Quaterniond::Identity()), t_(Eigen::Vector3d::Zero()) {}
  SE3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) : q_(q.normalized()), t_(t) {}
  SE3(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) : q_(Eigen::Quaterniond(R).normalized()), t_(t) {}
  // From a 4x4 homogeneous matrix whose top-left block is a rotation.
  static SE3 FromMatrix(const Eigen::Matrix4d& T);

  const Eigen::Quaterniond& rotation() const { return q_; }
  const Eigen::Vector3d& translation() const { return t_; }
  Eigen::Matrix3d R() const { return q_.toRotationMatrix(); }
  Eigen::Matrix4d Matrix() const;

  SE3 Inverse() const;
  SE3 operator*(const SE3& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return q_ * p + t_; }

  // exp: se(3) [rho; phi] -> SE(3); Log is its inverse for rotation angles below pi.
  static SE3 Exp(const Vector6d& xi);
  Vector6d Log() const;

 private:
  Eigen::Quaterniond q_;
  Eigen::Vector3d t_;
};

// A similarity: p -> s R p + t, with s > 0.
class Sim3 {
 public:
  Sim3() : q_(Eigen::Quaterniond::Identity()), t_(Eigen::Vector3d::Zero()), s_(1.0) {}
  Sim3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, double s);
  explicit Sim3(const SE3& T) : q_(T.rotation()), t_(T.translation()), s_(1.0) {}
  // From a 4x4 matrix [sR t; 0 1] (as Eigen::umeyama returns). Aborts when the scale is not positive.
  static Sim3 FromMatrix(const Eigen::Matrix4d& S);

  const Eigen::Quaterniond& rotation() const { return q_; }
  const Eigen::Vector3d& translation() const { return t_; }
  double scale() const { return s_; }
  Eigen::Matrix4d Matrix() const;
  // The rigid part (rotation and translation, scale dropped).
  SE3 Rigid() const { return SE3(q_, t_); }

  Sim3 Inverse() const;
  Sim3 operator*(const Sim3& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return s_ * (q_ * p) + t_; }

  // exp: sim(3) [rho; phi; sigma] -> Sim(3); Log is its inverse for rotation angles below pi.
  static Sim3 Exp(const Vector7d& xi);
  Vector7d Log() const;

 private:
  Eigen::Quaterniond q_;
  Eigen::Vector3d t_;
  double s_;
};

// The geodesic from a (s = 0) to b (s = 1): a * Exp(s * Log(a^-1 b)). Rotation follows the slerp
// path, translation the screw motion. s outside [0, 1] extrapolates.
SE3 Interpolate(const SE3& a, const SE3& b, double s);
Sim3 Interpolate(const Sim3& a, const Sim3& b, double s);

// The matrix W of sim(3)'s exponential, t = W(phi, sigma) * rho (exposed for tests).
Eigen::Matrix3d Sim3W(const Eigen::Vector3d& phi, double sigma);

}  // namespace tenax
