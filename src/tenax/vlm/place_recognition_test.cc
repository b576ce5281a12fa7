// Place recognition on rendered frames: the shipped vocabulary and the keyframe database find the
// view a new image was taken near, in a shipped world and in a generated one it was not trained on.

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tenax/common/shipped_file.h"
#include "tenax/sim/simulator.h"
#include "tenax/sim/world_generator.h"
#include "tenax/vlm/features.h"
#include "tenax/vlm/keyframe_database.h"
#include "tenax/vlm/vocabulary.h"

namespace tenax {
namespace {

BowVector RenderBow(Simulator& sim, const Vocabulary& v, double x, double y, double yaw) {
  sim.Teleport(x, y, yaw);
  const SimFrame f = sim.Render();
  cv::Mat gray;
  cv::cvtColor(f.bgr, gray, cv::COLOR_BGR2GRAY);
  return v.Transform(DetectGridOrb(gray, FeatureOptions{}).descriptors);
}

// Eight views on the spot at the spawn point (45 degrees apart) are the database; queries 10 cm
// and 8 degrees away from each must find their own view first.
int CorrectRetrievals(const std::filesystem::path& world) {
  auto v = Vocabulary::Load(FindShippedFile("models/orb_vocabulary.tnxv"));
  EXPECT_TRUE(v) << v.error().message;
  if (!v) return -1;
  SimOptions o;
  auto sim = Simulator::Create(world, o);
  EXPECT_TRUE(sim) << sim.error().message;
  if (!sim) return -1;
  const WorldInfo& w = (*sim)->world();
  KeyframeDatabase db;
  for (int k = 0; k < 8; ++k) db.Add(k, RenderBow(**sim, *v, w.spawn_x, w.spawn_y, w.spawn_yaw + k * M_PI / 4));
  int correct = 0;
  for (int k = 0; k < 8; ++k) {
    const double yaw = w.spawn_yaw + k * M_PI / 4 + 8.0 * M_PI / 180.0;
    const BowVector q = RenderBow(**sim, *v, w.spawn_x + 0.1 * std::cos(yaw), w.spawn_y + 0.1 * std::sin(yaw), yaw);
    const auto hits = db.Query(q, 1);
    correct += !hits.empty() && hits[0].keyframe == k;
  }
  return correct;
}

TEST(PlaceRecognition, FindsTheNearestViewAmongRenderedFramesOfAShippedWorld) {
  EXPECT_GE(CorrectRetrievals(*ResolveWorld("default")), 7);
}

TEST(PlaceRecognition, FindsTheNearestViewInAGeneratedWorldItWasNotTrainedOn) {
  const auto file = std::filesystem::temp_directory_path() / "tenax_place_recognition_test_world.xml";
  std::ofstream(file) << GenerateWorldXml(601);
  EXPECT_GE(CorrectRetrievals(file), 7);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace tenax
