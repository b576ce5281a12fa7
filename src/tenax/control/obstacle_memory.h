#pragma once
// A short-lived egocentric memory of obstacle edges on the floor, so that an obstacle that has
// left the camera's view (the blind zone beside and just ahead of the body) still counts. Points
// are kept in the base frame B and moved by the robot's own motion (its commanded or wheel-odometry
// velocities over a few seconds); this is dead reckoning over seconds, not a localization.
//
//   ObstacleMemory memory;
//   memory.Move(v, omega, dt);               // the motion since the last frame
//   memory.Add(points_B);                    // obstacle feet seen in this frame
//   if (!memory.ArcIsFree(v, omega, 1.2, 0.28)) v = 0;   // turn on the spot instead

#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "tenax/control/dead_reckoning.h"

namespace tenax {

// Dead reckoning drifts with motion, not with time: a point is forgotten after the robot has
// driven max_travel_m or turned max_turn_rad since it was seen, and in any case after max_age_s
// (a robot turning on the spot for a while must still remember the obstacle beside it).
struct ObstacleMemoryOptions {
  // A lap round a jamb or a pillar at the wall follower's distance (0.6 m) is 3.8 m, the obstacle
  // out of view beside the body all the way. At 3 m the memory forgot a doorway's jamb while the
  // robot rounded it, and the follower turned into it (generated world 508 by night, session 37).
  // Dead reckoning on the commands was measured 1.6 cm off at the median after 2-3 m (session 10,
  // docs/CONTROL.md), so 6 m keeps a point within a few centimetres; what comes into view again is
  // checked against the camera (ForgetIf).
  double max_travel_m = 6.0;
  double max_turn_rad = 4.0 * M_PI;  // two full turns
  double max_age_s = 60.0;
  double max_range_m = 3.0;    // ... or when this far from the robot
  // One point per square of this side in the base frame: a new point replaces the stored one in
  // its square (the same obstacle seen again: age, travel and turn start afresh). Without it the
  // store fills with copies of whatever is in view. 0: no merging.
  double merge_distance_m = 0.02;
  // A bound on the store, far above what merging leaves (about one point per 2 cm of obstacle
  // edge within max_range_m); beyond it the oldest go. It once was 4000 without merging, and a
  // robot facing a wall filled it in 3 s: the memory then forgot a cylinder beside the body in
  // the middle of a look-around loop and drove into it.
  size_t max_points = 20000;
};

class ObstacleMemory {
 public:
  explicit ObstacleMemory(ObstacleMemoryOptions options = {}) : o_(options) {}

  // Moves the stored points by the robot's motion: forward speed v (m/s), yaw rate omega (rad/s)
  // held for dt seconds. Also ages them (time, travel, turn) and prunes them.
  void Move(double v, double omega, double dt);
  // Adds obstacle points (x forward, y left, metres, base frame) seen now; each replaces the
  // stored point in its merge_distance_m square.
  void Add(const std::vector<Eigen::Vector2d>& points_B);
  // Forgets the stored points for which seen_free(point) is true (points the camera now sees as
  // free floor: the obstacle moved, or dead reckoning put it where there is none).
  void ForgetIf(const std::function<bool(const Eigen::Vector2d&)>& seen_free);
  // True when no stored point comes within `clearance` of the base centre while it follows the arc
  // (v, omega) for `horizon_s` seconds (sampled every 5 cm of travel and 0.1 rad of turn).
  bool ArcIsFree(double v, double omega, double horizon_s, double clearance) const;
  // The nearest stored point's distance from the base centre (infinity when empty).
  double NearestDistance() const;

  // The stored points (base frame).
  std::vector<Eigen::Vector2d> Points() const;
  size_t size() const { return points_.size(); }
  void Clear() { points_.clear(); }

 private:
  struct Point {
    Eigen::Vector2d p;
    double age = 0.0, travel = 0.0, turn = 0.0;
  };
  ObstacleMemoryOptions o_;
  std::vector<Point> points_;
};

}  // namespace tenax
