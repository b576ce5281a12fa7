#include "tenax/explore/drive_runner.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "tenax/geometry/trajectory.h"
#include "tenax/sim/simulator.h"

namespace tenax {
namespace {

// The paper's claim in small: the active controller drives for a minute in the default world
// with no localization, keeps moving and does not collide (oracle segmentation isolates the
// controller from the segmenter).
TEST(DriveRunner, OneMinuteWithTheOracleDoesNotCollide) {
  DriveOptions o;
  o.world = *ResolveWorld("default");
  o.seconds = 60.0;
  o.segmenter = "oracle";
  o.sim.camera.width = 160;
  o.sim.camera.height = 120;
  o.progress = false;
  const auto out = std::filesystem::temp_directory_path() / "tenax_drive_test";
  std::filesystem::remove_all(out);
  auto m = RunDrive(o, out);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ((*m)["collisions"].get<int>(), 0);
  EXPECT_GE((*m)["moving_fraction"].get<double>(), 0.9);
  EXPECT_GT((*m)["distance_m"].get<double>(), 5.0);
  EXPECT_GT((*m)["coverage_seen"].get<double>(), 0.3);
  EXPECT_TRUE(std::filesystem::exists(out / "plots" / "topdown.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "plots" / "overlays.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "trajectory.txt"));
}

// Two empty 3 m x 3 m rooms: the divider at x = 0 has a 1.2 m doorway for y in [0, 1.2]; the
// robot starts in the west room facing away from it.
std::filesystem::path TwoSmallRooms() {
  const auto p = std::filesystem::temp_directory_path() / "tenax_two_small_rooms.xml";
  std::ofstream(p) << R"(<mujoco>
  <asset>
    <texture name="gen_carpet_1" type="2d" builtin="flat" width="512" height="512"/>
    <texture name="gen_poster_2" type="2d" builtin="flat" width="512" height="512"/>
    <material name="floor" texture="gen_carpet_1" texuniform="true"/>
    <material name="wall" texture="gen_poster_2" texuniform="true"/>
  </asset>
  <worldbody>
    <light pos="0 0 2.8" dir="0 0 -1"/>
    <geom name="floor" type="plane" pos="0 0 0" size="3 1.5 0.1" material="floor"/>
    <geom name="wall_north" type="box" pos="0 1.55 0.75" size="3.1 0.05 0.75" material="wall"/>
    <geom name="wall_south" type="box" pos="0 -1.55 0.75" size="3.1 0.05 0.75" material="wall"/>
    <geom name="wall_west" type="box" pos="-3.05 0 0.75" size="0.05 1.5 0.75" material="wall"/>
    <geom name="wall_east" type="box" pos="3.05 0 0.75" size="0.05 1.5 0.75" material="wall"/>
    <geom name="divider_south" type="box" pos="0 -0.75 0.75" size="0.05 0.75 0.75" material="wall"/>
    <geom name="divider_north" type="box" pos="0 1.35 0.75" size="0.05 0.15 0.75" material="wall"/>
    <site name="spawn" pos="-1.5 -0.5 0" euler="0 0 180"/>
  </worldbody>
</mujoco>
)";
  return p;
}

// Wall following (wall_follower.h) finds the doorway: following a wall from the start, the robot
// is in the east room within 120 s, without a collision, whichever side it follows (the two seeds
// draw both): the boundary of the free space leads through the doorway either way. The look-around
// loops on the way (about 18 s each) turn away from the followed wall.
TEST(DriveRunner, FollowingAWallLeadsThroughTheDoorwayIntoTheNextRoom) {
  std::set<std::string> sides;
  for (uint64_t seed : {1u, 3u}) {
    DriveOptions o;
    o.world = TwoSmallRooms();
    o.seconds = 120.0;
    o.segmenter = "oracle";
    o.sim.camera.width = 160;
    o.sim.camera.height = 120;
    o.controller.seed = seed;
    o.controller.wall_after_min_s = 0.0;
    o.controller.wall_after_max_s = 0.5;
    o.controller.wall_spell_min_s = o.controller.wall_spell_max_s = 300.0;
    o.progress = false;
    o.write_plots = false;
    const auto out = std::filesystem::temp_directory_path() / ("tenax_drive_wall_test_" + std::to_string(seed));
    std::filesystem::remove_all(out);
    auto m = RunDrive(o, out);
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ((*m)["collisions"].get<int>(), 0) << "seed " << seed;
    EXPECT_GE((*m)["wall_follow_spells"].get<int>(), 1) << "seed " << seed;
    EXPECT_EQ((*m)["wall_follow_spells_no_wall"].get<int>(), 0) << "seed " << seed;
    std::ifstream events(out / "events.jsonl");
    std::string followed;
    for (std::string line; std::getline(events, line);) {
      const auto e = nlohmann::json::parse(line);
      if (e["type"] == "wall_follow_start") sides.insert(followed = e["side"].get<std::string>());
      if (e["type"] == "look_around_loop" && e["at_wall"].get<bool>()) {
        EXPECT_NE(e["side"].get<std::string>(), followed) << "seed " << seed << ": a loop turned into the wall";
      }
    }
    const auto trajectory = ReadTumTrajectory(out / "trajectory.txt");
    ASSERT_TRUE(trajectory) << trajectory.error().message;
    double max_x = -1e9;
    for (const StampedPose& p : *trajectory) max_x = std::max(max_x, p.T_W_X.translation().x());
    EXPECT_GT(max_x, 0.5) << "seed " << seed << ": the robot stayed in the west room";
  }
  EXPECT_EQ(sides.size(), 2u) << "both sides followed";
}

}  // namespace
}  // namespace tenax
