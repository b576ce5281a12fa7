#include "tenax/vlm/ground_scale.h"

#include <random>

#include <gtest/gtest.h>

namespace tenax {
namespace {

TEST(GroundScale, RecoversTheScaleFromTheCameraHeight) {
  // A map in units 3x too small: floor at z = 0, cameras 0.35 m above, everything divided by 3;
  // 20 % of the "floor" points are wrong (off the plane).
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<Eigen::Vector3d> ground, centres;
  for (int i = 0; i < 200; ++i) {
    const double z = i % 5 == 0 ? 0.3 + 0.2 * std::abs(u(rng)) : 0.0;
    ground.emplace_back(u(rng) / 3, u(rng) / 3, z / 3);
  }
  for (int i = 0; i < 5; ++i) centres.emplace_back(0.2 * i / 3, 0.0, 0.35 / 3);
  auto s = EstimateGroundScale(ground, centres, 0.35);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_NEAR(s->scale, 3.0, 0.01);
  EXPECT_NEAR(std::abs(s->plane.z()), 1.0, 1e-3);
}

TEST(GroundScale, RefusesTooFewPointsOrNoPlane) {
  std::vector<Eigen::Vector3d> few(10, Eigen::Vector3d::Zero()), centres{{0, 0, 1}};
  EXPECT_FALSE(EstimateGroundScale(few, centres, 0.35));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<Eigen::Vector3d> cloud;
  for (int i = 0; i < 200; ++i) cloud.emplace_back(u(rng), u(rng), u(rng));
  auto r = EstimateGroundScale(cloud, centres, 0.35);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("plane"), std::string::npos);
  EXPECT_FALSE(EstimateGroundScale(cloud, centres, 0.0));
}

// Before the segment's scale is confirmed any correction goes; after, one beyond the bound only
// when the check before asked for about the same (a collapsed scale), not once (a wrong plane).
TEST(GroundScale, ALargeCorrectionNeedsTheCheckBeforeToAgree) {
  EXPECT_TRUE(MayApplyScaleCorrection(3.4, false, std::nullopt, 2.0, 1.25));
  EXPECT_TRUE(MayApplyScaleCorrection(1.6, true, std::nullopt, 2.0, 1.25));
  EXPECT_TRUE(MayApplyScaleCorrection(0.6, true, std::nullopt, 2.0, 1.25));
  EXPECT_FALSE(MayApplyScaleCorrection(8.8, true, std::nullopt, 2.0, 1.25));
  EXPECT_FALSE(MayApplyScaleCorrection(0.3, true, std::nullopt, 2.0, 1.25));
  EXPECT_TRUE(MayApplyScaleCorrection(3.2, true, 3.0, 2.0, 1.25));
  EXPECT_TRUE(MayApplyScaleCorrection(0.3, true, 0.33, 2.0, 1.25));
  EXPECT_FALSE(MayApplyScaleCorrection(3.2, true, 8.8, 2.0, 1.25));   // not the same again
  EXPECT_FALSE(MayApplyScaleCorrection(3.2, true, 0.31, 2.0, 1.25));  // the other way
  EXPECT_FALSE(MayApplyScaleCorrection(3.2, true, 3.0, 2.0, 1.0));    // tolerance 1: never
}

}  // namespace
}  // namespace tenax
