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

TEST(WorldGenerator, BuiltinLooksChangeOnlyTheSurfacesAndTheWorldStillLoads) {
  WorldGeneratorOptions look;
  look.builtin_texture_share = 1.0;
  const std::string procedural = GenerateWorldXml(8), builtin = GenerateWorldXml(8, look);
  EXPECT_EQ(GenerateWorldXml(8, look), builtin);
  EXPECT_EQ(procedural.find("look_"), std::string::npos);
  EXPECT_EQ(procedural.find(" rgba="), std::string::npos);
  // Every surface's material is builtin or plain now; the geoms (the layout) are the same lines.
  EXPECT_EQ(builtin.find("<material name=\"floor_mat\" texture=\"gen_"), std::string::npos) << builtin;
  auto geoms = [](const std::string& xml) {
    std::string out;
    for (size_t at = xml.find("<geom"); at != std::string::npos; at = xml.find("<geom", at + 1))
      out += xml.substr(at, xml.find('\n', at) - at) + "\n";
    return out;
  };
  EXPECT_EQ(geoms(builtin), geoms(procedural));
  const auto path = std::filesystem::temp_directory_path() / "tenax_gen_builtin_8.xml";
  std::ofstream(path) << builtin;
  SimOptions o;
  o.camera.width = 80;
  o.camera.height = 60;
  o.camera.render_mask = true;
  auto sim = Simulator::Create(path, o);
  ASSERT_TRUE(sim) << sim.error().message;
  const SimFrame frame = (*sim)->Render();
  EXPECT_GT(cv::countNonZero(frame.ground_mask), 0);  // the floor is still the ground
}

}  // namespace
}  // namespace tenax
