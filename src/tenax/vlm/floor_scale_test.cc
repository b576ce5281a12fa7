#include "tenax/vlm/floor_scale.h"

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "tenax/vlm/ground_motion_prior.h"

namespace tenax {
namespace {

constexpr double kHeight = 0.35, kPitchDeg = 17.0;

// A floor shading without corners and without repeats: sines at unrelated frequencies and
// directions, periods from 1.8 m down to 4 cm (a wood floor's grain), grey levels.
double FloorShade(double x, double y) {
  return 128 + 30 * std::sin(3.1 * x + 1.7 * y) + 25 * std::sin(-2.3 * x + 4.1 * y + 1.0) +
         20 * std::sin(7.3 * x - 5.9 * y + 2.0) + 15 * std::sin(11.7 * x + 9.1 * y + 0.5) +
         12 * std::sin(23.3 * x - 13.1 * y + 1.2) + 10 * std::sin(-17.9 * x + 44.3 * y + 2.9) +
         10 * std::sin(97.1 * x + 61.7 * y + 0.3) + 8 * std::sin(-131.3 * x + 83.9 * y + 1.9);
}

// A tiled floor: squares of 25 cm in two shades of brown-grey, 1 cm dark joints between them (a
// checker parquet, office tiles). It repeats every 50 cm along its axes and 35 cm along its
// diagonals, and its only corners are where the joints cross.
double TileShade(double x, double y) {
  constexpr double kTile = 0.25, kJoint = 0.01;
  const double fx = x / kTile - std::floor(x / kTile), fy = y / kTile - std::floor(y / kTile);
  if (fx * kTile < kJoint || fy * kTile < kJoint) return 60;
  const bool dark = (static_cast<long>(std::floor(x / kTile)) + static_cast<long>(std::floor(y / kTile))) % 2 != 0;
  return dark ? 115 : 140;
}

using Shade = double (*)(double, double);

// The camera of a base at (x, y) heading psi on the floor, pitched down by kPitchDeg (T_W_C).
SE3 CameraPose(double x, double y, double psi) {
  const double p = kPitchDeg * M_PI / 180.0;
  const Eigen::Vector3d f(std::cos(psi), std::sin(psi), 0), u(0, 0, 1);
  const Eigen::Vector3d z = std::cos(p) * f - std::sin(p) * u;
  const Eigen::Vector3d yv = -(std::cos(p) * u + std::sin(p) * f);
  Eigen::Matrix3d R;
  R.col(0) = yv.cross(z);
  R.col(1) = yv;
  R.col(2) = z;
  return SE3(R, Eigen::Vector3d(x, y, kHeight));
}

// Ray-cast image and floor mask: the floor (z = 0) within 3 m (a room), a flat grey wall beyond.
void Render(const PinholeCamera& cam, const SE3& T_W_C, bool floor_visible, Shade shade, cv::Mat* gray, cv::Mat* mask) {
  *gray = cv::Mat(cam.height, cam.width, CV_8UC1);
  *mask = cv::Mat::zeros(cam.height, cam.width, CV_8UC1);
  const Eigen::Matrix3d R = T_W_C.R();
  const Eigen::Vector3d c = T_W_C.translation();
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d d = R * Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      double value = 90;
      if (floor_visible && d.z() < -1e-6) {
        const double lambda = -c.z() / d.z();
        const Eigen::Vector3d X = c + lambda * d;
        if ((X - c).norm() < 3.0) {
          value = shade(X.x(), X.y());
          mask->at<uchar>(v, u) = 255;
        }
      }
      gray->at<uchar>(v, u) = cv::saturate_cast<uchar>(value);
    }
  }
}

struct Pair {
  FloorView a, b;
  SE3 T_B_A;
};

