#include "tenax/control/ground_segmenter.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "tenax/sim/free_space.h"
#include "tenax/sim/simulator.h"

namespace tenax {
namespace {

double Iou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b), uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 1.0;
}

// Frames of the default world from random free poses, with their true masks.
std::vector<SimFrame> RenderedFrames(int n, const std::string& lighting) {
  SimOptions o;
  o.camera.width = 160;
  o.camera.height = 120;
  o.camera.render_depth = false;
  o.lighting = lighting;
  auto sim = Simulator::Create(*ResolveWorld("default"), o);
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
  for (const char* lighting : {"day", "night"}) {
    // Ground IoU over all pixels of the frames (a frame showing little floor would swing a mean of
    // per-frame ratios).
    double inter = 0, uni = 0;
    const auto frames = RenderedFrames(10, lighting);
    for (const auto& f : frames) {
      auto m = (*s)->Segment({f.bgr, {}});
      ASSERT_TRUE(m) << m.error().message;
      inter += cv::countNonZero(*m & f.ground_mask);
      uni += cv::countNonZero(*m | f.ground_mask);
    }
    EXPECT_GE(inter / uni, 0.9) << lighting;
  }
}

}  // namespace
}  // namespace tenax
