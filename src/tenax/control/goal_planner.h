#pragma once
// The goal point planner of the paper's Algorithm 2, in image space: a Gaussian of the ground
// pixels, a main search line through their mean, a fan of lines around it, and p_goal, the ground
// pixel on those lines farthest from o_image (Eq. 2). o_image is the bottom-centre pixel
// (w/2, h-1), the image point nearest the robot (DESIGN.md). "Farthest" is Eq. 2's pixel distance
// or, by default, the distance along the view (see GoalMetric and docs/CONTROL.md).
//
//   GoalPlanner planner(GoalPlannerOptions{});
//   GoalPlan plan = planner.Plan(mask);
//   if (plan.has_goal) Steer(plan.goal);

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace tenax {

struct GoalPlannerOptions {
  enum class MainLine {
    kPaper,          // Eq. 1 as written: slope d_m = v_y / v_x through the mean
    kPrincipalAxis,  // the major axis of the ground pixels' full 2 x 2 covariance
  } main_line = MainLine::kPaper;
  enum class GoalMetric {
    // Eq. 2 as written: Euclidean pixel distance from o_image. On open floor its maximum is an
    // image corner at the horizon (the field of view, not the floor, ends there), and a robot
    // steering at it circles; kept for comparison.
    kPaperEuclidean,
    // The farthest ground along the view: the pixel nearest the horizon (smallest row), the most
    // central one among equals. Default.
    kForward,
  } goal_metric = GoalMetric::kForward;
  double line_interval_deg = 15.0;  // d: angle between neighbouring search lines
  int lines_each_side = 5;          // lines at main +- i d, i = 1..lines_each_side
  // Fewer ground pixels than this fraction of the image is "no ground" (empty G).
  double min_ground_fraction = 0.01;
  // Only ground connected to the bottom rows of the image (reachable from the robot) is used; a
  // patch of floor seen beyond an obstacle is not.
  bool reachable_only = true;
  // The goal keeps this lateral clearance (fraction of the image width) from non-ground: the mask
  // is eroded sideways before the search (the Gaussian uses the full mask), so that the goal is
  // not the floor pixel grazing an obstacle's silhouette. Falls back to the full mask when the
  // erosion leaves nothing.
  double goal_edge_clearance = 0.05;
};

struct GoalPlan {
  bool has_goal = false;          // false: no ground (recovery)
  Eigen::Vector2d mean{0, 0};     // m_x, m_y (pixels)
  Eigen::Vector2d variance{0, 0}; // v_x, v_y
  double main_angle = 0.0;        // radians, image axes (x right, y down)
  Eigen::Vector2d goal{0, 0};     // p_goal (pixels)
  Eigen::Vector2d origin{0, 0};   // o_image
  int ground_pixels = 0;
  // Each search line's two end points (inside the image), for drawing.
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> lines;
};

class GoalPlanner {
 public:
  explicit GoalPlanner(GoalPlannerOptions options = {}) : options_(options) {}
  // Plans on a CV_8UC1 mask (non-zero = ground).
  GoalPlan Plan(const cv::Mat& mask) const;
  // The mask reduced to the ground connected to the bottom row (what Plan uses when reachable_only).
  static cv::Mat ReachableGround(const cv::Mat& mask);

 private:
  GoalPlannerOptions options_;
};

// Draws a plan over an image (Fig. 4 style): mask tinted green, search lines and mean in blue,
// goal in red, o_image in yellow.
cv::Mat DrawPlan(const cv::Mat& bgr, const cv::Mat& mask, const GoalPlan& plan);

}  // namespace tenax
