#pragma once
// Ways to drive the simulated robot when no controller is in the loop (dataset recording):
// a collision-avoiding random walk that uses the simulator's own geometry (ray casts), and a
// script of (v, omega, seconds) segments from a YAML file.

#include <filesystem>
#include <random>
#include <vector>

#include "tenax/common/result.h"
#include "tenax/sim/simulator.h"

namespace tenax {

struct Command {
  double v = 0.0;      // m/s
  double omega = 0.0;  // rad/s
};

class Driver {
 public:
  virtual ~Driver() = default;
  // The command for the next frame period, given the simulator's current state.
  virtual Command Next(const Simulator& sim) = 0;
};

struct RandomWalkOptions {
  double cruise_speed = 0.25;     // m/s when the way ahead is clear
  double turn_rate = 0.8;         // rad/s when turning away from an obstacle
  double slow_distance = 1.0;     // m of clearance (beyond the body) below which it slows down
  double stop_distance = 0.45;    // m of clearance below which it turns on the spot
  double wander_rate = 0.35;      // rad/s, amplitude of the smooth random heading wander
};

// Wanders the free space: cruises with a slowly changing random curvature, slows near obstacles,
// turns on the spot towards the more open side when blocked (by a seeded random extra angle).
class RandomWalkDriver : public Driver {
 public:
  RandomWalkDriver(uint64_t seed, RandomWalkOptions options = {});
  Command Next(const Simulator& sim) override;

 private:
  RandomWalkOptions options_;
  std::mt19937_64 rng_;
  double wander_ = 0.0;
  int turn_direction_ = 0;     // 0: not turning; +1 left; -1 right
  double turn_until_clear_ = 0.0;
  double turned_ = 0.0;  // radians turned in the current turn
};

struct DriveSegment {
  double v = 0.0, omega = 0.0, seconds = 0.0;
};

// Plays segments in order, then stops (v = omega = 0).
class ScriptDriver : public Driver {
 public:
  explicit ScriptDriver(std::vector<DriveSegment> segments) : segments_(std::move(segments)) {}
  // Reads "segments: [{v: 0.2, w: 0.0, seconds: 3}, ...]"; errors name the file, line and key.
  static Result<std::vector<DriveSegment>> Load(const std::filesystem::path& file);
  Command Next(const Simulator& sim) override;

 private:
  std::vector<DriveSegment> segments_;
};

}  // namespace tenax
