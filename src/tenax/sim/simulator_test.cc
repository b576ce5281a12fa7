#include "tenax/sim/simulator.h"

#include <gtest/gtest.h>

#include <fstream>

#include <unistd.h>

#include "tenax/sim/drivers.h"

namespace tenax {
namespace {
namespace fs = std::filesystem;

SimOptions SmallOptions() {
  SimOptions o;
  o.camera.width = 160;
  o.camera.height = 120;
  return o;
}

// Each test process writes its own files: ctest runs these tests in parallel processes, and two
// of them writing one /tmp/tenax_wall.xml (walls at 1 m and 2 m) read each other's half-written file.
fs::path WriteWorld(const std::string& name, const std::string& body) {
  const fs::path p = fs::temp_directory_path() / ("tenax_" + name + "_" + std::to_string(getpid()) + ".xml");
  std::ofstream(p) << "<mujoco>\n<worldbody>\n" << body << "\n</worldbody>\n</mujoco>\n";
  return p;
}

// A floor of 10 x 10 m and one wall across x = wall_x.
fs::path WallWorld(double wall_x) {
  return WriteWorld("wall", "<light pos=\"0 0 3\" dir=\"0 0 -1\"/>\n<geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\"/>\n"
                            "<geom name=\"wall\" type=\"box\" pos=\"" + std::to_string(wall_x) +
                                " 0 0.5\" size=\"0.05 5 0.5\" rgba=\"0.8 0.3 0.3 1\"/>\n"
                                "<site name=\"spawn\" pos=\"0 0 0\" euler=\"0 0 0\"/>");
}

TEST(Simulator, SameSeedGivesIdenticalImages) {
  auto world = ResolveWorld("default");
  ASSERT_TRUE(world) << world.error().message;
  std::vector<cv::Mat> first;
  for (int run = 0; run < 2; ++run) {
    auto sim = Simulator::Create(*world, SmallOptions());
    ASSERT_TRUE(sim) << sim.error().message;
    RandomWalkDriver driver(42);
    for (int i = 0; i < 30; ++i) {
      const Command c = driver.Next(**sim);
      SimFrame f = (*sim)->StepFrame();
      (*sim)->SetCommand(c.v, c.omega);
      if (i % 10 != 9) continue;
      if (run == 0) {
        first.push_back(f.bgr.clone());
      } else {
        EXPECT_EQ(cv::norm(f.bgr, first[i / 10], cv::NORM_INF), 0.0) << "frame " << i;
      }
    }
  }
}

TEST(Simulator, TwoSimulatorsInOneThreadRenderIndependently) {
  auto world = ResolveWorld("default");
  ASSERT_TRUE(world);
  auto solo = Simulator::Create(*world, SmallOptions());
  ASSERT_TRUE(solo);
  const cv::Mat reference = (*solo)->Render().bgr.clone();
  solo->reset();
  auto a = Simulator::Create(*world, SmallOptions());
  auto b = Simulator::Create(WallWorld(2.0), SmallOptions());
  ASSERT_TRUE(a && b);
  (*b)->Render();
  EXPECT_EQ(cv::norm((*a)->Render().bgr, reference, cv::NORM_INF), 0.0);
  b->reset();  // frees b's GL objects in b's context, not a's
  EXPECT_EQ(cv::norm((*a)->Render().bgr, reference, cv::NORM_INF), 0.0);
}

TEST(Simulator, GroundMaskAndDepthAgreeWithGeometry) {
  const double wall_x = 2.0;
  auto sim = Simulator::Create(WallWorld(wall_x), SmallOptions());
  ASSERT_TRUE(sim) << sim.error().message;
  const SimFrame f = (*sim)->Render();
  const PinholeCamera& cam = (*sim)->camera();
  const SE3 T_W_C = f.T_W_C;
  EXPECT_NEAR(T_W_C.translation().z(), 0.35, 1e-3);
  int checked = 0, wrong = 0, depth_checked = 0;
  for (int v = 2; v < cam.height; v += 4) {
    for (int u = 2; u < cam.width; u += 4) {
      const Eigen::Vector3d ray_W = T_W_C.rotation() * cam.Unproject({u, v});
      const Eigen::Vector3d o = T_W_C.translation();
      // The ray meets the floor at s_floor and the wall's near face at s_wall.
      const double s_floor = ray_W.z() < 0 ? -o.z() / ray_W.z() : 1e9;
      const double s_wall = ray_W.x() > 0 ? (wall_x - 0.05 - o.x()) / ray_W.x() : 1e9;
      const bool ground = s_floor < s_wall && s_floor < 1e8;
      const double margin = std::abs(s_floor - s_wall) / std::max(s_floor, 1e-3);
      if (margin < 0.05) continue;  // the floor-wall edge itself
      ++checked;
      const bool masked = f.ground_mask.at<uint8_t>(v, u) == 255;
      wrong += masked != ground;
      const double s = std::min(s_floor, s_wall);
      if (s < 1e8) {
        // Depth is the distance along the optical axis: ray z component in C is 1.
        EXPECT_NEAR(f.depth_m.at<float>(v, u), s, 0.02 * s + 0.005) << u << "," << v;
        ++depth_checked;
      }
    }
  }
  EXPECT_GT(checked, 800);
  EXPECT_GT(depth_checked, 800);
  EXPECT_EQ(wrong, 0);
}

TEST(Simulator, DrivingIntoAWallIsACollision) {
  auto sim = Simulator::Create(WallWorld(1.0), SmallOptions());
  ASSERT_TRUE(sim) << sim.error().message;
  ScriptDriver driver({{0.3, 0.0, 6.0}});
  for (int i = 0; i < 90; ++i) {
    const Command c = driver.Next(**sim);
    (*sim)->SetCommand(c.v, c.omega);
    (*sim)->StepTo((i + 1) / 15.0);
  }
  ASSERT_EQ((*sim)->collisions(), 1);  // pushing on for seconds is one collision, not many
  EXPECT_EQ((*sim)->collision_log()[0].obstacle, "wall");
  EXPECT_GT((*sim)->collision_log()[0].t, 1.5);
  // The wall stopped the robot: its front is at the wall.
  EXPECT_LT((*sim)->T_W_B().translation().x(), 1.0 - 0.05 - 0.15);
}

TEST(Simulator, DrivesAtTheCommandedVelocity) {
  auto sim = Simulator::Create(WallWorld(4.5), SmallOptions());
  ASSERT_TRUE(sim);
  (*sim)->SetCommand(0.2, 0.5);
  (*sim)->StepTo(2.0);
  const Eigen::Vector2d v = (*sim)->BaseVelocity();
  EXPECT_NEAR(v.x(), 0.2, 0.02);
  EXPECT_NEAR(v.y(), 0.5, 0.05);
  EXPECT_EQ((*sim)->collisions(), 0);
  EXPECT_NEAR((*sim)->RayDistance(-0.5 * 2.0 /* facing about +1 rad */, 10.0), 10.0, 10.0);  // finite and sane
}

TEST(Simulator, BadWorldsAreClearErrors) {
  auto missing = Simulator::Create("/nonexistent/world.xml", SmallOptions());
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/world.xml"), std::string::npos);
  auto no_floor = Simulator::Create(WriteWorld("nofloor", "<geom name=\"ground\" type=\"plane\" size=\"5 5 0.1\"/>"),
                                    SmallOptions());
  ASSERT_FALSE(no_floor);
  EXPECT_NE(no_floor.error().message.find("floor"), std::string::npos) << no_floor.error().message;
  const fs::path bad_file = WriteWorld("badxml", "<geom name=\"floor\" type=\"plane\" size=\"five\"/>");
  auto bad = Simulator::Create(bad_file, SmallOptions());
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find(bad_file.filename().string()), std::string::npos) << bad.error().message;
  auto unknown = ResolveWorld("no_such_world");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("default"), std::string::npos) << unknown.error().message;
}

