#pragma once
// Wall following from obstacle points on the floor, without localization: the steering that keeps
// the nearest obstacle on one side of the robot at a set distance, as a range-sensor robot follows
// a wall. Beyond the paper: a robot that only drives towards the farthest ground it sees turns back
// a metre from every wall, and a doorway in the middle of a long wall is the farthest ground only
// when faced from in front (docs/CONTROL.md). Following a wall passes every opening in it, and at
// a doorway's jamb (an outside corner) the nearest point swings behind the robot, so the robot
// turns round the jamb into the opening: the boundary of the free space is walked, rooms included.
//
//   std::optional<WallFollowing> w = FollowWall(memory.Points(), -1.0, WallFollowerOptions{});
//   if (w) omega = gain * w->error;   // the wall on the right (side -1)
//
// The law, for the point p on the side nearest to a point lookahead_m ahead of the base centre
// (bearing theta from there) and the side's nearest point to the base centre (range r): the
// heading error is the angle from the robot's heading to the wall's tangent at p
// (theta - side * pi/2), plus a turn towards the wall when farther than distance_m (away when
// nearer), gain (away_gain when nearer) * (r - distance_m) clamped to [-max_away_rad,
// max_toward_rad]. Pure: no state.

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace tenax {

struct WallFollowerOptions {
  double distance_m = 0.6;  // base centre to the wall (the body's radius is 0.18 m)
  // Points farther than this are not a wall to follow (the robot first drives towards the goal).
  double range_m = 1.5;
  double gain = 1.5;  // rad of heading per metre of distance error, farther than distance_m
  // ... and nearer: rounding a doorway's jamb, the look-ahead point's tangent turns the robot
  // round it early, and at 1.5 the body touched the jamb (a collision in 1 of 4 seeds).
  double away_gain = 4.0;
  // The distance term's bounds. Towards the wall: steering at a steeper angle would put the wall
  // in the corridor the body sweeps, and the robot would stop as blocked (ActiveController's
  // min_free_ahead_m) instead of closing in. Away from it: too near, the robot must turn away
  // more firmly.
  double max_toward_rad = 0.25;
  double max_away_rad = 1.0;
  // Points this far on the other side of the robot's axis still count: a wall straight ahead is
  // seen with both signs of y.
  double side_tolerance_m = 0.1;
  // The wall's tangent is taken at the point nearest to this point ahead of the base centre, not
  // to the centre itself. At an inside corner the wall ahead then becomes the nearest (and the
  // robot turns along it) at distance_m + lookahead_m, before the free corridor ahead is too
  // short to drive (ActiveController's min_free_ahead_m, 0.9 m): from the centre, the wall ahead
  // would not be nearer than the followed wall until the robot had stopped, blocked, and turned
  // away, after which the wall just left (behind it on that side) turned it back into the
  // corner. The distance kept is the base centre's (the body's clearance): measured from the
  // look-ahead point, the body cut round a doorway's jamb at 0.25 m and stuck there.
  double lookahead_m = 0.4;
};

struct WallFollowing {
  double error = 0.0;        // heading error, rad, positive: turn left
  double clearance_m = 0.0;  // the side's nearest point from the base centre
};

// The steering that follows a wall on `side` (+1 left, -1 right) among `points_B` (x forward, y
// left, metres, base frame); none when no point on that side lies within range_m.
std::optional<WallFollowing> FollowWall(const std::vector<Eigen::Vector2d>& points_B, double side,
                                        const WallFollowerOptions& options);

}  // namespace tenax
