#include "tenax/explore/drive_runner.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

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

// A test world in the temporary folder: flat textures, one light, and `bodies` (the worldbody's
// geoms and the spawn site).
std::filesystem::path WriteTestWorld(const std::string& file, const std::string& bodies) {
  const auto p = std::filesystem::temp_directory_path() / file;
  std::ofstream(p) << R"(<mujoco>
  <asset>
    <texture name="gen_carpet_1" type="2d" builtin="flat" width="512" height="512"/>
    <texture name="gen_poster_2" type="2d" builtin="flat" width="512" height="512"/>
    <material name="floor" texture="gen_carpet_1" texuniform="true"/>
    <material name="wall" texture="gen_poster_2" texuniform="true"/>
  </asset>
  <worldbody>
    <light pos="0 0 2.8" dir="0 0 -1"/>
)" << bodies << R"(  </worldbody>
</mujoco>
)";
  return p;
}

// The floor of a room spanning [-hx, hx] x [-hy, hy] and its four walls, 5 cm thick, 1.5 m high.
std::string FloorAndWalls(double hx, double hy) {
  std::ostringstream xml;
  xml << "    <geom name=\"floor\" type=\"plane\" pos=\"0 0 0\" size=\"" << hx << " " << hy
      << " 0.1\" material=\"floor\"/>\n";
  auto wall = [&](const char* name, double x, double y, double sx, double sy) {
    xml << "    <geom name=\"" << name << "\" type=\"box\" pos=\"" << x << " " << y << " 0.75\" size=\"" << sx << " "
        << sy << " 0.75\" material=\"wall\"/>\n";
  };
  wall("wall_north", 0.0, hy + 0.05, hx + 0.1, 0.05);
  wall("wall_south", 0.0, -hy - 0.05, hx + 0.1, 0.05);
  wall("wall_west", -hx - 0.05, 0.0, 0.05, hy);
  wall("wall_east", hx + 0.05, 0.0, 0.05, hy);
  return xml.str();
}

// Two empty 3 m x 3 m rooms: the divider at x = 0 has a 1.2 m doorway for y in [0, 1.2]; the
// robot starts in the west room facing away from it.
std::filesystem::path TwoSmallRooms() {
  return WriteTestWorld("tenax_two_small_rooms.xml", FloorAndWalls(3.0, 1.5) + R"(
    <geom name="divider_south" type="box" pos="0 -0.75 0.75" size="0.05 0.75 0.75" material="wall"/>
    <geom name="divider_north" type="box" pos="0 1.35 0.75" size="0.05 0.15 0.75" material="wall"/>
    <site name="spawn" pos="-1.5 -0.5 0" euler="0 0 180"/>
)");
}

// The run's events.jsonl, one JSON object per line.
std::vector<nlohmann::json> ReadEvents(const std::filesystem::path& out) {
  std::vector<nlohmann::json> events;
  std::ifstream in(out / "events.jsonl");
  for (std::string line; std::getline(in, line);) events.push_back(nlohmann::json::parse(line));
  return events;
}

// A drive with the oracle's masks at 160 x 120 whose first wall-following spell begins at once
// and outlasts the drive.
DriveOptions WallSpellFromTheStart(const std::filesystem::path& world, double seconds, uint64_t seed) {
  DriveOptions o;
  o.world = world;
  o.seconds = seconds;
  o.segmenter = "oracle";
  o.sim.camera.width = 160;
  o.sim.camera.height = 120;
  o.controller.seed = seed;
  o.controller.wall_after_min_s = 0.0;
  o.controller.wall_after_max_s = 0.5;
  o.controller.wall_spell_min_s = o.controller.wall_spell_max_s = 300.0;
  o.progress = false;
  o.write_plots = false;
  return o;
}

// Wall following (wall_follower.h) finds the doorway: following a wall from the start, the robot
// is in the east room within 120 s, without a collision, whichever side it follows (the two seeds
// draw both): the boundary of the free space leads through the doorway either way. The look-around
// loops on the way (about 18 s each) turn away from the followed wall.
TEST(DriveRunner, FollowingAWallLeadsThroughTheDoorwayIntoTheNextRoom) {
  std::set<std::string> sides;
  for (uint64_t seed : {1u, 3u}) {
    const DriveOptions o = WallSpellFromTheStart(TwoSmallRooms(), 120.0, seed);
    const auto out = std::filesystem::temp_directory_path() / ("tenax_drive_wall_test_" + std::to_string(seed));
    std::filesystem::remove_all(out);
    auto m = RunDrive(o, out);
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ((*m)["collisions"].get<int>(), 0) << "seed " << seed;
    EXPECT_GE((*m)["wall_follow_spells"].get<int>(), 1) << "seed " << seed;
    EXPECT_EQ((*m)["wall_follow_spells_no_wall"].get<int>(), 0) << "seed " << seed;
    std::string followed;
    for (const nlohmann::json& e : ReadEvents(out)) {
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

// A 6 m x 6 m room with a cylinder in the middle; the robot starts with the cylinder in view
// ahead on its left (30 deg, 1.4 m) and every wall beyond the follower's range.
std::filesystem::path RoomWithAnIsland() {
  return WriteTestWorld("tenax_room_with_an_island.xml", FloorAndWalls(3.0, 3.0) + R"(
    <geom name="island" type="cylinder" pos="0 0 0.5" size="0.27 0.5" material="wall"/>
    <site name="spawn" pos="-1.2 -0.7 0" euler="0 0 0"/>
)");
}

// Following a free-standing obstacle is not following the room's boundary: the spell ends
// ("island") once the heading has turned wall_island_turn_rad towards it, before a whole lap, and
// the robot does not touch it.
TEST(DriveRunner, AWallFollowingSpellRoundAnIslandEndsBeforeALap) {
  DriveOptions o = WallSpellFromTheStart(RoomWithAnIsland(), 40.0, 1);  // seed 1: the left side first
  o.controller.loop_min_s = o.controller.loop_max_s = 0.0;
  const auto out = std::filesystem::temp_directory_path() / "tenax_drive_island_test";
  std::filesystem::remove_all(out);
  auto m = RunDrive(o, out);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ((*m)["collisions"].get<int>(), 0);
  std::vector<std::string> starts, ends;
  for (const nlohmann::json& e : ReadEvents(out)) {
    if (e["type"] == "wall_follow_start") starts.push_back(e["side"].get<std::string>());
    if (e["type"] == "wall_follow_end") ends.push_back(e["reason"].get<std::string>());
  }
  ASSERT_FALSE(starts.empty());
  ASSERT_EQ(starts.front(), "left") << "the test's seed no longer draws the island's side";
  ASSERT_FALSE(ends.empty());
  EXPECT_EQ(ends.front(), "island");
}

}  // namespace
}  // namespace tenax
