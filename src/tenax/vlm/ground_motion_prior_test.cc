#include "tenax/vlm/ground_motion_prior.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tenax/vlm/bundle_adjustment.h"

namespace tenax {
namespace {

GroundMotionPrior Mount() {
  GroundMotionPrior g;
  g.enabled = true;
  g.forward_m = 0.10;
  g.height_m = 0.35;
  g.pitch_deg = 17.0;
  return g;
}

// The base at (x, y) with heading yaw on the floor (z up), as a camera pose T_C_W.
SE3 CameraAt(const GroundMotionPrior& g, double x, double y, double yaw, double roll = 0.0) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) *
                               Eigen::Quaterniond(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  const SE3 T_W_B(q, Eigen::Vector3d(x, y, 0.0));
  return (T_W_B * g.T_B_C()).Inverse();
}

TEST(GroundMotionPrior, TheCameraLooksForwardAndDown) {
  const GroundMotionPrior g = Mount();
  const SE3 T_B_C = g.T_B_C();
  const Eigen::Vector3d forward = T_B_C.rotation() * Eigen::Vector3d::UnitZ();
  EXPECT_GT(forward.x(), 0.9);
  EXPECT_NEAR(forward.z(), -std::sin(17.0 * M_PI / 180.0), 1e-12);
  EXPECT_NEAR((T_B_C.rotation() * Eigen::Vector3d::UnitX()).y(), -1.0, 1e-12);  // image right = base right
  EXPECT_NEAR(T_B_C.translation().z(), 0.35, 1e-12);
}

TEST(GroundMotionPrior, AnArcHasNoError) {
  const GroundMotionPrior g = Mount();
  // A circle of radius 0.8 m driven forward: pose s along it.
  auto on_arc = [&](double s) {
    const double r = 0.8, yaw = s / r;
    return CameraAt(g, r * std::sin(yaw), r * (1.0 - std::cos(yaw)), yaw);
  };
  for (const double step : {0.02, 0.1, 0.3}) {
    const Eigen::Vector4d e = GroundMotionError(on_arc(0.4), on_arc(0.4 + step), g.T_B_C());
    EXPECT_LT(e.cwiseAbs().maxCoeff(), 1e-9) << "step " << step << ": " << e.transpose();
  }
  // Turning on the spot is an arc of radius 0: the camera, ahead of the axle, swings sideways.
  const Eigen::Vector4d spin = GroundMotionError(CameraAt(g, 1, 2, 0.3), CameraAt(g, 1, 2, 0.7), g.T_B_C());
  EXPECT_LT(spin.cwiseAbs().maxCoeff(), 1e-9) << spin.transpose();
}

TEST(GroundMotionPrior, SlideRiseAndTiltAreEachTheirOwnError) {
  const GroundMotionPrior g = Mount();
  const SE3 a = CameraAt(g, 0, 0, 0.5);
  // 2 cm to the base's left without turning.
  const Eigen::Vector4d slide =
      GroundMotionError(a, CameraAt(g, -0.02 * std::sin(0.5), 0.02 * std::cos(0.5), 0.5), g.T_B_C());
  EXPECT_NEAR(slide[3], 0.02, 1e-9);
  EXPECT_NEAR(slide.head<3>().norm(), 0.0, 1e-9);
  // 1 degree of roll.
  const Eigen::Vector4d roll = GroundMotionError(a, CameraAt(g, 0, 0, 0.5, M_PI / 180.0), g.T_B_C());
  EXPECT_NEAR(std::hypot(roll[0], roll[1]), M_PI / 180.0, 1e-9);
  // 1 cm up.
  const SE3 up = (SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.01)) * a.Inverse()).Inverse();
  const Eigen::Vector4d rise = GroundMotionError(a, up, g.T_B_C());
  EXPECT_NEAR(rise[2], 0.01, 1e-9);
  EXPECT_NEAR(rise[3], 0.0, 1e-9);
}

TEST(GroundMotionPrior, WeightsGrowWithCloseness_AndRiseAndSlideNeedAMetricMap) {
  const GroundMotionPrior g = Mount();
  const Eigen::Vector4d near = g.Weights(0.05, true), far = g.Weights(0.4, true);
  EXPECT_GT(near[0], far[0]);
  EXPECT_NEAR(near[3] / far[3], 8.0, 1e-9);  // slide: sigma grows as dt
  EXPECT_NEAR(near[2] / far[2], std::sqrt(8.0), 1e-9);
  const Eigen::Vector4d unscaled = g.Weights(0.05, false);
  EXPECT_GT(unscaled[0], 0.0);
  EXPECT_EQ(unscaled[2], 0.0);
  EXPECT_EQ(unscaled[3], 0.0);
  EXPECT_TRUE(std::isfinite(g.Weights(0.0, true)[3]));  // a repeated timestamp
  EXPECT_EQ(g.Check(), "");
  GroundMotionPrior bad = g;
  bad.height_m = -1;
  bad.sigma_slide_m = 0;
  EXPECT_NE(bad.Check().find("height_m -1"), std::string::npos) << bad.Check();
  EXPECT_NE(bad.Check().find("sigma_slide_m 0"), std::string::npos) << bad.Check();
}

