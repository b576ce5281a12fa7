#include "tenax/control/obstacle_memory.h"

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
