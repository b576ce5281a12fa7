#include "tenax/sim/drivers.h"

#include <gtest/gtest.h>

#include <fstream>

#include "tenax/sim/world_generator.h"

namespace tenax {
namespace {

// Drives for `seconds` with physics only (the driver needs no images); returns the distance.
double Wander(Simulator& sim, Driver& driver, double seconds) {
  const double fps = sim.options().camera.fps;
  double distance = 0.0;
  Eigen::Vector3d last = sim.T_W_B().translation();
  for (int i = 1; i <= static_cast<int>(seconds * fps); ++i) {
    const Command c = driver.Next(sim);
    sim.SetCommand(c.v, c.omega);
    sim.StepTo(i / fps);
    const Eigen::Vector3d p = sim.T_W_B().translation();
    distance += (p - last).norm();
    last = p;
  }
  return distance;
}

TEST(RandomWalk, WandersWithoutCollisionsInShippedAndGeneratedWorlds) {
  std::vector<std::filesystem::path> worlds;
  for (const auto& name : ShippedWorlds()) worlds.push_back(*ResolveWorld(name));
  for (uint64_t seed : {21u, 22u, 23u, 24u}) {
    const auto p = std::filesystem::temp_directory_path() / ("tenax_walk_" + std::to_string(seed) + ".xml");
    std::ofstream(p) << GenerateWorldXml(seed);
    worlds.push_back(p);
  }
  SimOptions o;
  o.camera.width = 32;
  o.camera.height = 24;
  for (const auto& world : worlds) {
    auto sim = Simulator::Create(world, o);
    ASSERT_TRUE(sim) << sim.error().message;
    RandomWalkDriver driver(7);
    const double distance = Wander(**sim, driver, 90.0);
    EXPECT_EQ((*sim)->collisions(), 0) << world;
    EXPECT_GT(distance, 10.0) << world << ": the walk must not get stuck";
  }
}

TEST(ScriptDriver, PlaysSegmentsThenStops) {
  const auto p = std::filesystem::temp_directory_path() / "tenax_drive.yaml";
  std::ofstream(p) << "segments:\n  - {v: 0.2, w: 0.0, seconds: 1}\n  - {v: 0.0, w: 0.5, seconds: 1}\n";
  auto segments = ScriptDriver::Load(p);
  ASSERT_TRUE(segments) << segments.error().message;
  ASSERT_EQ(segments->size(), 2u);
  std::ofstream(p) << "segments:\n  - {v: 0.2, omega: 0.0, seconds: 1}\n";
  auto bad = ScriptDriver::Load(p);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("omega"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace tenax