Pair MakePair(const PinholeCamera& cam, const SE3& T_W_A, const SE3& T_W_B, bool floor_visible = true,
              Shade shade = FloorShade) {
  cv::Mat ga, ma, gb, mb;
  Render(cam, T_W_A, floor_visible, shade, &ga, &ma);
  Render(cam, T_W_B, floor_visible, shade, &gb, &mb);
  return {PrepareFloorView(ga, ma, {}), PrepareFloorView(gb, mb, {}), T_W_B.Inverse() * T_W_A};
}

// The floor's normal in the camera as the front-end takes it: the base's down axis, through the
// mount of the ground motion prior.
Eigen::Vector3d MountNormal() {
  GroundMotionPrior g;
  g.height_m = kHeight;
  g.pitch_deg = kPitchDeg;
  return g.FloorNormalInCamera();
}

TEST(FloorScale, TheMountGivesTheFloorNormalInTheCamera) {
  const SE3 T_W_C = CameraPose(0.3, -0.2, 0.7);
  const Eigen::Vector3d n_C = T_W_C.R().transpose() * Eigen::Vector3d(0, 0, -1);
  EXPECT_LT((MountNormal() - n_C).norm(), 1e-9);
}

TEST(FloorScale, FindsTheBaselineOfADriveAndATurnWhateverTheMapsUnit) {
  const PinholeCamera cam = PinholeCamera::FromFovY(640, 480, 60.0 * M_PI / 180.0);
  // 12 cm along an arc that turns by 3 degrees.
  const SE3 T_W_A = CameraPose(0.0, 0.0, 0.3);
  const SE3 T_W_B = CameraPose(0.12 * std::cos(0.33), 0.12 * std::sin(0.33), 0.3 + 3.0 * M_PI / 180.0);
  const Pair p = MakePair(cam, T_W_A, T_W_B);
  const double truth = p.T_B_A.translation().norm();
  // This smooth synthetic floor's score peak is broader than a rendered floor's (its margin at
  // +-25 % is 0.026 here, below the default 0.03): the test is about the length found.
  for (const bool planar : {false, true}) {
    FloorScaleOptions o;
    o.min_peak_margin = 0.01;
    o.planar_refine = planar;
    for (double unit : {0.01, 1.0, 42.0}) {
      const SE3 T_B_A_map(p.T_B_A.rotation(), p.T_B_A.translation() * unit);
      auto fit = EstimateFloorBaseline(p.a, p.b, cam, T_B_A_map, MountNormal(), kHeight, o);
      ASSERT_TRUE(fit) << fit.error().message << " (planar " << planar << ")";
      EXPECT_NEAR(fit->baseline_m / truth, 1.0, 0.01) << "unit " << unit << ", planar " << planar;
      EXPECT_GT(fit->zncc, 0.9);
      EXPECT_GT(fit->translation_flow_px, 10.0);
    }
  }
}

