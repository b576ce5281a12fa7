#include "tenax/vlm/planar_pose.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace tenax {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A camera on a ground robot: x right, y down, z forward, pitched down by `pitch`, the robot at
// (x, y) with heading `yaw` on a z-up floor, the camera `height` above it. Returns T_W_C.
SE3 RobotCamera(double x, double y, double yaw, double pitch, double height) {
  Eigen::Matrix3d R_B_C;  // camera axes in the robot body (x forward, y left, z up), level
  R_B_C.col(0) = -Eigen::Vector3d::UnitY();
  R_B_C.col(1) = -Eigen::Vector3d::UnitZ();
  R_B_C.col(2) = Eigen::Vector3d::UnitX();
  const Eigen::Matrix3d R_W_B = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d pitch_down = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return SE3(R_W_B * pitch_down * R_B_C, Eigen::Vector3d(x, y, height));
}

// The camera's up direction in its own frame for the cameras above.
Eigen::Vector3d TrueUp(double pitch) {
  return RobotCamera(0, 0, 0, pitch, 0).Inverse().rotation() * Eigen::Vector3d::UnitZ();
}

TEST(CameraUp, RecoversTheMountFromARobotsKeyframesInAScaledTiltedMapFrame) {
  const double pitch = 15 * kDeg;
  // The map frame: the first camera's, scaled by 0.4 (monocular units).
  const SE3 T_W_C0 = RobotCamera(0.3, -0.2, 0.4, pitch, 0.35);
  std::vector<Sim3> S_M_K;
  std::vector<int> submap;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 60; ++i) {
    const SE3 T_W_C =
        RobotCamera(2 * std::cos(0.1 * i), 1.5 * std::sin(0.13 * i), 0.25 * i + 0.05 * u(rng), pitch, 0.35);
    const SE3 T_M_C = T_W_C0.Inverse() * T_W_C;
    S_M_K.push_back(Sim3(T_M_C.rotation(), 0.4 * T_M_C.translation(), 0.4));
    submap.push_back(i < 30 ? 0 : 1);
  }
  const CameraUp up = EstimateCameraUp(S_M_K, submap);
  EXPECT_TRUE(up.planar);
  EXPECT_GT(up.turns, 20);
  EXPECT_LT(std::atan2(up.up_C.cross(TrueUp(pitch)).norm(), up.up_C.dot(TrueUp(pitch))) / kDeg, 0.01);
  EXPECT_LT(up.axis_deviation_deg, 0.01);
  EXPECT_LT(up.elevation_deg, 0.01);
}

TEST(CameraUp, AHandHeldCameraIsNotPlanar) {
  std::vector<Sim3> S_M_K;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 60; ++i) {
    const Eigen::Vector3d phi(0.5 * u(rng), 0.8 * u(rng), 0.5 * u(rng));
    S_M_K.push_back(Sim3(ExpSO3(phi), Eigen::Vector3d(u(rng), u(rng), u(rng)), 1.0));
  }
  EXPECT_FALSE(EstimateCameraUp(S_M_K, std::vector<int>(60, 0)).planar);
  // Too few turns to tell.
  EXPECT_FALSE(EstimateCameraUp({Sim3(), Sim3()}, {0, 0}).planar);
}

TEST(PlanarPose, TwoPointRansacFindsTheQueryAmongMostlyWrongMatches) {
  const double pitch = 12 * kDeg, height = 0.35;
  const SE3 T_W_K = RobotCamera(0.0, 0.0, 0.0, pitch, height);
  const SE3 T_W_Q = RobotCamera(0.5, -0.4, 25 * kDeg, pitch, height);
  const SE3 T_Q_K = T_W_Q.Inverse() * T_W_K;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector3d> p_K;
  std::vector<Eigen::Vector2d> x_Q;
  int true_matches = 0;
  while (p_K.size() < 400) {
    // Points on the floor and on walls 2-5 m ahead, seen by both cameras.
    const Eigen::Vector3d p_W(1.5 + 3.5 * u(rng), -2.0 + 4.0 * u(rng), u(rng) < 0.5 ? 0.0 : 1.5 * u(rng));
    const Eigen::Vector3d k = T_W_K.Inverse() * p_W, q = T_Q_K * k;
    if (k.z() < 0.3 || q.z() < 0.3 || std::abs(q.x() / q.z()) > 0.6 || std::abs(q.y() / q.z()) > 0.45) continue;
    p_K.push_back(k);
    if (p_K.size() % 10 == 0) {  // 10 % true matches, the rest random image points
      x_Q.push_back(q.head<2>() / q.z());
      ++true_matches;
    } else {
      x_Q.push_back(Eigen::Vector2d(1.2 * u(rng) - 0.6, 0.9 * u(rng) - 0.45));
    }
  }
  PlanarPoseOptions o;
  o.focal_px = 500;
  o.threshold_px = 2;
  const PlanarPose r = SolvePlanarPoseRansac(p_K, x_Q, TrueUp(pitch), o);
  ASSERT_TRUE(r.ok);
  EXPECT_GE(static_cast<int>(r.inliers.size()), true_matches);
  EXPECT_LT(static_cast<int>(r.inliers.size()), true_matches + 5);  // a few random points fall near the truth
  EXPECT_LT((r.T_Q_K.translation() - T_Q_K.translation()).norm(), 1e-6);
  EXPECT_LT(LogSO3(r.T_Q_K.rotation().inverse() * T_Q_K.rotation()).norm(), 1e-6);
  const PlanarDeviation d = DeviationFromPlanar(r.T_Q_K, TrueUp(pitch));
  EXPECT_LT(d.tilt_deg, 1e-4);
  EXPECT_LT(std::abs(d.height), 1e-6);
  // Too few correspondences: refused.
  o.min_inliers = 500;
  EXPECT_FALSE(SolvePlanarPoseRansac(p_K, x_Q, TrueUp(pitch), o).ok);
}

TEST(PlanarPose, DeviationMeasuresTiltAndHeight) {
  const Eigen::Vector3d up = TrueUp(0.0);
  const SE3 T_W_K = RobotCamera(0, 0, 0, 0, 0.35);
  const SE3 tilted = RobotCamera(1, 0, 0.3, 10 * kDeg, 0.55).Inverse() * T_W_K;  // pitched 10°, 0.2 higher
  const PlanarDeviation d = DeviationFromPlanar(tilted, up);
  EXPECT_NEAR(d.tilt_deg, 10.0, 1e-6);
  EXPECT_NEAR(d.height, 0.2, 1e-9);
}

}  // namespace
}  // namespace tenax
