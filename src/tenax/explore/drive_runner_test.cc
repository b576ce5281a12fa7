#include "tenax/explore/drive_runner.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace tenax
