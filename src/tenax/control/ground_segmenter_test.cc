#include "tenax/control/ground_segmenter.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "tenax/sim/free_space.h"
#include "tenax/sim/simulator.h"
#include "tenax/sim/world_generator.h"

namespace tenax {
namespace {

double Iou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 1.0;
}

// Frames of a world (the default one unless given) from random free poses, with their true masks.
std::vector<SimFrame> RenderedFrames(int n, const std::string& lighting,
                                     const std::filesystem::path& world = *ResolveWorld("default")) {
  SimOptions o;
  o.camera.width = 160;
  o.camera.height = 120;
  o.camera.render_depth = false;
  o.lighting = lighting;
  auto sim = Simulator::Create(world, o);
  EXPECT_TRUE(sim);
  std::mt19937_64 rng(5);
  std::vector<SimFrame> frames;
  for (int i = 0; i < n; ++i) {
    const auto pose = SampleFreePose((*sim)->world(), 0.25, rng);
    (*sim)->Teleport(pose->x, pose->y, pose->yaw);
    frames.push_back((*sim)->Render());
  }
  return frames;
}

// Ground IoU over all pixels of the frames (a frame showing little floor would swing a mean of
// per-frame ratios).
double PooledIou(GroundSegmenter& s, const std::vector<SimFrame>& frames) {
  double inter = 0, uni = 0;
  for (const auto& f : frames) {
    auto m = s.Segment({f.bgr, {}});
    EXPECT_TRUE(m) << m.error().message;
    if (!m) return 0.0;
    inter += cv::countNonZero(*m & f.ground_mask);
    uni += cv::countNonZero(*m | f.ground_mask);
  }
  return inter / uni;
}

TEST(GroundSegmenter, OracleReturnsTheTrueMaskAndNeedsOne) {
  auto s = MakeGroundSegmenter("oracle", {});
  ASSERT_TRUE(s);
  cv::Mat bgr(10, 10, CV_8UC3, cv::Scalar(1, 2, 3)), mask(10, 10, CV_8UC1, cv::Scalar(255));
  auto m = (*s)->Segment({bgr, mask});
  ASSERT_TRUE(m);
  EXPECT_EQ(cv::countNonZero(*m), 100);
  EXPECT_FALSE((*s)->Segment({bgr, cv::Mat()}));
}

TEST(GroundSegmenter, UnknownKindsAndMissingModelsAreErrors) {
  auto bad = MakeGroundSegmenter("psychic", {});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("classical"), std::string::npos);
  auto missing = MakeGroundSegmenter("onnx:/nonexistent/model.onnx", {});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/model.onnx"), std::string::npos);
}

TEST(GroundSegmenter, ClassicalFindsMostOfTheFloorByDay) {
  auto s = MakeGroundSegmenter("classical", {});
  ASSERT_TRUE(s);
  double sum = 0;
  const auto frames = RenderedFrames(8, "day");
  for (const auto& f : frames) {
    auto m = (*s)->Segment({f.bgr, {}});
    ASSERT_TRUE(m);
    ASSERT_EQ(m->size(), f.bgr.size());
    sum += Iou(*m, f.ground_mask);
  }
  EXPECT_GT(sum / frames.size(), 0.6);
}

TEST(GroundSegmenter, ShippedCnnLoadsAndSegmentsRenderedFrames) {
  const auto model = std::filesystem::path(TENAX_SOURCE_DIR) / "models" / "ground_unet.onnx";
  if (!std::filesystem::exists(model)) GTEST_SKIP() << "no shipped model yet";
  auto s = MakeGroundSegmenter("cnn", {});
  ASSERT_TRUE(s) << s.error().message;
  for (const char* lighting : {"day", "night"})
    EXPECT_GE(PooledIou(**s, RenderedFrames(10, lighting)), 0.9) << lighting;
}

TEST(GroundSegmenter, TheVariedModelSegmentsBuiltinSurfacesAndTheProceduralWorlds) {
  const auto model = std::filesystem::path(TENAX_SOURCE_DIR) / "models" / "ground_unet_varied.onnx";
  if (!std::filesystem::exists(model)) GTEST_SKIP() << "no varied model";
  auto s = MakeGroundSegmenter("onnx:" + model.string(), {});
  ASSERT_TRUE(s) << s.error().message;
  // Generated world 502 with every surface builtin: the default model scored 0.46 there by day
  // over 100 frames, the varied one 0.88 (docs/BENCHMARKS.md).
  WorldGeneratorOptions look;
  look.builtin_texture_share = 1.0;
  const auto world = std::filesystem::temp_directory_path() / "tenax_segment_builtin_502.xml";
  std::ofstream(world) << GenerateWorldXml(502, look);
  const double builtin = PooledIou(**s, RenderedFrames(10, "day", world));
  const double procedural = PooledIou(**s, RenderedFrames(10, "day"));
  EXPECT_GE(builtin, 0.7);  // 0.81 on these frames; the default model 0.43
  EXPECT_GE(procedural, 0.9);
}

}  // namespace
}  // namespace tenax
