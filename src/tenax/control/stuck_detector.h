#pragma once
// Detects a robot that is stuck without localization: over a sliding window of its own commanded
// motion, it went less than `max_travel_m` and its heading moved less than `max_net_turn_rad` net
// (dithering between turning left and right, or standing). Turning steadily on the spot is not
// stuck (the view changes); driving is not stuck.
//
//   StuckDetector stuck(8.0);
//   if (stuck.Update(v, omega, dt)) StartEscapeTurn();

#include <deque>

namespace tenax {

class StuckDetector {
 public:
  explicit StuckDetector(double window_s, double max_travel_m = 0.05, double max_net_turn_rad = 1.5707963267948966)
      : window_s_(window_s), max_travel_m_(max_travel_m), max_net_turn_rad_(max_net_turn_rad) {}

  // Adds the motion held for dt; true when the window is full and the robot is stuck (the window
  // then starts afresh, so one stuck spell is reported once per window).
  bool Update(double v, double omega, double dt);
  void Reset();

 private:
  struct Step {
    double travel, turn, dt;
  };
  double window_s_, max_travel_m_, max_net_turn_rad_;
  std::deque<Step> steps_;  // the window, oldest first
  double time_ = 0.0, travel_ = 0.0, turn_ = 0.0;
};

}  // namespace tenax
