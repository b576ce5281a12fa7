#include "tenax/sim/floor_plan.h"

#include <gtest/gtest.h>

namespace tenax {
namespace {

// A labelled layer (the map's keyframes by submap) gets a legend line of its own below the plan;
// unlabelled ones (coverage) do not change the picture's size.
TEST(FloorPlan, LabelledLayersGetALegendLineBelowThePlan) {
  WorldInfo world;  // the default 10 m x 10 m floor
  const std::vector<Eigen::Vector2d> path = {{0.0, 0.0}, {1.0, 0.5}};
  const cv::Mat plain = DrawFloorPlan(world, path, {}, 40.0, {{0.5, {{1.0, 1.0}}, cv::Scalar(200, 235, 200), ""}});
  const cv::Mat labelled = DrawFloorPlan(
      world, path, {}, 40.0, {{0.06, {{1.0, 1.0}}, cv::Scalar(0, 140, 255), "orange: submap 0's keyframes"}});
  EXPECT_EQ(plain.cols, labelled.cols);
  EXPECT_EQ(labelled.rows, plain.rows + 18);
  // The strip holds the legend's dark text.
  const cv::Mat strip = labelled.rowRange(plain.rows, labelled.rows);
  double darkest = 255.0;
  cv::minMaxLoc(strip.reshape(1), &darkest);
  EXPECT_LT(darkest, 120.0);
}

}  // namespace
}  // namespace tenax
