#include "tenax/vlm/pure_rotation.h"

#include <random>

#include <gtest/gtest.h>

namespace tenax {
namespace {

// Points in front of a reference camera at depths in [near, far], seen again by a camera at
// (R_C_R, t_C_R); `outliers` of the current bearings replaced by random ones.
struct Views {
  std::vector<Eigen::Vector3d> reference, current;
};
Views Observe(const Eigen::Quaterniond& R_C_R, const Eigen::Vector3d& t_C_R, double near, double far, int n,
              int outliers) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-0.5, 0.5), depth(near, far);
  Views v;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_R = depth(rng) * Eigen::Vector3d(xy(rng), xy(rng), 1.0);
    v.reference.push_back(p_R);
    v.current.push_back(i < outliers ? Eigen::Vector3d(xy(rng), xy(rng), 1.0) : Eigen::Vector3d(R_C_R * p_R + t_C_R));
  }
  return v;
}

double AngleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.inverse() * b).angle() * 180.0 / M_PI;
}

TEST(PureRotation, ATurnAboutTheCentreIsFoundDespiteOutliers) {
  const Eigen::Quaterniond R(Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.1, 1.0, 0.05).normalized()));
  const Views v = Observe(R, Eigen::Vector3d::Zero(), 1.0, 10.0, 200, 30);
  const PureRotation fit = FitPureRotation(v.reference, v.current);
  ASSERT_TRUE(fit.ok);
  EXPECT_EQ(fit.inliers, 170);
  EXPECT_LT(AngleDeg(fit.R_C_R, R), 0.01);
}

TEST(PureRotation, ACameraStandingStillKeepsItsOrientation) {
  const Views v = Observe(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), 1.0, 5.0, 100, 0);
  const PureRotation fit = FitPureRotation(v.reference, v.current);
  ASSERT_TRUE(fit.ok);
  EXPECT_LT(AngleDeg(fit.R_C_R, Eigen::Quaterniond::Identity()), 1e-6);
}

// 0.2 m sideways with points 1-3 m away: up to ~11 deg of parallax, which no rotation explains.
TEST(PureRotation, ACameraThatMovedIsNoPureRotation) {
  const Views v = Observe(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.2, 0.0, 0.0), 1.0, 3.0, 100, 0);
  const PureRotation fit = FitPureRotation(v.reference, v.current);
  EXPECT_FALSE(fit.ok) << fit.inliers << " inliers";
}

TEST(PureRotation, TooFewPairsGiveNoFit) {
  const Views v = Observe(Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(), 1.0, 5.0, 10, 0);
  EXPECT_FALSE(FitPureRotation(v.reference, v.current).ok);
}

}  // namespace
}  // namespace tenax
