#include "tenax/control/obstacle_memory.h"

#include <cmath>

#include <gtest/gtest.h>

namespace tenax {
namespace {

TEST(ObstacleMemory, PointsMoveWithTheRobotAndAgeOut) {
  ObstacleMemory m;
  m.Add({{1.0, 0.0}});
  m.Move(0.5, 0.0, 1.0);  // half a metre forward
  EXPECT_NEAR(m.NearestDistance(), 0.5, 1e-12);
  m.Move(0.0, M_PI / 2, 1.0);  // a quarter turn left: the point is now on the right
  EXPECT_FALSE(m.ArcIsFree(0.0, 0.0, 0.0, 0.6));
  EXPECT_TRUE(m.ArcIsFree(0.3, 0.0, 1.0, 0.3));   // driving ahead passes it
  EXPECT_FALSE(m.ArcIsFree(0.3, -1.2, 2.0, 0.3));  // turning right into it does not
  ObstacleMemoryOptions short_lived;
  short_lived.max_age_s = 1.0;
  ObstacleMemory n(short_lived);
  n.Add({{1.0, 0.0}});
  n.Move(0.0, 0.0, 1.5);
  EXPECT_EQ(n.size(), 0u);
}

TEST(ObstacleMemory, PointsAreForgottenByMotionNotByStandingStill) {
  ObstacleMemoryOptions o;
  o.max_travel_m = 1.0;
  o.max_turn_rad = 2.0 * M_PI;
  ObstacleMemory m(o);
  m.Add({{0.0, 0.4}});  // beside the body, out of view
  m.Move(0.0, 0.0, 30.0);  // standing still for half a minute
  EXPECT_EQ(m.size(), 1u);
  m.Move(0.0, 0.6, 5.0);  // turning on the spot, half a circle
  EXPECT_EQ(m.size(), 1u);
  m.Move(0.0, 0.6, 6.0);  // past a full circle
  EXPECT_EQ(m.size(), 0u);
  ObstacleMemory d(o);
  d.Add({{2.5, 0.0}});
  d.Move(0.5, 0.0, 1.9);
  EXPECT_EQ(d.size(), 1u);
  d.Move(0.5, 0.0, 0.2);  // 1.05 m driven
  EXPECT_EQ(d.size(), 0u);
}

TEST(ObstacleMemory, AnObstacleRoundedAtTheWallFollowersDistanceIsRememberedForALap) {
  // Session 37's bug: rounding a doorway's jamb, out of view beside the body, the memory forgot it
  // after 3 m of travel and the wall follower turned into it. A lap at 0.6 m is 3.8 m.
  ObstacleMemory m;
  m.Add({{0.0, 0.6}});
  const double v = 0.2, omega = v / 0.6;
  const int steps = static_cast<int>(std::ceil(2.0 * M_PI / omega * 15));
  for (int i = 0; i < steps; ++i) m.Move(v, omega, 1.0 / 15);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_NEAR(m.NearestDistance(), 0.6, 1e-9);
  m.Move(0.2, 0.0, 12.0);  // then 2.4 m straight on: over 6 m since it was seen
  EXPECT_EQ(m.size(), 0u);
}

TEST(ObstacleMemory, AWallInViewDoesNotCrowdOutWhatIsBesideTheBody) {
  // Session 9's bug: a store capped at 4000 points, the newest kept, filled with copies of a wall
  // in view within seconds, and the obstacle beside the body was forgotten.
  ObstacleMemory m;
  m.Add({{0.0, 0.35}});  // beside the body, out of view
  std::vector<Eigen::Vector2d> wall;
  for (int i = 0; i < 80; ++i) wall.push_back({1.0, -0.8 + 0.02 * i});
  for (int frame = 0; frame < 15 * 30; ++frame) {  // half a minute at 15 fps, facing the wall
    m.Move(0.0, 0.0, 1.0 / 15);
    m.Add(wall);
  }
  EXPECT_NEAR(m.NearestDistance(), 0.35, 1e-12);
  EXPECT_LE(m.size(), 1u + wall.size());  // the wall seen again replaces itself
}

TEST(ObstacleMemory, ANewSightingRenewsThePointItReplaces) {
  ObstacleMemoryOptions o;
  o.max_travel_m = 1.0;
  ObstacleMemory m(o);
  m.Add({{2.0, 0.0}});
  m.Move(0.5, 0.0, 1.6);  // 0.8 m driven: the point is at 1.2 m
  m.Add({{1.2, 0.005}});  // seen again, in the same 2-cm square
  EXPECT_EQ(m.size(), 1u);
  m.Move(0.5, 0.0, 1.0);  // 1.3 m since the first sighting, 0.5 m since the second
  EXPECT_EQ(m.size(), 1u);
  EXPECT_NEAR(m.NearestDistance(), std::hypot(0.7, 0.005), 1e-12);
}

TEST(ObstacleMemory, ArcMotionIsExact) {
  // A full circle of radius 1 m (10 s) brings a point back where it was.
  ObstacleMemoryOptions o;
  o.max_age_s = 20.0;
  o.max_travel_m = 10.0;
  o.max_turn_rad = 10.0;
  ObstacleMemory m(o);
  m.Add({{0.5, 0.2}});
  for (int i = 0; i < 100; ++i) m.Move(2 * M_PI / 10.0, 2 * M_PI / 10.0, 0.1);
  EXPECT_NEAR(m.NearestDistance(), std::hypot(0.5, 0.2), 1e-9);
}

}  // namespace
}  // namespace tenax