TEST(FloorScale, OnATiledFloorAMapsSmallRotationErrorNeedsThePlanarRefinement) {
  // A tiled floor aligns at other lengths too (a tile further on), and a few tenths of a degree of
  // the map's yaw and a few degrees of its direction move the length search's peak so that the
  // true length no longer stands out. Refining each peak as a planar motion finds it again.
  const PinholeCamera cam = PinholeCamera::FromFovY(640, 480, 60.0 * M_PI / 180.0);
  const SE3 T_W_A = CameraPose(0.03, 0.07, 0.2);
  const SE3 T_W_B = CameraPose(0.03 + 0.15 * std::cos(0.25), 0.07 + 0.15 * std::sin(0.25), 0.2 + 2.0 * M_PI / 180.0);
  const Pair p = MakePair(cam, T_W_A, T_W_B, true, TileShade);
  const double truth = p.T_B_A.translation().norm();
  const Eigen::Vector3d n = MountNormal();
  // Its yaw 0.3 deg and its pitch 0.4 deg off, its direction 3 deg, in the map's own unit.
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.3 * M_PI / 180.0, n).toRotationMatrix() *
                               Eigen::AngleAxisd(0.4 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d swing = Eigen::AngleAxisd(3.0 * M_PI / 180.0, n).toRotationMatrix();
  const SE3 map_pose(turn * p.T_B_A.R(), swing * p.T_B_A.translation() * 3.7);
  FloorScaleOptions length_only;
  length_only.planar_refine = false;
  auto alone = EstimateFloorBaseline(p.a, p.b, cam, map_pose, n, kHeight, length_only);
  if (alone) {
    EXPECT_GT(std::abs(alone->baseline_m / truth - 1.0), 0.03) << "the length alone was not expected to be right";
  }
  auto planar = EstimateFloorBaseline(p.a, p.b, cam, map_pose, n, kHeight, {});
  ASSERT_TRUE(planar) << planar.error().message;
  EXPECT_NEAR(planar->baseline_m / truth, 1.0, 0.01);
  ASSERT_TRUE(planar->T_B_A);
  EXPECT_LT(Eigen::AngleAxisd(planar->T_B_A->R() * p.T_B_A.R().transpose()).angle() * 180.0 / M_PI, 0.05);
  EXPECT_NEAR(planar->rotation_change_deg, 0.5, 0.05);  // the whole error, tilt and yaw
  EXPECT_GT(planar->zncc, 0.9);
  // With the true rotation and direction the length alone is right on this floor too, when the
  // repeated tiles leave it a margin.
  auto exact = EstimateFloorBaseline(p.a, p.b, cam, p.T_B_A, n, kHeight, length_only);
  if (exact) {
    EXPECT_NEAR(exact->baseline_m / truth, 1.0, 0.01);
  }
}

