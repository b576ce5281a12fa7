#include "tenax/explore/coverage.h"

#include <gtest/gtest.h>

namespace tenax {
namespace {

WorldInfo Box(double hx, double hy) {
  WorldInfo w;
  Footprint floor;
  floor.half_x = hx;
  floor.half_y = hy;
  w.floors = {floor};
  w.floor_min_x = -hx, w.floor_max_x = hx, w.floor_min_y = -hy, w.floor_max_y = hy;
  return w;
}

TEST(CoverageGrid, ReachableCellsAndVisits) {
  WorldInfo w = Box(1.0, 1.0);
  CoverageGrid g(w, 0.1, 0.2, {0, 0});
  // Cells whose centre is 0.2 m inside the 2 m square: 16 x 16 (centres from -0.75 to 0.75).
  EXPECT_EQ(g.reachable(), 16 * 16);
  g.AddVisit({0.0, 0.0}, 0.2);
  EXPECT_GT(g.visited_fraction(), 0.0);
  EXPECT_LT(g.visited_fraction(), 0.1);
  // A wall across the middle leaves only the start's half reachable.
  Footprint wall;
  wall.half_x = 0.05;
  wall.half_y = 1.0;
  w.obstacles = {wall};
  CoverageGrid half(w, 0.1, 0.2, {-0.6, 0});
  EXPECT_LT(half.reachable(), 16 * 8);
  EXPECT_GT(half.reachable(), 16 * 4);
}

TEST(CoverageGrid, ViewsMarkTheFloorUnderGroundPixelsWithinRange) {
  const WorldInfo w = Box(5.0, 5.0);
  CoverageGrid g(w, 0.1, 0.2, {0, 0});
  const PinholeCamera cam = PinholeCamera::FromFovY(64, 48, M_PI / 3);
  // A camera 1 m above the floor looking straight down: it sees a patch around the origin.
  const SE3 T_W_C(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())), Eigen::Vector3d(0, 0, 1));
  cv::Mat mask(48, 64, CV_8UC1, cv::Scalar(255)), depth(48, 64, CV_32F, cv::Scalar(1.0f));
  g.AddView(mask, depth, cam, T_W_C, 4.0, 2);
  const double patch = (2 * std::tan(M_PI / 6) * 64.0 / 48.0) * (2 * std::tan(M_PI / 6));  // m^2 seen
  EXPECT_NEAR(g.seen_fraction() * g.reachable() * 0.01, patch, 0.35 * patch);
  CoverageGrid none(w, 0.1, 0.2, {0, 0});
  none.AddView(mask, depth, cam, T_W_C, 0.5, 2);  // everything beyond 0.5 m
  EXPECT_EQ(none.seen_fraction(), 0.0);
}

}  // namespace
}  // namespace tenax
