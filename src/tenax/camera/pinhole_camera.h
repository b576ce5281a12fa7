#pragma once
// A pinhole camera with OpenCV's radial-tangential ("plumb_bob") distortion, in the camera frame
// C of DESIGN.md (x right, y down, z forward). Pixel (u, v): u right, v down, (0, 0) is the
// centre of the top-left pixel.
//
//   PinholeCamera cam = *ReadCalibration("camera.yaml");
//   if (auto px = cam.Project(p_C)) Draw(*px);
//   Eigen::Vector3d ray_C = cam.Unproject({u, v});   // z = 1

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "tenax/common/result.h"

namespace tenax {

struct PinholeCamera {
  int width = 0;   // pixels; 0 when the calibration file does not say (KITTI calib.txt)
  int height = 0;  // pixels; 0 when unknown
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // OpenCV order: k1, k2, p1, p2, k3.
  std::array<double, 5> distortion{0, 0, 0, 0, 0};

  bool HasDistortion() const;
  // Ok when the focal lengths are positive and the values finite; `why` says what is wrong.
  bool Check(std::string* why) const;

  Eigen::Matrix3d K() const;

  // The distorted pixel of a point in C; empty when the point is not in front of the camera
  // (z <= 1e-9). Pixels outside the image are returned too.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_C) const;
  // Applies the distortion to normalised coordinates (x/z, y/z).
  Eigen::Vector2d Distort(const Eigen::Vector2d& xn) const;
  // The ray through a distorted pixel, as (x, y, 1) in C (OpenCV's iterative undistortion).
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel) const;
  // True when the pixel lies inside the image (needs width and height).
  bool InImage(const Eigen::Vector2d& pixel) const;

  // A camera whose vertical field of view is `fovy_rad`, square pixels, centred principal point.
  static PinholeCamera FromFovY(int width, int height, double fovy_rad);
};

}  // namespace tenax
