#include "tenax/termination/floor_projection.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace tenax {
namespace {

// A ground robot's camera (0.35 m high, pitched 17° down, OpenCV axes) at (x, y) with yaw ψ.
SE3 CameraInWorld(double x, double y, double yaw) {
  const Eigen::Matrix3d R_B_C = (Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished();  // C z → B x
  const Eigen::Matrix3d pitch =
      Eigen::AngleAxisd(17.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d R_W_B = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return SE3(R_W_B * pitch * R_B_C, Eigen::Vector3d(x, y, 0.35));
}

// The map's frame is the first camera's and its units are half a metre: the floor positions and
// headings come back up to a rotation and that scale.
TEST(FloorProjection, RecoversPlanarPosesFromAMonocularMap) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0), yaw(-3.1, 3.1);
  std::vector<SE3> T_W_C;
  std::vector<double> yaws;
  for (int i = 0; i < 40; ++i) {
    yaws.push_back(i == 0 ? 0.4 : yaw(rng));
    T_W_C.push_back(CameraInWorld(i == 0 ? 1.0 : u(rng), i == 0 ? -0.5 : u(rng), yaws.back()));
  }
  const SE3 T_M_W = T_W_C[0].Inverse();
  const double scale = 0.5;  // map units per metre
  std::vector<Sim3> S_M_C;
  std::vector<int> ids;
  for (size_t i = 0; i < T_W_C.size(); ++i) {
    const SE3 T = T_M_W * T_W_C[i];
    S_M_C.push_back(Sim3(T.rotation(), scale * T.translation(), 1.0));
    ids.push_back(static_cast<int>(i));
  }
  const FloorFrame floor = EstimateFloorFrame(S_M_C);
  EXPECT_TRUE(floor.from_turns);
  // The world's up, seen in the map frame.
  const Eigen::Vector3d up_M = T_M_W.rotation() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(floor.normal.dot(up_M), 0.9999);
  const auto p = ProjectToFloor(ids, S_M_C, floor);
  EXPECT_NEAR(p[0].heading, 0.0, 1e-9);
  for (size_t i = 1; i < p.size(); ++i) {
    EXPECT_NEAR(std::remainder(p[i].heading - (yaws[i] - yaws[0]), 2 * std::numbers::pi), 0.0, 1e-6);
    const double d_true = (T_W_C[i].translation() - T_W_C[0].translation()).norm();
    EXPECT_NEAR(std::hypot(p[i].x - p[0].x, p[i].y - p[0].y), scale * d_true, 1e-6);
  }
}

// Driving straight: no turn to take the normal from, so the cameras' up direction is used; the
// headings are all 0.
TEST(FloorProjection, FallsBackToTheCamerasUpWithoutTurns) {
  std::vector<Sim3> S_M_C;
  const SE3 T_M_W = CameraInWorld(0, 0, 0).Inverse();
  for (int i = 0; i < 10; ++i) S_M_C.push_back(Sim3(T_M_W * CameraInWorld(0.3 * i, 0, 0)));
  const FloorFrame floor = EstimateFloorFrame(S_M_C);
  EXPECT_FALSE(floor.from_turns);
  std::vector<int> ids(10);
  for (int i = 0; i < 10; ++i) ids[i] = i;
  for (const auto& k : ProjectToFloor(ids, S_M_C, floor)) EXPECT_NEAR(k.heading, 0.0, 1e-9);
}

}  // namespace
}  // namespace tenax
