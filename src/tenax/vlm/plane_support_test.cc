#include "tenax/vlm/plane_support.h"

#include <random>

#include <gtest/gtest.h>

namespace tenax {
namespace {

// n points of a floor 0.35 m below the camera, 1 cm of noise, 1–2 m ahead.
std::vector<Eigen::Vector3d> Floor(int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(u(*rng), 0.35 + noise(*rng), 1.0 + 0.5 * std::abs(u(*rng)));
  return p;
}

TEST(PlaneSupport, CountsThePointsOffTheFloor) {
  std::mt19937 rng(3);
  std::vector<Eigen::Vector3d> p = Floor(60, &rng);
  EXPECT_EQ(PointsOffDominantPlane(p, 0.05), 0);
  for (int i = 0; i < 9; ++i) p.emplace_back(0.1 * i, 0.35 - 0.2 - 0.02 * i, 2.0);  // a box face above the floor
  EXPECT_EQ(PointsOffDominantPlane(p, 0.05), 9);
}

TEST(PlaneSupport, AWallOfMostPointsLeavesTheFloorOff) {
  std::mt19937 rng(5);
  std::vector<Eigen::Vector3d> p = Floor(10, &rng);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 40; ++i) p.emplace_back(u(rng), u(rng) * 0.2, 3.0);  // a wall facing the camera
  EXPECT_EQ(PointsOffDominantPlane(p, 0.05), 10);
}

// Camera frame: y points down, the floor is 0.35 m below the camera (y = 0.35).
TEST(PlaneSupport, OnlyPointsOnTheCamerasSideOfThePlaneStandInFrontOfIt) {
  std::mt19937 rng(3);
  std::vector<Eigen::Vector3d> p = Floor(60, &rng);
  for (int i = 0; i < 5; ++i) p.emplace_back(0.2 * i - 0.4, 0.35 + 0.08, 1.5);  // "below the floor": noise
  EXPECT_EQ(PointsOffDominantPlane(p, 0.05), 5);
  EXPECT_EQ(PointsInFrontOfDominantPlane(p, Eigen::Vector3d::Zero(), 0.05), 0);
  for (int i = 0; i < 9; ++i) p.emplace_back(0.1 * i, 0.35 - 0.2 - 0.02 * i, 2.0);  // a box face above the floor
  EXPECT_EQ(PointsOffDominantPlane(p, 0.05), 14);
  EXPECT_EQ(PointsInFrontOfDominantPlane(p, Eigen::Vector3d::Zero(), 0.05), 9);
  // Seen from below the floor, the box would be behind it.
  EXPECT_EQ(PointsInFrontOfDominantPlane(p, Eigen::Vector3d(0, 1, 0), 0.05), 5);
}

TEST(PlaneSupport, TooFewPointsHaveNothingOff) {
  EXPECT_EQ(PointsOffDominantPlane({{0, 0, 1}, {1, 0, 1}, {0, 1, 2}}, 0.01), 0);
  EXPECT_EQ(PointsInFrontOfDominantPlane({{0, 0, 1}, {1, 0, 1}, {0, 1, 2}}, Eigen::Vector3d::Zero(), 0.01), 0);
}

}  // namespace
}  // namespace tenax
