#include "tenax/geometry/se3.h"

#include <cmath>

#include "tenax/common/result.h"

namespace tenax {
namespace {
constexpr double kSmallAngle = 1e-10;

// V of se(3)'s exponential: t = V(phi) * rho.
Eigen::Matrix3d SE3V(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d W = Hat(phi);
  if (theta < 1e-5) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  const double th2 = theta * theta;
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(theta)) / th2 * W +
         (theta - std::sin(theta)) / (th2 * theta) * W * W;
}
}  // namespace

Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta < kSmallAngle) {
    return Eigen::Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(theta, phi / theta));
}

Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // the shorter way round
  const double vnorm = q.vec().norm();
  if (vnorm < kSmallAngle) return 2.0 * q.vec();
  const double theta = 2.0 * std::atan2(vnorm, q.w());
  return theta * q.vec() / vnorm;
}

SE3 SE3::FromMatrix(const Eigen::Matrix4d& T) {
  return SE3(Eigen::Matrix3d(T.topLeftCorner<3, 3>()), Eigen::Vector3d(T.topRightCorner<3, 1>()));
}

Eigen::Matrix4d SE3::Matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R();
  T.topRightCorner<3, 1>() = t_;
  return T;
}

SE3 SE3::Inverse() const {
  const Eigen::Quaterniond qi = q_.conjugate();
  return SE3(qi, -(qi * t_));
}

SE3 SE3::operator*(const SE3& o) const { return SE3(q_ * o.q_, q_ * o.t_ + t_); }

SE3 SE3::Exp(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  return SE3(ExpSO3(phi), SE3V(phi) * rho);
}

Vector6d SE3::Log() const {
  const Eigen::Vector3d phi = LogSO3(q_);
  Vector6d xi;
  xi.head<3>() = SE3V(phi).lu().solve(t_);
  xi.tail<3>() = phi;
  return xi;
}

Sim3::Sim3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, double s) : q_(q.normalized()), t_(t), s_(s) {
  TENAX_CHECK(s > 0.0 && std::isfinite(s), "Sim3 scale must be positive and finite");
}

Sim3 Sim3::FromMatrix(const Eigen::Matrix4d& S) {
  const Eigen::Matrix3d sR = S.topLeftCorner<3, 3>();
  const double s = std::cbrt(sR.determinant());
  TENAX_CHECK(s > 0.0, "Sim3::FromMatrix: the 3x3 block has no positive scale");
  return Sim3(Eigen::Quaterniond(Eigen::Matrix3d(sR / s)), Eigen::Vector3d(S.topRightCorner<3, 1>()), s);
}

Eigen::Matrix4d Sim3::Matrix() const {
  Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
  S.topLeftCorner<3, 3>() = s_ * q_.toRotationMatrix();
  S.topRightCorner<3, 1>() = t_;
  return S;
}

Sim3 Sim3::Inverse() const {
  const Eigen::Quaterniond qi = q_.conjugate();
  return Sim3(qi, -(qi * t_) / s_, 1.0 / s_);
}

Sim3 Sim3::operator*(const Sim3& o) const { return Sim3(q_ * o.q_, s_ * (q_ * o.t_) + t_, s_ * o.s_); }

Eigen::Matrix3d Sim3W(const Eigen::Vector3d& phi, double sigma) {
  // W = integral_0^1 exp(tau sigma) exp(tau Hat(phi)) d tau, in closed form (Strasdat, 2012,
  // "Local accuracy and global consistency for efficient visual SLAM", App. A), with the series
  // limits for small sigma and small angle.
  const double theta = phi.norm();
  const Eigen::Matrix3d Om = Hat(phi);
  const Eigen::Matrix3d Om2 = Om * Om;
  const double scale = std::exp(sigma);
  constexpr double eps = 1e-6;
  double A, B, C;
  if (std::abs(sigma) < eps) {
    C = 1.0;
    if (theta < eps) {
      A = 0.5;
      B = 1.0 / 6.0;
    } else {
      const double th2 = theta * theta;
      A = (1.0 - std::cos(theta)) / th2;
      B = (theta - std::sin(theta)) / (th2 * theta);
    }
  } else {
    C = (scale - 1.0) / sigma;
    if (theta < eps) {
      const double s2 = sigma * sigma;
      A = ((sigma - 1.0) * scale + 1.0) / s2;
      B = (scale * 0.5 * s2 + scale - 1.0 - sigma * scale) / (s2 * sigma);
    } else {
      const double th2 = theta * theta;
      const double a = scale * std::sin(theta);
      const double b = scale * std::cos(theta);
      const double c = th2 + sigma * sigma;
      A = (a * sigma + (1.0 - b) * theta) / (theta * c);
      B = (C - ((b - 1.0) * sigma + a * theta) / c) / th2;
    }
  }
  return A * Om + B * Om2 + C * Eigen::Matrix3d::Identity();
}

Sim3 Sim3::Exp(const Vector7d& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.segment<3>(3);
  const double sigma = xi(6);
  return Sim3(ExpSO3(phi), Sim3W(phi, sigma) * rho, std::exp(sigma));
}

Vector7d Sim3::Log() const {
  const Eigen::Vector3d phi = LogSO3(q_);
  const double sigma = std::log(s_);
  Vector7d xi;
  xi.head<3>() = Sim3W(phi, sigma).lu().solve(t_);
  xi.segment<3>(3) = phi;
  xi(6) = sigma;
  return xi;
}

SE3 Interpolate(const SE3& a, const SE3& b, double s) {
  return a * SE3::Exp(s * (a.Inverse() * b).Log());
}

Sim3 Interpolate(const Sim3& a, const Sim3& b, double s) {
  return a * Sim3::Exp(s * (a.Inverse() * b).Log());
}

}  // namespace tenax