TEST(Simulator, EveryShippedWorldLoadsWithFloorAndObstacles) {
  const auto names = ShippedWorlds();
  ASSERT_GE(names.size(), 3u);
  for (const auto& name : names) {
    auto path = ResolveWorld(name);
    ASSERT_TRUE(path) << name;
    auto sim = Simulator::Create(*path, SmallOptions());
    ASSERT_TRUE(sim) << name << ": " << sim.error().message;
    EXPECT_GT((*sim)->world().obstacles.size(), 3u) << name;
    // The spawn pose is free: the robot sees ground ahead and touches nothing.
    (*sim)->StepTo(0.5);
    EXPECT_EQ((*sim)->collisions(), 0) << name;
    const SimFrame f = (*sim)->Render();
    EXPECT_GT(cv::countNonZero(f.ground_mask), f.ground_mask.total() / 5) << name;
  }
}

TEST(Simulator, NightIsDarkerThanDay) {
  auto world = ResolveWorld("default");
  ASSERT_TRUE(world);
  double mean[2];
  for (int i = 0; i < 2; ++i) {
    SimOptions o = SmallOptions();
    o.lighting = i == 0 ? "day" : "night";
    auto sim = Simulator::Create(*world, o);
    ASSERT_TRUE(sim);
    mean[i] = cv::mean((*sim)->Render().bgr)[1];
  }
  EXPECT_LT(mean[1], 0.6 * mean[0]);
  EXPECT_GT(mean[1], 2.0);  // dim, not black
}

}  // namespace
}  // namespace tenax
