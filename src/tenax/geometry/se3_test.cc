#include "tenax/geometry/se3.h"

#include <gtest/gtest.h>

#include <random>

namespace tenax {
namespace {

Vector6d RandomTwist(std::mt19937& rng, double rot_scale) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi(i) = n(rng);
  xi.tail<3>() *= rot_scale;
  return xi;
}

TEST(SE3, ExpLogRoundTrip) {
  std::mt19937 rng(1);
  for (double rot : {0.0, 1e-9, 1e-4, 0.5, 1.0}) {
    for (int k = 0; k < 50; ++k) {
      const Vector6d xi = RandomTwist(rng, rot);
      if (xi.tail<3>().norm() > 3.0) continue;
      const Vector6d back = SE3::Exp(xi).Log();
      EXPECT_LT((back - xi).norm(), 1e-9) << xi.transpose();
    }
  }
}

TEST(SE3, ComposeInverseIsIdentityAndActsOnPoints) {
  std::mt19937 rng(2);
  const SE3 T = SE3::Exp(RandomTwist(rng, 1.0));
  const SE3 I = T * T.Inverse();
  EXPECT_LT(I.translation().norm(), 1e-12);
  EXPECT_LT(LogSO3(I.rotation()).norm(), 1e-12);
  const Eigen::Vector3d p(0.3, -1.2, 2.0);
  EXPECT_LT((T.Inverse() * (T * p) - p).norm(), 1e-12);
  EXPECT_LT(((T.Matrix() * p.homogeneous()).head<3>() - T * p).norm(), 1e-12);
}

TEST(SE3, ExpMatchesNumericIntegrationOfTheTwist) {
  // exp of [rho; phi] is the flow of the constant body velocity for one second.
  Vector6d xi;
  xi << 0.4, -0.2, 0.9, 0.3, -0.7, 1.1;
  SE3 T;
  const int steps = 20000;
  for (int i = 0; i < steps; ++i) {
    const Vector6d d = xi / steps;
    T = T * SE3(ExpSO3(d.tail<3>()), d.head<3>());
  }
  const SE3 E = SE3::Exp(xi);
  EXPECT_LT((T.translation() - E.translation()).norm(), 1e-4);
  EXPECT_LT(LogSO3(T.rotation().conjugate() * E.rotation()).norm(), 1e-6);
}

TEST(SE3, InterpolationEndsAndMiddle) {
  const SE3 a(ExpSO3(Eigen::Vector3d(0, 0, 0.2)), Eigen::Vector3d(1, 0, 0));
  const SE3 b(ExpSO3(Eigen::Vector3d(0, 0, 1.2)), Eigen::Vector3d(3, 2, 0));
  EXPECT_LT((Interpolate(a, b, 0.0).translation() - a.translation()).norm(), 1e-12);
  EXPECT_LT((Interpolate(a, b, 1.0).translation() - b.translation()).norm(), 1e-12);
  const SE3 mid = Interpolate(a, b, 0.5);
  EXPECT_NEAR(LogSO3(mid.rotation()).z(), 0.7, 1e-12);
}

TEST(Sim3, ExpLogRoundTrip) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double sigma_scale : {0.0, 1e-8, 0.3}) {
    for (double rot : {0.0, 1e-8, 0.7}) {
      for (int k = 0; k < 30; ++k) {
        Vector7d xi;
        xi.head<6>() = RandomTwist(rng, rot);
        xi(6) = sigma_scale * n(rng);
        if (xi.segment<3>(3).norm() > 3.0) continue;
        const Vector7d back = Sim3::Exp(xi).Log();
        EXPECT_LT((back - xi).norm(), 1e-8) << xi.transpose();
      }
    }
  }
}

TEST(Sim3, WMatchesNumericIntegral) {
  // W = integral_0^1 exp(tau sigma) exp(tau Hat(phi)) d tau, by Simpson's rule.
  for (double sigma : {0.0, 0.4, -0.6}) {
    for (const Eigen::Vector3d& phi : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.3, -0.5, 0.8)}) {
      const int n = 2000;
      Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
      for (int i = 0; i <= n; ++i) {
        const double tau = static_cast<double>(i) / n;
        const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        sum += w * std::exp(tau * sigma) * ExpSO3(tau * phi).toRotationMatrix();
      }
      sum /= 3.0 * n;
      EXPECT_LT((sum - Sim3W(phi, sigma)).norm(), 1e-9) << "sigma " << sigma;
    }
  }
}

TEST(Sim3, ComposeInverseAndMatrix) {
  const Sim3 S(ExpSO3(Eigen::Vector3d(0.1, 0.2, -0.3)), Eigen::Vector3d(1, 2, 3), 2.5);
  const Sim3 I = S * S.Inverse();
  EXPECT_NEAR(I.scale(), 1.0, 1e-12);
  EXPECT_LT(I.translation().norm(), 1e-12);
  const Eigen::Vector3d p(1, -1, 0.5);
  EXPECT_LT(((S.Matrix() * p.homogeneous()).head<3>() - S * p).norm(), 1e-12);
  const Sim3 back = Sim3::FromMatrix(S.Matrix());
  EXPECT_NEAR(back.scale(), 2.5, 1e-12);
  const Sim3 mid = Interpolate(Sim3(), S, 0.5);
  EXPECT_NEAR(mid.scale(), std::sqrt(2.5), 1e-12);
}

}  // namespace
}  // namespace tenax
