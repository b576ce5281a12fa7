#include "tenax/sim/free_space.h"

#include <gtest/gtest.h>

namespace tenax {
namespace {

WorldInfo Room() {
  WorldInfo w;
  Footprint floor;
  floor.half_x = 2;
  floor.half_y = 1;
  w.floors.push_back(floor);
  w.floor_min_x = -2, w.floor_max_x = 2, w.floor_min_y = -1, w.floor_max_y = 1;
  Footprint pillar;
  pillar.shape = Footprint::Shape::kCircle;
  pillar.x = 1.0;
  pillar.radius = 0.3;
  Footprint box;
  box.x = -1.0;
  box.half_x = 0.2;
  box.half_y = 0.1;
  box.yaw = M_PI / 2;  // now 0.1 along x, 0.2 along y
  w.obstacles = {pillar, box};
  return w;
}

TEST(FreeSpace, DistancesAndFreeDiscs) {
  const WorldInfo w = Room();
  EXPECT_NEAR(DistanceToObstacles(w, 1.0, 0.8), 0.5, 1e-12);
  EXPECT_NEAR(DistanceToObstacles(w, -1.0, 0.5), 0.3, 1e-12);  // rotated box: half 0.2 along y
  EXPECT_NEAR(DistanceToObstacles(w, -0.6, 0.0), 0.3, 1e-12);  // and 0.1 along x
  EXPECT_TRUE(IsFree(w, 0.0, 0.0, 0.2));
  EXPECT_FALSE(IsFree(w, 1.0, 0.4, 0.2));   // touches the pillar
  EXPECT_FALSE(IsFree(w, 1.9, 0.0, 0.2));   // over the floor's edge
  EXPECT_FALSE(OnFloor(w, 2.5, 0.0));
}

TEST(FreeSpace, WhyADiscIsNotFreeNamesTheObstacleOrTheFloor) {
  WorldInfo w = Room();
  w.obstacles[0].name = "pillar";
  EXPECT_EQ(WhyNotFree(w, 0.0, 0.0, 0.2), "");
  EXPECT_EQ(WhyNotFree(w, 1.0, 0.1, 0.2), "inside obstacle 'pillar'");
  EXPECT_EQ(WhyNotFree(w, 1.0, 0.45, 0.2), "0.15 m from obstacle 'pillar'");
  EXPECT_EQ(WhyNotFree(w, 1.9, -0.5, 0.2), "off the floor");
}

TEST(FreeSpace, SampledPosesAreFreeAndDeterministic) {
  const WorldInfo w = Room();
  std::mt19937_64 a(3), b(3);
  for (int i = 0; i < 50; ++i) {
    const auto p = SampleFreePose(w, 0.2, a);
    const auto q = SampleFreePose(w, 0.2, b);
    ASSERT_TRUE(p && q);
    EXPECT_TRUE(IsFree(w, p->x, p->y, 0.2));
    EXPECT_EQ(p->x, q->x);
  }
}

}  // namespace
}  // namespace tenax
