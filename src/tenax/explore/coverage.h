#pragma once
// Coverage of a world's floor on a metric grid: which reachable cells came into the camera's view
// (within a range) and which the robot's body passed over.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/geometry/se3.h"
#include "tenax/sim/simulator.h"

namespace tenax {

class CoverageGrid {
 public:
  // Cells of `cell_m` over the floor; reachable = free for a disc of `robot_radius` and connected
  // (4-neighbours) to the cell of `start`.
  CoverageGrid(const WorldInfo& world, double cell_m, double robot_radius, const Eigen::Vector2d& start);

  // Marks the reachable cells under ground pixels (true mask) whose back-projected floor point is
  // within `range_m` of the camera; every `stride`-th pixel in both directions.
  void AddView(const cv::Mat& ground_mask, const cv::Mat& depth_m, const PinholeCamera& camera, const SE3& T_W_C,
               double range_m, int stride = 4);
  // Marks the reachable cells within `radius` of a base position.
  void AddVisit(const Eigen::Vector2d& xy, double radius);

  int reachable() const { return reachable_count_; }
  double seen_fraction() const;
  double visited_fraction() const;
  double cell() const { return cell_; }
  // Centres of the reachable, seen and visited cells (for pictures).
  std::vector<Eigen::Vector2d> Centres(int which) const;  // 0 reachable, 1 seen, 2 visited

 private:
  bool Index(double x, double y, int* i) const;
  double x0_, y0_, cell_;
  int nx_, ny_;
  std::vector<uint8_t> reachable_, seen_, visited_;
  int reachable_count_ = 0, seen_count_ = 0, visited_count_ = 0;
};

}  // namespace tenax
