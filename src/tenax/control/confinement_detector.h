#pragma once
// Detects a robot that moves but does not get anywhere, without localization: its own commanded
// motion is dead-reckoned, and over a sliding window every position stayed within `radius_m` of
// the window's mean position. StuckDetector catches a robot that hardly moves; this catches one
// that drives, backs off and turns in a limit cycle in one spot (blocked by a wall ahead, a turn
// towards a goal beside it, a few centimetres forward, blocked again) while its commands look like
// exploration. A look-around loop (radius 0.35 m) or a straight drive is not confined.
//
//   ConfinementDetector confined(20.0, 0.25);
//   if (confined.Update(v, omega, dt)) StartEscapeTurn();

#include <deque>

#include <Eigen/Core>

#include "tenax/control/dead_reckoning.h"

namespace tenax {

class ConfinementDetector {
 public:
  // window_s <= 0 disables the detector.
  ConfinementDetector(double window_s, double radius_m) : window_s_(window_s), radius_m_(radius_m) {}

  // Adds the motion (v m/s forward, omega rad/s left) held for dt; true when the window is full
  // and the robot stayed within the radius (the window then starts afresh, so one confined spell
  // is reported once per window).
  bool Update(double v, double omega, double dt);
  void Reset();

 private:
  struct Sample {
    Eigen::Vector2d p;
    double dt;
  };
  double window_s_, radius_m_;
  DeadReckoning odometry_;      // in the start's frame
  std::deque<Sample> samples_;  // the window, oldest first
  double time_ = 0.0;
  Eigen::Vector2d sum_ = Eigen::Vector2d::Zero();
};

}  // namespace tenax
