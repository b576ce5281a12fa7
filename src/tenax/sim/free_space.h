#pragma once
// Free space of a world seen from above: which floor points a robot of a given radius can stand
// on, for sampling random start and query poses and for coverage grids.

#include <optional>
#include <random>
#include <string>

#include "tenax/sim/simulator.h"

namespace tenax {

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

// Distance from (x, y) to the nearest obstacle footprint (0 inside one); +inf without obstacles.
double DistanceToObstacles(const WorldInfo& world, double x, double y);
// True when (x, y) lies on a floor geom (or inside the floor bounds when the floor is infinite).
bool OnFloor(const WorldInfo& world, double x, double y);
// True when a disc of `radius` at (x, y) lies on the floor and clear of every obstacle.
bool IsFree(const WorldInfo& world, double x, double y, double radius);
// Why a disc of `radius` at (x, y) is not free ("inside obstacle 'box_2'", "0.05 m from obstacle
// 'box_2'", "off the floor"); empty when it is free (IsFree's test).
std::string WhyNotFree(const WorldInfo& world, double x, double y, double radius);
// A uniformly random free pose (yaw uniform too); empty after `attempts` failed draws.
std::optional<Pose2> SampleFreePose(const WorldInfo& world, double radius, std::mt19937_64& rng, int attempts = 2000);

}  // namespace tenax
