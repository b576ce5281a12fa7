#pragma once
// Which floor around the robot has been seen free: squares of the floor, in the frame of the
// robot's dead reckoning, that a camera frame showed as ground, until
// the robot has driven or turned so far since that dead reckoning may have moved them. The
// obstacle memory (obstacle_memory.h) holds the obstacle edges that were seen; this holds where
// there was nothing, so that floor never seen — beside the body, in an obstacle's shadow — is
// unknown rather than free. An obstacle's far side, hidden behind the obstacle on the approach and
// beside the body when it is reached, is no edge in the obstacle memory, and a robot turning
// round the obstacle's corner onto it hit it (generated 4 by day, docs/CONTROL.md).
//
//   FreeFloorMemory floor;
//   floor.MarkFreeDisc(odometry, 0.43);            // at the start, the blind zone
//   floor.MarkFree(odometry, ground_points_B);     // each frame, the ground in view
//   floor.MarkUnknown(odometry, obstacle_feet_B);  // ... and the obstacles' feet
//   if (!floor.IsFree(odometry, p_B)) ...          // a point the body would sweep

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "tenax/control/dead_reckoning.h"

namespace tenax {

struct FreeFloorMemoryOptions {
  double cell_m = 0.05;  // side of a floor square
  // A square is forgotten once the robot has driven max_travel_m or turned max_turn_rad since it
  // was last seen free: the obstacle memory's bounds (obstacle_memory.h), for the same drift.
  double max_travel_m = 6.0;
  double max_turn_rad = 4.0 * 3.14159265358979323846;
};

class FreeFloorMemory {
 public:
  explicit FreeFloorMemory(FreeFloorMemoryOptions options = {}) : o_(options) {}

  // Floor points (base frame) seen free now, with the dead-reckoned pose they were seen from.
  void MarkFree(const DeadReckoning& odometry, const std::vector<Eigen::Vector2d>& points_B);
  // The disc of `radius` round the base centre, as free.
  void MarkFreeDisc(const DeadReckoning& odometry, double radius);
  // Floor points (base frame) seen taken now (an obstacle's foot): their squares are unknown again.
  void MarkUnknown(const DeadReckoning& odometry, const std::vector<Eigen::Vector2d>& points_B);
  // Whether the square of floor point p_B (base frame) was seen free and is not yet forgotten.
  bool IsFree(const DeadReckoning& odometry, const Eigen::Vector2d& p_B) const;

  size_t size() const { return seen_.size(); }

 private:
  struct Seen {
    double travelled = 0.0, turned = 0.0;  // the odometry's totals when last seen free
  };
  std::int64_t Key(const Eigen::Vector2d& p_O) const;
  bool Fresh(const DeadReckoning& odometry, const Seen& s) const;
  FreeFloorMemoryOptions o_;
  std::unordered_map<std::int64_t, Seen> seen_;
  size_t prune_at_ = 1 << 14;  // size at which stale squares are swept out
};

}  // namespace tenax
