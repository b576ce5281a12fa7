#pragma once
// Random indoor worlds for tests and for training the ground segmenter: a rectangular room of
// random size with textured walls and floor, random box and cylinder obstacles kept apart from
// each other and from the spawn point, and sometimes a partition wall with a doorway.

#include <cstdint>
#include <string>

#include "tenax/common/yaml_fields.h"

namespace tenax {

struct WorldGeneratorOptions {
  double min_size_m = 5.0, max_size_m = 10.0;  // room side lengths
  int min_obstacles = 3, max_obstacles = 8;
  double partition_probability = 0.35;          // chance of a second room behind a doorway
  double door_width_m = 1.2;
  // The chance that a surface (the floor, each wall material, each obstacle material) is a MuJoCo
  // builtin texture of random colours (checker, gradient or flat, with or without marks) or a
  // plain colour instead of a procedural texture: appearances for training the ground segmenter
  // beyond the procedural kinds. Drawn from a generator of its own, so that 0 (the default) gives
  // the worlds of before byte for byte.
  double builtin_texture_share = 0.0;
};

// Fills `options` from a YAML view (keys as the fields' names); range errors are recorded.
void ReadWorldGeneratorOptions(YamlFields& fields, WorldGeneratorOptions* options);

// An MJCF world following tenax's conventions (floor* geoms, a spawn site, gen_* textures). The
// same seed gives the same text.
std::string GenerateWorldXml(uint64_t seed, const WorldGeneratorOptions& options = {});

}  // namespace tenax