// A turn in front of a near, flat wall: every point at about the same depth, so turning and
// sliding sideways move the image alike. With pixel noise, the pose alone trades one for the
// other; tied to the previous pose by the prior, it does not.
TEST(GroundMotionPrior, KeepsATurnInFrontOfAWallFromSliding) {
  const GroundMotionPrior g = Mount();
  const SE3 before = CameraAt(g, 0, 0, 0.0);
  const SE3 truth = CameraAt(g, 0.01, 0.0, 4.0 * M_PI / 180.0);  // 1 cm on and 4 degrees left
  std::mt19937 rng(7);
  std::normal_distribution<double> pixel_noise(0.0, 1.0);
  const double focal = 415.0;
  std::vector<Eigen::Vector3d> points_W;
  std::vector<Eigen::Vector2d> x;
  const SE3 T_W_C = truth.Inverse();
  for (int i = 0; i < 12; ++i) {
    // On a wall 0.8 m ahead of the camera, in a small patch around the image centre.
    const Eigen::Vector3d p_C(0.05 * (i % 4 - 1.5), 0.05 * (i / 4 - 1.0), 0.8);
    points_W.push_back(T_W_C * p_C);
    x.push_back(p_C.head<2>() / p_C.z() + Eigen::Vector2d(pixel_noise(rng), pixel_noise(rng)) / focal);
  }
  BaOptions bo;
  bo.focal_px = focal;
  bo.max_iterations = 30;
  // Both start from the previous pose (the motion model's guess of a robot that stood still).
  SE3 alone = before, tied = before;
  RefinePose(&alone, points_W, x, bo);
  const PreviousPose previous{before, 1.0 / 15.0, g, true};
  RefinePose(&tied, points_W, x, bo, nullptr, &previous);
  auto position_error = [&](const SE3& T) {
    return (T.Inverse().translation() - truth.Inverse().translation()).norm();
  };
  EXPECT_LT(std::abs(GroundMotionError(before, tied, g.T_B_C())[3]), 0.002);
  EXPECT_LT(position_error(tied), 0.5 * position_error(alone))
      << "alone " << position_error(alone) << " m, tied " << position_error(tied) << " m";
}

// The pairwise prior ties each pose's tilt to the previous pose's, so a tilt that crept in stays:
// here the map's poses had rolled 1 degree (drift) while the camera stands level for 3 s (45
// frames), each frame seeing a patch of wall that hardly tells a roll from a slide, refined from
// the pose before. With the pairwise prior alone the roll fades only as fast as the wall's weak
// evidence allows (a third of it is left); with the map's up (the level prior) a tenth is left.
// sigma_level_deg 0 turns the level prior off.
TEST(GroundMotionPrior, TheLevelPriorBringsADriftedTiltBackToTheFloor) {
  const GroundMotionPrior g = Mount();
  const SE3 drifted = CameraAt(g, 0, 0, 0.0, 1.0 * M_PI / 180.0);
  const SE3 truth = CameraAt(g, 0.0, 0.0, 0.0);
  const double focal = 415.0;
  const auto tilt_deg = [&](const SE3& T_C_W) {
    const Eigen::Vector3d up_C = -g.FloorNormalInCamera();
    return std::acos(std::clamp((T_C_W.rotation() * Eigen::Vector3d::UnitZ()).dot(up_C), -1.0, 1.0)) * 180.0 / M_PI;
  };
  const auto track = [&](const GroundMotionPrior& prior, const std::optional<Eigen::Vector3d>& up_W) {
    std::mt19937 rng(3);
    std::normal_distribution<double> pixel_noise(0.0, 0.5);
    BaOptions bo;
    bo.focal_px = focal;
    SE3 pose = drifted;
    for (int frame = 0; frame < 45; ++frame) {
      std::vector<Eigen::Vector3d> points_W;
      std::vector<Eigen::Vector2d> x;
      for (int i = 0; i < 12; ++i) {
        const Eigen::Vector3d p_C(0.05 * (i % 4 - 1.5), 0.05 * (i / 4 - 1.0), 0.8);
        points_W.push_back(truth.Inverse() * p_C);
        x.push_back(p_C.head<2>() / p_C.z() + Eigen::Vector2d(pixel_noise(rng), pixel_noise(rng)) / focal);
      }
      const PreviousPose previous{pose, 1.0 / 15.0, prior, true, up_W};
      RefinePose(&pose, points_W, x, bo, nullptr, &previous);
    }
    return tilt_deg(pose);
  };
  GroundMotionPrior off = g;
  off.sigma_level_deg = 0.0;
  const double pairwise = track(g, std::nullopt), level = track(g, Eigen::Vector3d::UnitZ()),
               level_off = track(off, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(tilt_deg(drifted), 1.0, 1e-6);
  EXPECT_GT(pairwise, 0.2);  // 0.32 degrees left
  EXPECT_LT(level, 0.15);    // 0.10
  EXPECT_LT(level, 0.5 * pairwise) << "level " << level << ", pairwise alone " << pairwise;
  EXPECT_NEAR(level_off, pairwise, 1e-9);
}

}  // namespace
}  // namespace tenax
