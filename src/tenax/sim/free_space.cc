#include "tenax/sim/free_space.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace tenax {
namespace {

// Distance from a point to a footprint (0 inside).
double DistanceTo(const Footprint& f, double x, double y) {
  if (f.shape == Footprint::Shape::kCircle) return std::max(0.0, std::hypot(x - f.x, y - f.y) - f.radius);
  const double c = std::cos(f.yaw), s = std::sin(f.yaw);
  const double lx = c * (x - f.x) + s * (y - f.y), ly = -s * (x - f.x) + c * (y - f.y);
  const double dx = std::max(std::abs(lx) - f.half_x, 0.0), dy = std::max(std::abs(ly) - f.half_y, 0.0);
  return std::hypot(dx, dy);
}

}  // namespace

double DistanceToObstacles(const WorldInfo& world, double x, double y) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& o : world.obstacles) d = std::min(d, DistanceTo(o, x, y));
  return d;
}

bool OnFloor(const WorldInfo& world, double x, double y) {
  if (world.floors.empty()) {
    return x >= world.floor_min_x && x <= world.floor_max_x && y >= world.floor_min_y && y <= world.floor_max_y;
  }
  for (const auto& f : world.floors) {
    if (DistanceTo(f, x, y) == 0.0) return true;
  }
  return false;
}

bool IsFree(const WorldInfo& world, double x, double y, double radius) {
  if (!OnFloor(world, x, y)) return false;
  // The disc must stay on the floor: test its rim at 8 points.
  for (int k = 0; k < 8; ++k) {
    const double a = k * M_PI / 4;
    if (!OnFloor(world, x + radius * std::cos(a), y + radius * std::sin(a))) return false;
  }
  return DistanceToObstacles(world, x, y) > radius;
}

std::string WhyNotFree(const WorldInfo& world, double x, double y, double radius) {
  if (IsFree(world, x, y, radius)) return "";
  for (const auto& o : world.obstacles) {
    const double d = DistanceTo(o, x, y);
    if (d == 0.0) return "inside obstacle '" + o.name + "'";
    if (d < 0.005) return "on the edge of obstacle '" + o.name + "'";
    if (d <= radius) {
      char within[96];
      std::snprintf(within, sizeof within, "%.2f m from obstacle '", d);
      return within + o.name + "'";
    }
  }
  return "off the floor";
}

std::optional<Pose2> SampleFreePose(const WorldInfo& world, double radius, std::mt19937_64& rng, int attempts) {
  std::uniform_real_distribution<double> ux(world.floor_min_x, world.floor_max_x);
  std::uniform_real_distribution<double> uy(world.floor_min_y, world.floor_max_y);
  std::uniform_real_distribution<double> uyaw(-M_PI, M_PI);
  for (int i = 0; i < attempts; ++i) {
    const double x = ux(rng), y = uy(rng), yaw = uyaw(rng);
    if (IsFree(world, x, y, radius)) return Pose2{x, y, yaw};
  }
  return std::nullopt;
}

}  // namespace tenax
