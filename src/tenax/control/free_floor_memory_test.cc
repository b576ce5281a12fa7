#include "tenax/control/free_floor_memory.h"

#include <cmath>

#include <gtest/gtest.h>

namespace tenax {
namespace {

TEST(FreeFloorMemory, FloorSeenAheadIsStillFreeOnceBesideTheBody) {
  FreeFloorMemory floor;
  DeadReckoning odometry;
  floor.MarkFree(odometry, {{1.0, 0.3}});
  EXPECT_TRUE(floor.IsFree(odometry, {1.0, 0.3}));
  EXPECT_FALSE(floor.IsFree(odometry, {1.0, -0.3}));  // never seen
  odometry.Move(0.5, 0.0, 2.0);                       // a metre forward: the square is beside the body
  EXPECT_TRUE(floor.IsFree(odometry, {0.0, 0.3}));
  EXPECT_FALSE(floor.IsFree(odometry, {1.0, 0.3}));
  odometry.Move(0.0, M_PI / 2, 1.0);  // a quarter turn left: it is behind, to the right
  EXPECT_TRUE(floor.IsFree(odometry, {0.3, 0.0}) || floor.IsFree(odometry, {0.29, 0.0}));
  EXPECT_FALSE(floor.IsFree(odometry, {0.0, 0.3}));
}

TEST(FreeFloorMemory, AnObstacleFootMakesItsSquareUnknownAgain) {
  FreeFloorMemory floor;
  const DeadReckoning odometry;
  floor.MarkFree(odometry, {{0.5, 0.0}, {0.6, 0.0}});
  floor.MarkUnknown(odometry, {{0.6, 0.0}});
  EXPECT_TRUE(floor.IsFree(odometry, {0.5, 0.0}));
  EXPECT_FALSE(floor.IsFree(odometry, {0.6, 0.0}));
}

TEST(FreeFloorMemory, SquaresAreForgottenByMotionAndFreshAgainWhenSeen) {
  FreeFloorMemoryOptions o;
  o.max_travel_m = 1.0;
  o.max_turn_rad = 2.0 * M_PI;
  FreeFloorMemory floor(o);
  DeadReckoning odometry;
  floor.MarkFree(odometry, {{0.0, 0.4}});
  odometry.Move(0.0, 0.0, 60.0);  // standing still
  EXPECT_TRUE(floor.IsFree(odometry, {0.0, 0.4}));
  odometry.Move(0.0, 0.5, 4.0 * M_PI);  // a whole turn on the spot and back where it was facing
  EXPECT_TRUE(floor.IsFree(odometry, {0.0, 0.4}));
  odometry.Move(0.0, 0.5, 0.2);  // past the turn bound
  EXPECT_FALSE(floor.IsFree(odometry, {-0.04, 0.4}) && floor.IsFree(odometry, {0.04, 0.4}));
  floor.MarkFree(odometry, {{0.0, 0.4}});
  EXPECT_TRUE(floor.IsFree(odometry, {0.0, 0.4}));
}

TEST(FreeFloorMemory, StaleSquaresAreSweptOutAsTheStoreGrows) {
  FreeFloorMemoryOptions o;
  o.max_travel_m = 0.5;
  FreeFloorMemory floor(o);
  DeadReckoning odometry;
  for (int i = 0; i < 200; ++i) {
    std::vector<Eigen::Vector2d> row;
    for (int j = 0; j < 200; ++j) row.emplace_back(1.025, -4.975 + 0.05 * j);
    floor.MarkFree(odometry, row);
    odometry.Move(0.5, 0.0, 0.1);  // 5 cm on: a new row of squares each time
  }
  // 40 000 squares were marked; those within the last 0.5 m of travel (11 rows) are fresh.
  EXPECT_LT(floor.size(), 20000u);
  EXPECT_TRUE(floor.IsFree(odometry, {0.975, 0.025}));  // the last row, 5 cm nearer now
}

}  // namespace
}  // namespace tenax
