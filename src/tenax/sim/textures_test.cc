#include "tenax/sim/textures.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace tenax {
namespace {

TEST(Textures, NamesRoundTripAndRejectOthers) {
  for (auto kind : {TextureKind::kNoise, TextureKind::kTiles, TextureKind::kWood, TextureKind::kPoster, TextureKind::kCarpet}) {
    const auto r = ParseTextureName(TextureName(kind, 17));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->kind, kind);
    EXPECT_EQ(r->seed, 17u);
  }
  EXPECT_FALSE(ParseTextureName("floor_tex"));
  EXPECT_FALSE(ParseTextureName("gen_marble_3"));
  EXPECT_FALSE(ParseTextureName("gen_wood_x"));
}

TEST(Textures, DeterministicAndDetailedAtEveryScale) {
  for (auto kind : {TextureKind::kNoise, TextureKind::kTiles, TextureKind::kWood, TextureKind::kPoster, TextureKind::kCarpet}) {
    const cv::Mat a = GenerateTexture({kind, 3}, 256, 256), b = GenerateTexture({kind, 3}, 256, 256);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
    cv::Mat grey;
    cv::cvtColor(a, grey, cv::COLOR_RGB2GRAY);
    // Fine detail: neighbouring pixels differ somewhere in every 32 x 32 block.
    for (int y = 0; y < 256; y += 32) {
      for (int x = 0; x < 256; x += 32) {
        cv::Scalar mean, sd;
        cv::meanStdDev(grey(cv::Rect(x, y, 32, 32)), mean, sd);
        EXPECT_GT(sd[0], 1.0) << TextureName(kind, 3) << " block " << x << "," << y;
      }
    }
  }
}

}  // namespace
}  // namespace tenax
