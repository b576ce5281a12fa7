#include "tenax/sim/textures.h"

#include <array>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

namespace tenax {
namespace {

constexpr std::array<const char*, 5> kKindNames = {"noise", "tiles", "wood", "poster", "carpet"};

// Multi-scale value noise in [0, 1]: octaves of bicubically upsampled random grids, tileable
// because each grid wraps around before resizing.
cv::Mat FractalNoise(std::mt19937& rng, int width, int height, int base_cells, int octaves, double persistence) {
  cv::Mat sum(height, width, CV_32F, cv::Scalar(0));
  double amplitude = 1.0, total = 0.0;
  int cells = base_cells;
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int o = 0; o < octaves; ++o) {
    const int cw = std::max(2, cells), ch = std::max(2, cells * height / std::max(width, 1));
    cv::Mat grid(ch + 1, cw + 1, CV_32F);
    for (int y = 0; y <= ch; ++y) {
      for (int x = 0; x <= cw; ++x) grid.at<float>(y, x) = u(rng);
    }
    for (int y = 0; y <= ch; ++y) grid.at<float>(y, cw) = grid.at<float>(y, 0);
    for (int x = 0; x <= cw; ++x) grid.at<float>(ch, x) = grid.at<float>(0, x);
    cv::Mat up;
    const double sx = static_cast<double>(cw) / width, sy = static_cast<double>(ch) / height;
    cv::Mat map_x(height, width, CV_32F), map_y(height, width, CV_32F);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        map_x.at<float>(y, x) = static_cast<float>(x * sx);
        map_y.at<float>(y, x) = static_cast<float>(y * sy);
      }
    }
    cv::remap(grid, up, map_x, map_y, cv::INTER_CUBIC, cv::BORDER_REFLECT);
    sum += amplitude * up;
    total += amplitude;
    amplitude *= persistence;
    cells *= 2;
  }
  sum /= total;
  cv::Mat clipped;
  cv::max(cv::min(sum, 1.0), 0.0, clipped);
  return clipped;
}

cv::Vec3f RandomColour(std::mt19937& rng, float lo, float hi) {
  std::uniform_real_distribution<float> u(lo, hi);
  return {u(rng), u(rng), u(rng)};
}

// Blends two colours by a [0, 1] field into an 8-bit RGB image.
cv::Mat Colourise(const cv::Mat& field, const cv::Vec3f& a, const cv::Vec3f& b) {
  cv::Mat out(field.size(), CV_8UC3);
  for (int y = 0; y < field.rows; ++y) {
    for (int x = 0; x < field.cols; ++x) {
      const float s = field.at<float>(y, x);
      const cv::Vec3f c = a * (1.f - s) + b * s;
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(c[0] * 255), cv::saturate_cast<uint8_t>(c[1] * 255),
                                          cv::saturate_cast<uint8_t>(c[2] * 255));
    }
  }
  return out;
}

cv::Mat Noise(std::mt19937& rng, int w, int h) {
  const cv::Mat field = FractalNoise(rng, w, h, 4, 6, 0.6);
  return Colourise(field, RandomColour(rng, 0.1f, 0.5f), RandomColour(rng, 0.5f, 0.95f));
}

cv::Mat Carpet(std::mt19937& rng, int w, int h) {
  cv::Mat field = FractalNoise(rng, w, h, 8, 7, 0.75);
  cv::Mat speckle(h, w, CV_32F);
  cv::RNG speckle_rng(rng());  // seeded: cv::randu's global generator would break determinism
  speckle_rng.fill(speckle, cv::RNG::UNIFORM, 0.0, 1.0);
  field = 0.6 * field + 0.4 * speckle;
  return Colourise(field, RandomColour(rng, 0.05f, 0.4f), RandomColour(rng, 0.4f, 0.8f));
}

cv::Mat Tiles(std::mt19937& rng, int w, int h) {
  std::uniform_int_distribution<int> ntiles(4, 8);
  const int n = ntiles(rng);
  const cv::Vec3f base = RandomColour(rng, 0.35f, 0.9f);
  const cv::Vec3f grout = RandomColour(rng, 0.05f, 0.3f);
  cv::Mat detail = FractalNoise(rng, w, h, 16, 5, 0.6);
  cv::Mat out(h, w, CV_8UC3);
  std::vector<float> jitter(n * n);
  std::uniform_real_distribution<float> j(-0.18f, 0.18f);
  for (auto& v : jitter) v = j(rng);
  const float tw = static_cast<float>(w) / n, th = static_cast<float>(h) / n;
  const float g = std::max(1.5f, tw * 0.06f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int tx = std::min(n - 1, static_cast<int>(x / tw)), ty = std::min(n - 1, static_cast<int>(y / th));
      const float fx = x - tx * tw, fy = y - ty * th;
      const bool in_grout = fx < g || fy < g;
      const float d = detail.at<float>(y, x) - 0.5f;
      cv::Vec3f c = in_grout ? grout : base * (1.f + jitter[ty * n + tx]);
      c += cv::Vec3f(d, d, d) * 0.35f;
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(c[0] * 255), cv::saturate_cast<uint8_t>(c[1] * 255),
                                          cv::saturate_cast<uint8_t>(c[2] * 255));
    }
  }
  return out;
}

