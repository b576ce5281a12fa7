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
};

// Fills `options` from a YAML view (keys as the fields' names); range errors are recorded.
void ReadWorldGeneratorOptions(YamlFields& fields, WorldGeneratorOptions* options);

// An MJCF world following tenax's conventions (floor* geoms, a spawn site, gen_* textures). The
// same seed gives the same text.
std::string GenerateWorldXml(uint64_t seed, const WorldGeneratorOptions& options = {});

}  // namespace tenax
