#include "tenax/control/free_floor_memory.h"

#include <cmath>

#include "tenax/control/floor_square.h"

namespace tenax {

std::int64_t FreeFloorMemory::Key(const Eigen::Vector2d& p_O) const { return FloorSquareKey(p_O, o_.cell_m); }

bool FreeFloorMemory::Fresh(const DeadReckoning& odometry, const Seen& s) const {
  return odometry.travelled() - s.travelled <= o_.max_travel_m && odometry.turned() - s.turned <= o_.max_turn_rad;
}

void FreeFloorMemory::MarkFree(const DeadReckoning& odometry, const std::vector<Eigen::Vector2d>& points_B) {
  const Seen now{odometry.travelled(), odometry.turned()};
  for (const auto& p : points_B) seen_[Key(odometry.ToStart(p))] = now;
  if (seen_.size() < prune_at_) return;
  // Sweep out what is stale; the bound doubles if the fresh squares alone fill it.
  for (auto it = seen_.begin(); it != seen_.end();) it = Fresh(odometry, it->second) ? std::next(it) : seen_.erase(it);
  if (seen_.size() * 2 > prune_at_) prune_at_ *= 2;
}

void FreeFloorMemory::MarkFreeDisc(const DeadReckoning& odometry, double radius) {
  // Points every half square, so that every square the disc covers gets one.
  std::vector<Eigen::Vector2d> disc;
  for (double x = -radius; x <= radius; x += 0.5 * o_.cell_m) {
    for (double y = -radius; y <= radius; y += 0.5 * o_.cell_m) {
      if (x * x + y * y <= radius * radius) disc.emplace_back(x, y);
    }
  }
  MarkFree(odometry, disc);
}

void FreeFloorMemory::MarkUnknown(const DeadReckoning& odometry, const std::vector<Eigen::Vector2d>& points_B) {
  for (const auto& p : points_B) seen_.erase(Key(odometry.ToStart(p)));
}

bool FreeFloorMemory::IsFree(const DeadReckoning& odometry, const Eigen::Vector2d& p_B) const {
  const auto it = seen_.find(Key(odometry.ToStart(p_B)));
  return it != seen_.end() && Fresh(odometry, it->second);
}

}  // namespace tenax