cv::Mat Wood(std::mt19937& rng, int w, int h) {
  const cv::Mat warp = FractalNoise(rng, w, h, 3, 4, 0.5);
  const cv::Mat grain = FractalNoise(rng, w, h, 32, 3, 0.5);
  std::uniform_real_distribution<float> rings(10.f, 22.f);
  const float k = rings(rng);
  cv::Mat field(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float s = static_cast<float>(x) / w * k + 3.f * warp.at<float>(y, x);
      const float ring = 0.5f + 0.5f * std::sin(2.f * static_cast<float>(M_PI) * s);
      field.at<float>(y, x) = 0.7f * ring * ring + 0.3f * grain.at<float>(y, x);
    }
  }
  const cv::Vec3f dark(0.30f, 0.17f, 0.07f), light(0.78f, 0.55f, 0.33f);
  const cv::Vec3f tint = RandomColour(rng, 0.85f, 1.15f);
  return Colourise(field, dark.mul(tint), light.mul(tint));
}

cv::Mat Poster(std::mt19937& rng, int w, int h) {
  cv::Mat rgb = Noise(rng, w, h);
  rgb = 0.5 * rgb + cv::Scalar::all(60);
  std::uniform_int_distribution<int> count(25, 45), px(0, w - 1), py(0, h - 1), kind(0, 2);
  std::uniform_int_distribution<int> size(std::max(4, w / 40), std::max(8, w / 6));
  const int n = count(rng);
  for (int i = 0; i < n; ++i) {
    const cv::Vec3f c = RandomColour(rng, 0.f, 1.f) * 255.f;
    const cv::Scalar colour(c[0], c[1], c[2]);
    const cv::Point p(px(rng), py(rng));
    const int s = size(rng);
    switch (kind(rng)) {
      case 0: cv::rectangle(rgb, p, p + cv::Point(s, s * 2 / 3), colour, cv::FILLED, cv::LINE_AA); break;
      case 1: cv::circle(rgb, p, s / 2, colour, cv::FILLED, cv::LINE_AA); break;
      default: cv::line(rgb, p, cv::Point(px(rng), py(rng)), colour, std::max(2, s / 8), cv::LINE_AA); break;
    }
  }
  return rgb;
}

}  // namespace

std::optional<TextureRecipe> ParseTextureName(const std::string& name) {
  if (name.rfind("gen_", 0) != 0) return std::nullopt;
  const auto underscore = name.rfind('_');
  if (underscore <= 4) return std::nullopt;
  const std::string kind = name.substr(4, underscore - 4);
  const std::string seed = name.substr(underscore + 1);
  if (seed.empty() || seed.find_first_not_of("0123456789") != std::string::npos || seed.size() > 9) return std::nullopt;
  for (size_t i = 0; i < kKindNames.size(); ++i) {
    if (kind == kKindNames[i]) return TextureRecipe{static_cast<TextureKind>(i), static_cast<uint32_t>(std::stoul(seed))};
  }
  return std::nullopt;
}

std::string TextureName(TextureKind kind, uint32_t seed) {
  return std::string("gen_") + kKindNames[static_cast<size_t>(kind)] + "_" + std::to_string(seed);
}

cv::Mat GenerateTexture(const TextureRecipe& recipe, int width, int height) {
  std::mt19937 rng(recipe.seed * 2654435761u + static_cast<uint32_t>(recipe.kind));
  switch (recipe.kind) {
    case TextureKind::kNoise: return Noise(rng, width, height);
    case TextureKind::kTiles: return Tiles(rng, width, height);
    case TextureKind::kWood: return Wood(rng, width, height);
    case TextureKind::kPoster: return Poster(rng, width, height);
    case TextureKind::kCarpet: return Carpet(rng, width, height);
  }
  return Noise(rng, width, height);
}

}  // namespace tenax