TEST(FloorScale, AWrongRotationBiasesTheLengthUnlessThePoseIsRefined) {
  // The length alone rests on the map's rotation: half a degree of extra pitch moves the floor as
  // a different length would. Refining the whole pose on the floors finds the rotation and the
  // length again.
  const PinholeCamera cam = PinholeCamera::FromFovY(640, 480, 60.0 * M_PI / 180.0);
  const SE3 T_W_A = CameraPose(0.0, 0.0, 0.0), T_W_B = CameraPose(0.10, 0.0, 0.0);
  const Pair p = MakePair(cam, T_W_A, T_W_B);
  const Eigen::Matrix3d pitch = Eigen::AngleAxisd(0.5 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const SE3 wrong(pitch * p.T_B_A.R(), p.T_B_A.translation());
  FloorScaleOptions length_only;
  length_only.planar_refine = false;
  length_only.refine_pose = false;
  auto right = EstimateFloorBaseline(p.a, p.b, cam, p.T_B_A, MountNormal(), kHeight, length_only);
  auto off = EstimateFloorBaseline(p.a, p.b, cam, wrong, MountNormal(), kHeight, length_only);
  ASSERT_TRUE(right) << right.error().message;
  EXPECT_NEAR(right->baseline_m, 0.10, 0.001);
  if (off) {
    EXPECT_GT(std::abs(off->baseline_m - 0.10), 0.004);
  }
  FloorScaleOptions refine;
  refine.planar_refine = false;
  refine.refine_pose = true;
  auto refined = EstimateFloorBaseline(p.a, p.b, cam, wrong, MountNormal(), kHeight, refine);
  ASSERT_TRUE(refined) << refined.error().message;
  EXPECT_NEAR(refined->baseline_m, 0.10, 0.001);
  ASSERT_TRUE(refined->T_B_A);
  EXPECT_LT(Eigen::AngleAxisd(refined->T_B_A->R() * p.T_B_A.R().transpose()).angle() * 180.0 / M_PI, 0.05);
  EXPECT_NEAR(refined->rotation_change_deg, 0.5, 0.05);
  // A rotation that far off is not refined but refused.
  FloorScaleOptions strict = refine;
  strict.max_refine_rotation_deg = 0.25;
  EXPECT_FALSE(EstimateFloorBaseline(p.a, p.b, cam, wrong, MountNormal(), kHeight, strict));
}

TEST(FloorTracking, AlignsAFrameWithAKeyframeFromAMotionModelsGuess) {
  // A frame 8 cm on and 4 deg turned from the keyframe, guessed 2 cm and 1 deg off (a motion
  // model's prediction): the floor alone gives the pose, on a smooth floor and on a tiled one.
  const PinholeCamera cam = PinholeCamera::FromFovY(640, 480, 60.0 * M_PI / 180.0);
  const Eigen::Vector3d n = MountNormal();
  for (const Shade shade : {FloorShade, TileShade}) {
    const double x = 0.02 + 0.08 * std::cos(0.13), y = -0.04 + 0.08 * std::sin(0.13), psi = 0.1 + 4.0 * M_PI / 180.0;
    const SE3 T_W_A = CameraPose(0.02, -0.04, 0.1), T_W_B = CameraPose(x, y, psi);
    const Pair p = MakePair(cam, T_W_A, T_W_B, true, shade);
    const SE3 guess = CameraPose(x + 0.02, y - 0.01, psi + 1.0 * M_PI / 180.0).Inverse() * T_W_A;
    auto fit = AlignFloorPlanar(p.a, p.b, cam, guess, n, kHeight, {});
    ASSERT_TRUE(fit) << fit.error().message;
    const SE3 error = fit->T_B_A * p.T_B_A.Inverse();
    EXPECT_LT(error.translation().norm(), 0.002) << (shade == TileShade ? "tiles" : "smooth");
    EXPECT_LT(Eigen::AngleAxisd(error.R()).angle() * 180.0 / M_PI, 0.05);
    EXPECT_GT(fit->zncc, 0.9);
  }
}

TEST(FloorTracking, AFrameFarFromTheGuessDoesNotAlign) {
  // A kidnap: the frame was taken 1.5 m away and turned, the guess is where the robot was. The
  // floors do not agree (the caller refuses the pose on the ZNCC).
  const PinholeCamera cam = PinholeCamera::FromFovY(640, 480, 60.0 * M_PI / 180.0);
  const SE3 T_W_A = CameraPose(0.0, 0.0, 0.0);
  const Pair p = MakePair(cam, T_W_A, CameraPose(1.2, 0.9, 1.1));
  auto fit = AlignFloorPlanar(p.a, p.b, cam, SE3(), MountNormal(), kHeight, {});
  if (fit) {
    EXPECT_LT(fit->zncc, 0.5);
  }
  EXPECT_FALSE(AlignFloorPlanar(FloorView{}, p.b, cam, SE3(), MountNormal(), kHeight, {}));
}

TEST(FloorScale, ATurnOnTheSpotOrNoFloorGivesNoLength) {
  const PinholeCamera cam = PinholeCamera::FromFovY(640, 480, 60.0 * M_PI / 180.0);
  // Turning on the spot: the camera, ahead of the axle, moves 1 mm.
  const SE3 T_W_A = CameraPose(0.0, 0.0, 0.0), T_W_B = CameraPose(0.0, 0.001, 0.1);
  const Pair turn = MakePair(cam, T_W_A, T_W_B);
  auto fit = EstimateFloorBaseline(turn.a, turn.b, cam, turn.T_B_A, MountNormal(), kHeight, {});
  EXPECT_FALSE(fit);
  const Pair blind = MakePair(cam, CameraPose(0, 0, 0), CameraPose(0.1, 0, 0), /*floor_visible=*/false);
  auto none = EstimateFloorBaseline(blind.a, blind.b, cam, blind.T_B_A, MountNormal(), kHeight, {});
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("floor pixels"), std::string::npos) << none.error().message;
  EXPECT_FALSE(EstimateFloorBaseline(FloorView{}, turn.b, cam, turn.T_B_A, MountNormal(), kHeight, {}));
}

}  // namespace
}  // namespace tenax
