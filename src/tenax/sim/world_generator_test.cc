#include "tenax/sim/world_generator.h"

#include <gtest/gtest.h>

#include <fstream>

#include "tenax/sim/simulator.h"

namespace tenax {
namespace {

TEST(WorldGenerator, SameSeedSameWorldAndItLoads) {
  EXPECT_EQ(GenerateWorldXml(5), GenerateWorldXml(5));
  EXPECT_NE(GenerateWorldXml(5), GenerateWorldXml(6));
  for (uint64_t seed : {1u, 2u, 3u, 4u}) {
    const auto path = std::filesystem::temp_directory_path() / ("tenax_gen_" + std::to_string(seed) + ".xml");
    std::ofstream(path) << GenerateWorldXml(seed);
    SimOptions o;
    o.camera.width = 80;
    o.camera.height = 60;
    auto sim = Simulator::Create(path, o);
    ASSERT_TRUE(sim) << sim.error().message;
    EXPECT_GE((*sim)->world().obstacles.size(), 4u + 3u);  // 4 walls and at least 3 obstacles
    (*sim)->StepTo(0.3);
    EXPECT_EQ((*sim)->collisions(), 0) << "seed " << seed << ": the spawn pose must be free";
  }
}

}  // namespace
}  // namespace tenax
