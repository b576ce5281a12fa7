#pragma once
// Procedural textures, so that every surface of a world has trackable detail at every distance
// (features for the VLM) without shipping image files. A world asks for one by naming a 2-D
// texture "gen_<kind>_<seed>" (for example "gen_wood_7"); the simulator fills its pixels after
// loading. Kinds: noise (multi-scale value noise), tiles (jittered tiles with grout), wood (rings
// and grain), poster (random shapes on a coloured sheet), carpet (fine speckle over noise).

#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace tenax {

enum class TextureKind { kNoise, kTiles, kWood, kPoster, kCarpet };

struct TextureRecipe {
  TextureKind kind = TextureKind::kNoise;
  uint32_t seed = 0;
};

// Parses "gen_<kind>_<seed>"; empty when `name` is not a generated texture's name.
std::optional<TextureRecipe> ParseTextureName(const std::string& name);
// The name that ParseTextureName reads back.
std::string TextureName(TextureKind kind, uint32_t seed);

// An RGB (not BGR) 8-bit image of the given size, a pure function of the recipe and size.
cv::Mat GenerateTexture(const TextureRecipe& recipe, int width, int height);

}  // namespace tenax
