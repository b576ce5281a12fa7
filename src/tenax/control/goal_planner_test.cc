#include "tenax/control/goal_planner.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace tenax {
namespace {

constexpr int kW = 160, kH = 120;

cv::Mat Empty() { return cv::Mat(kH, kW, CV_8UC1, cv::Scalar(0)); }

// Floor seen by a pitched camera: a trapezoid from the bottom edge to a horizon row.
cv::Mat OpenFloor(int horizon = 40) {
  cv::Mat m = Empty();
  std::vector<cv::Point> poly = {{0, kH - 1}, {kW - 1, kH - 1}, {kW - 1, horizon}, {0, horizon}};
  cv::fillConvexPoly(m, poly, cv::Scalar(255));
  return m;
}

TEST(GoalPlanner, GaussianOfARectangleIsKnown) {
  cv::Mat m = Empty();
  m(cv::Rect(20, 60, 41, 31)).setTo(255);  // x 20..60, y 60..90, touching nothing at the bottom
  GoalPlannerOptions o;
  o.reachable_only = false;
  o.goal_metric = GoalPlannerOptions::GoalMetric::kPaperEuclidean;
  o.goal_edge_clearance = 0.0;  // the paper's Eq. 2 alone
  const GoalPlan plan = GoalPlanner(o).Plan(m);
  ASSERT_TRUE(plan.has_goal);
  EXPECT_NEAR(plan.mean.x(), 40.0, 1e-9);
  EXPECT_NEAR(plan.mean.y(), 75.0, 1e-9);
  EXPECT_NEAR(plan.variance.x(), (41.0 * 41.0 - 1) / 12.0, 1e-6);
  EXPECT_NEAR(plan.variance.y(), (31.0 * 31.0 - 1) / 12.0, 1e-6);
  EXPECT_NEAR(plan.main_angle, std::atan(plan.variance.y() / plan.variance.x()), 1e-12);  // Eq. 1
  EXPECT_EQ(plan.lines.size(), 11u);
  // The farthest pixel of the rectangle from o_image (80, 119) is its top-left corner (20, 60);
  // the fan of lines through the mean passes within reach of it.
  EXPECT_LT((plan.goal - Eigen::Vector2d(20, 60)).norm(), 6.0) << plan.goal.transpose();
}

TEST(GoalPlanner, OpenFloorGoalIsFarAndAhead) {
  const GoalPlan plan = GoalPlanner().Plan(OpenFloor());
  ASSERT_TRUE(plan.has_goal);
  EXPECT_NEAR(plan.goal.x(), 80.0, 8.0);  // the forward metric: straight ahead, not a corner
  GoalPlannerOptions paper;
  paper.goal_metric = GoalPlannerOptions::GoalMetric::kPaperEuclidean;
  const GoalPlan corner = GoalPlanner(paper).Plan(OpenFloor());
  EXPECT_GT(std::abs(corner.goal.x() - 80.0), 60.0);  // Eq. 2 as written picks an image corner
  EXPECT_NEAR(plan.origin.x(), 80.0, 1e-12);
  EXPECT_NEAR(plan.origin.y(), 119.0, 1e-12);
  EXPECT_LE(plan.goal.y(), 42.0);  // at the far edge of the floor
}

TEST(GoalPlanner, CorridorGoalIsAtItsFarEnd) {
  cv::Mat m = Empty();
  std::vector<cv::Point> poly = {{40, kH - 1}, {120, kH - 1}, {86, 30}, {74, 30}};
  cv::fillConvexPoly(m, poly, cv::Scalar(255));
  for (auto variant : {GoalPlannerOptions::MainLine::kPaper, GoalPlannerOptions::MainLine::kPrincipalAxis}) {
    GoalPlannerOptions o;
    o.main_line = variant;
    const GoalPlan plan = GoalPlanner(o).Plan(m);
    ASSERT_TRUE(plan.has_goal);
    // Near its far end, where it is still wide enough for the goal's edge clearance (8 px a side).
    EXPECT_LE(plan.goal.y(), 42.0);
    EXPECT_NEAR(plan.goal.x(), 80.0, 8.0);
  }
  // The principal axis of a corridor runs along it (near vertical in the image).
  GoalPlannerOptions pa;
  pa.main_line = GoalPlannerOptions::MainLine::kPrincipalAxis;
  const double a = GoalPlanner(pa).Plan(m).main_angle;
  EXPECT_NEAR(std::abs(std::sin(a)), 1.0, 0.05);
}

TEST(GoalPlanner, ObstacleOnOneSideSendsTheGoalToTheOther) {
  cv::Mat left = OpenFloor();
  left(cv::Rect(0, 40, 100, 45)).setTo(0);  // an obstacle covering the left side's far floor
  cv::Mat right;
  cv::flip(left, right, 1);
  for (auto variant : {GoalPlannerOptions::MainLine::kPaper, GoalPlannerOptions::MainLine::kPrincipalAxis}) {
    GoalPlannerOptions o;
    o.main_line = variant;
    const GoalPlan l = GoalPlanner(o).Plan(left), r = GoalPlanner(o).Plan(right);
    ASSERT_TRUE(l.has_goal && r.has_goal);
    EXPECT_GE(l.goal.x(), 100.0);
    EXPECT_LT(r.goal.x(), 60.0);
    // The principal-axis fan mirrors with the mask; Eq. 1's slope v_y / v_x is always positive, so
    // its fan does not, and the goals differ by the lines' spacing.
    if (variant == GoalPlannerOptions::MainLine::kPrincipalAxis) EXPECT_NEAR(r.goal.x(), kW - 1 - l.goal.x(), 1.0);
  }
}

TEST(GoalPlanner, NoGroundMeansNoGoal) {
  EXPECT_FALSE(GoalPlanner().Plan(Empty()).has_goal);
  cv::Mat specks = Empty();
  specks(cv::Rect(10, 110, 3, 3)).setTo(255);  // 9 pixels: under 1 % of the image
  EXPECT_FALSE(GoalPlanner().Plan(specks).has_goal);
  // Ground that does not touch the bottom is out of reach.
  cv::Mat far = Empty();
  far(cv::Rect(40, 20, 80, 40)).setTo(255);
  EXPECT_FALSE(GoalPlanner().Plan(far).has_goal);
}

TEST(GoalPlanner, NoiseAboveTheFloorDoesNotMoveTheGoal) {
  const cv::Mat clean = OpenFloor(60);
  cv::Mat noisy = clean.clone();
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> ux(0, kW - 1), uy(0, 50);
  for (int i = 0; i < 400; ++i) noisy.at<uint8_t>(uy(rng), ux(rng)) = 255;  // false ground specks
  const GoalPlan a = GoalPlanner().Plan(clean), b = GoalPlanner().Plan(noisy);
  ASSERT_TRUE(a.has_goal && b.has_goal);
  EXPECT_LT((a.goal - b.goal).norm(), 3.0);
  EXPECT_LT((a.mean - b.mean).norm(), 0.5);
}

}  // namespace
}  // namespace tenax
