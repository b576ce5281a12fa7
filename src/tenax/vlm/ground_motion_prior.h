#pragma once
// The ground robot's motion prior. A camera bolted to a differential-drive base that rolls on a
// flat floor does not move freely between two nearby instants: the base turns about the vertical
// only (no change of roll or pitch), stays at its height, and drives along an arc, so that its
// chord points halfway between its two headings (no sideways slide: the wheels do not skid).
// Monocular tracking knows none of this; in front of a near wall, where every point is at about
// the same depth, a turn and a sideways slide move the image alike and the estimate trades one
// for the other (docs/BENCHMARKS.md, session 15: heading drift in fast turns). The prior adds
// four residuals per pair of poses — roll, pitch, rise and slide of the base between them —
// divided by standard deviations that grow with the time between the poses.
//
//   GroundMotionPrior g{.enabled = true, .forward_m = 0.1, .height_m = 0.35, .pitch_deg = 17};
//   Eigen::Vector4d e = GroundMotionError(T_Ca_W, T_Cb_W, g.T_B_C());  // (roll, pitch, rise, slide)
//
// Translations are in the map's units, so rise and slide mean metres only once the map is metric
// (ground_scale.h); before that only roll and pitch are used. The front-end uses all four between
// consecutive frames, and between keyframes the tilt, with rise and slide too once the floor's
// baselines hold the map's metres (front_end.h: ba_ground_lengths). Written here because
// Ceres has no such factor, and no library that has one is packaged by Debian.

#include <string>

#include <Eigen/Core>

#include "tenax/geometry/se3.h"

namespace tenax {

struct GroundMotionPrior {
  bool enabled = false;
  // Where the camera sits on the base (base frame: x forward, y left, z up, origin on the floor
  // under the axle's midpoint; the camera looks forward, pitched down, image x to the right).
  double forward_m = 0.10;
  double height_m = 0.35;
  double pitch_deg = 17.0;
  // Standard deviations over reference_s: roll and pitch change and rise grow as sqrt(dt) (a
  // random walk: floor unevenness, rocking), the slide as dt (the arc model's error grows as the
  // curvature changes). The simulated robot stays far inside them (< 0.06 deg, < 0.2 mm and
  // < 1 mm over 0.4 s); a real floor needs the room.
  double sigma_tilt_deg = 0.1;
  double sigma_rise_m = 0.002;
  double sigma_slide_m = 0.002;
  double reference_s = 0.1;
  // Pairs further apart than this get no prior (the arc model would not hold).
  double max_dt_s = 2.0;
  // The floor is one plane: every pose's camera up axis (the floor's normal, seen from the
  // camera) stays the map's up — that of its first keyframe — within this standard deviation,
  // as an IMU's gravity holds a visual-inertial map level. The pairwise prior above lets the tilt
  // walk (in a two_rooms walk the map's up turned 8.4 deg in 120 s, and the path left the floor's
  // plane). Beyond level_huber_deg of tilt the pull stops growing (Huber): a floor that is not
  // one plane — a ramp — is then outvoted by the images, not fought. 5 degrees is about the
  // steepest ramp built for wheelchairs (1:12); the visual drift it corrects was 3-8 degrees, past
  // the 3 sigma (1.5 degrees) at which the pairwise terms' Huber bends (a corridor walk's tilt
  // then went on to 6.9 degrees). 0 sigma: no such prior.
  double sigma_level_deg = 0.5;
  double level_huber_deg = 5.0;

  // The camera's pose in the base frame.
  SE3 T_B_C() const;
  // The floor's unit normal in the camera, pointing from the camera down to the floor (the base's
  // down axis): what the floor's homography needs (floor_scale.h).
  Eigen::Vector3d FloorNormalInCamera() const;
  // 1 / sigma_level_deg in radians (0 when off), and level_huber_deg in those sigmas.
  double LevelWeight() const;
  double LevelHuberSigmas() const;
  // 1 / sigma for (roll, pitch, rise, slide) of two poses dt apart; rise and slide are 0 unless
  // `metric` (the map's units are metres).
  Eigen::Vector4d Weights(double dt, bool metric) const;
  // Checks the values; the empty string when they are sound, else what is wrong.
  std::string Check() const;
};

// The base's roll, pitch (radians), rise and slide (map units) from camera pose a to camera pose
// b, both T_C_W, with the camera at T_B_C on the base (the residual of ground_motion_error.h).
Eigen::Vector4d GroundMotionError(const SE3& T_Ca_W, const SE3& T_Cb_W, const SE3& T_B_C);

}  // namespace tenax
