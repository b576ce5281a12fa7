#include "tenax/control/wall_follower.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tenax {
namespace {

// A straight wall along x at lateral offset y (base frame), points every 5 cm over x in [x0, x1].
std::vector<Eigen::Vector2d> Wall(double y, double x0, double x1) {
  std::vector<Eigen::Vector2d> p;
  for (double x = x0; x <= x1 + 1e-9; x += 0.05) p.emplace_back(x, y);
  return p;
}

TEST(WallFollower, AParallelWallAtTheSetDistanceNeedsNoTurn) {
  const WallFollowerOptions o;
  const auto e = FollowWall(Wall(-o.distance_m, -1.0, 1.0), -1.0, o);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->error, 0.0, 1e-9);
  // The same wall on the left, followed on the left.
  const auto l = FollowWall(Wall(o.distance_m, -1.0, 1.0), 1.0, o);
  ASSERT_TRUE(l);
  EXPECT_NEAR(l->error, 0.0, 1e-9);
}

TEST(WallFollower, TooFarTurnsTowardsTheWallTooNearAwayBounded) {
  const WallFollowerOptions o;
  const auto far = FollowWall(Wall(-1.0, -1.0, 1.0), -1.0, o);  // right wall, 1 m
  ASSERT_TRUE(far);
  EXPECT_NEAR(far->error, -o.max_toward_rad, 1e-9);  // right, by the bound (gain x 0.4 m > 0.25)
  const auto near = FollowWall(Wall(-0.5, -1.0, 1.0), -1.0, o);
  ASSERT_TRUE(near);
  EXPECT_NEAR(near->error, o.away_gain * 0.1, 1e-9);  // left, 0.1 m too near
  const auto left_far = FollowWall(Wall(1.0, -1.0, 1.0), 1.0, o);
  ASSERT_TRUE(left_far);
  EXPECT_NEAR(left_far->error, o.max_toward_rad, 1e-9);  // a left wall too far: turn left
}

TEST(WallFollower, AWallAheadTurnsTheRobotAlongIt) {
  // A wall across the way 1.4 m ahead (1 m beyond the look-ahead point), followed on the right:
  // turn left by about a quarter turn.
  const WallFollowerOptions o;
  std::vector<Eigen::Vector2d> p;
  for (double y = -2.0; y <= 2.0; y += 0.05) p.emplace_back(o.lookahead_m + 1.0, y);
  const auto e = FollowWall(p, -1.0, o);
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->error, M_PI / 2 - o.max_toward_rad, 0.05);
  const auto l = FollowWall(p, 1.0, o);
  ASSERT_TRUE(l);
  EXPECT_NEAR(l->error, -(M_PI / 2 - o.max_toward_rad), 0.05);  // on the left: turn right
}

TEST(WallFollower, AtAnOutsideCornerTheRobotTurnsRoundIt) {
  // The right wall ended 0.2 m behind the robot (a doorway's jamb): the nearest point is the
  // jamb's end, behind and to the right, and the robot turns right, towards the opening.
  const WallFollowerOptions o;
  const auto e = FollowWall(Wall(-o.distance_m, -2.0, -0.2), -1.0, o);
  ASSERT_TRUE(e);
  EXPECT_LT(e->error, -0.3);
}

TEST(WallFollower, AWallAheadTakesOverBeforeTheWayIsTooShortToDrive) {
  // Along a right wall at the set distance, a wall across the way 0.95 m ahead of the base
  // centre (a corridor of 0.9 m is the least the controller drives into): already nearer than
  // the side wall from the look-ahead point, so the robot turns left, along it.
  const WallFollowerOptions o;
  std::vector<Eigen::Vector2d> p = Wall(-o.distance_m, -1.0, 0.95);
  for (double y = -o.distance_m; y <= 2.0; y += 0.05) p.emplace_back(0.95, y);
  const auto e = FollowWall(p, -1.0, o);
  ASSERT_TRUE(e);
  EXPECT_GT(e->error, 0.5);
}

TEST(WallFollower, AtAnInsideCornerTheWallLeftBehindDoesNotCount) {
  // Followed on the right, the robot turned a quarter left at a corner: the wall it followed is
  // now behind it (0.6 m from the base centre), the new one on its right at 0.9 m. It goes on
  // along the new one.
  const WallFollowerOptions o;
  std::vector<Eigen::Vector2d> p;
  for (double y = -2.0; y <= 2.0; y += 0.05) p.emplace_back(-o.distance_m, y);  // behind
  for (double x = -0.6; x <= 2.0; x += 0.05) p.emplace_back(x, -0.9);           // on the right
  const auto e = FollowWall(p, -1.0, o);
  ASSERT_TRUE(e);
  // Along the new wall's tangent; the old one, 0.6 m from the base, keeps it from closing in on
  // the new one for now (the clearance kept is the body's to any point on that side).
  EXPECT_NEAR(e->error, 0.0, 1e-9);
}

TEST(WallFollower, NoWallOnTheSideOrInRangeIsNone) {
  const WallFollowerOptions o;
  EXPECT_FALSE(FollowWall(Wall(0.6, -1.0, 1.0), -1.0, o));   // on the left, followed on the right
  EXPECT_FALSE(FollowWall(Wall(-2.0, -1.0, 1.0), -1.0, o));  // beyond range_m
  EXPECT_FALSE(FollowWall({}, 1.0, o));
}

}  // namespace
}  // namespace tenax
