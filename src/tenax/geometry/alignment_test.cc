#include "tenax/geometry/alignment.h"

#include <gtest/gtest.h>

#include <random>

namespace tenax {
namespace {

TEST(Umeyama, RecoversAKnownSim3) {
  const Sim3 S_true(ExpSO3(Eigen::Vector3d(0.2, -0.4, 1.3)), Eigen::Vector3d(3.0, -1.0, 0.5), 0.37);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Eigen::Vector3d> src, dst;
  for (int i = 0; i < 100; ++i) {
    src.emplace_back(u(rng), u(rng), u(rng));
    dst.push_back(S_true * src.back());
  }
  const auto S = AlignUmeyama(src, dst, true);
  ASSERT_TRUE(S) << S.error().message;
  EXPECT_NEAR(S->scale(), 0.37, 1e-9);
  EXPECT_LT((S->translation() - S_true.translation()).norm(), 1e-9);
  EXPECT_LT(LogSO3(S->rotation().conjugate() * S_true.rotation()).norm(), 1e-9);
  EXPECT_LT(AlignedRmse(src, dst, *S), 1e-9);
}

TEST(Umeyama, WithoutScaleKeepsScaleOne) {
  const SE3 T(ExpSO3(Eigen::Vector3d(0, 0, 0.5)), Eigen::Vector3d(1, 2, 3));
  std::vector<Eigen::Vector3d> src = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, dst;
  for (const auto& p : src) dst.push_back(T * p);
  const auto S = AlignUmeyama(src, dst, false);
  ASSERT_TRUE(S);
  EXPECT_DOUBLE_EQ(S->scale(), 1.0);
  EXPECT_LT((S->translation() - T.translation()).norm(), 1e-9);
}

TEST(Umeyama, DegenerateInputIsAnError) {
  std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_FALSE(AlignUmeyama(line, line, true));
  EXPECT_FALSE(AlignUmeyama({{0, 0, 0}}, {{0, 0, 0}}, true));
  EXPECT_FALSE(AlignUmeyama(line, {{0, 0, 0}}, true));
}

}  // namespace
}  // namespace tenax
