#pragma once
// Map points from one view of a flat floor, for a ground robot whose camera mount is known.
//
// The floor is the plane n_C . X = h in the camera frame (n_C the floor's unit normal pointing
// from the camera down to it, h the camera's height above it): the ray of a pixel the ground mask
// calls floor meets it at X = ray * h / (n_C . ray). So one frame's floor corners have metric
// depths at once, without the parallax that two-view initialisation waits for — in front of a
// bare wall, or turning on the spot, it may never come (docs/VLM.md, step 10).
//
//   const cv::Mat inner = FloorInterior(mask, 4);
//   for (const FloorPoint& f : PointsOnFloor(keypoints, inner, camera, n_C, 0.35, 3.5)) ...

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tenax/camera/pinhole_camera.h"

namespace tenax {

struct FloorPoint {
  int keypoint = -1;    // index into the keypoints given
  Eigen::Vector3d p_C;  // on the floor, in the camera frame
};

// The mask's floor (non-zero) shrunk by margin_px: pixels within the margin of anything that is
// not floor (a wall's foot, an obstacle, the mask's errors along them) are left out. Empty in,
// empty out.
cv::Mat FloorInterior(const cv::Mat& mask, int margin_px);

// The keypoints on `interior` (non-zero) whose rays meet the floor in front of the camera within
// max_range_m of it, with where they meet it. Far floor points are left out because their depth
// grows as 1 / (n_C . ray): near the horizon a tenth of a degree of the mount's pitch moves them
// by tens of per cent.
std::vector<FloorPoint> PointsOnFloor(const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& interior,
                                      const PinholeCamera& camera, const Eigen::Vector3d& n_C, double height_m,
                                      double max_range_m);

}  // namespace tenax
