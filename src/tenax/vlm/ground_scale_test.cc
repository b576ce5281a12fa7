#include "tenax/vlm/ground_scale.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>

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

TEST(GroundScale, WithAKnownNormalOnlyTheOffsetIsFitted) {
  // The map frame tilted 30° about x against the floor, units 2x too large; the floor points are
  // noisy (1 cm) and 20 % are off the floor; the normal's sign does not matter.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(30.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-3, 3);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3d> ground, centres;
  for (int i = 0; i < 300; ++i) {
    const double z = i % 5 == 0 ? 0.2 + 0.3 * std::abs(u(rng)) : noise(rng);
    ground.push_back(R * Eigen::Vector3d(u(rng), u(rng), z) * 2.0);
  }
  for (int i = 0; i < 6; ++i) centres.push_back(R * Eigen::Vector3d(0.3 * i, 0.1 * i, 0.35) * 2.0);
  for (const double sign : {1.0, -1.0}) {
    auto s = EstimateGroundOffsetScale(ground, centres, 0.35, sign * (R * Eigen::Vector3d::UnitZ()));
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_NEAR(s->scale, 0.5, 0.005);
    EXPECT_LT(s->relative_error, 0.01);
    EXPECT_NEAR(s->plane.head<3>().dot(R * Eigen::Vector3d::UnitZ()), 1.0, 1e-9);  // turned towards the cameras
  }
}

TEST(GroundScale, WithAKnownNormalRefusesScatterAndUncertainty) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  const std::vector<Eigen::Vector3d> centres{{0, 0, 0.35}, {0.5, 0, 0.35}};
  std::vector<Eigen::Vector3d> cloud;  // not a floor across z
  for (int i = 0; i < 200; ++i) cloud.emplace_back(u(rng), u(rng), 0.1 * u(rng));
  auto r = EstimateGroundOffsetScale(cloud, centres, 0.35, Eigen::Vector3d::UnitZ());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("plane"), std::string::npos);
  // A floor, but so few and so noisy points that the scale is uncertain by more than 3 %.
  std::normal_distribution<double> noise(0.0, 0.03);
  std::vector<Eigen::Vector3d> sparse;
  for (int i = 0; i < 40; ++i) sparse.emplace_back(u(rng), u(rng), noise(rng));
  auto uncertain = EstimateGroundOffsetScale(sparse, centres, 0.35, Eigen::Vector3d::UnitZ(), 40, 0.005);
  ASSERT_FALSE(uncertain);
  EXPECT_NE(uncertain.error().message.find("uncertain"), std::string::npos);
  EXPECT_FALSE(EstimateGroundOffsetScale(sparse, centres, 0.35, Eigen::Vector3d::Zero()));
}

}  // namespace
}  // namespace tenax
