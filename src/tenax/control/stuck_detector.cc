#include "tenax/control/stuck_detector.h"

#include <cmath>

namespace tenax {

bool StuckDetector::Update(double v, double omega, double dt) {
  if (window_s_ <= 0.0 || dt <= 0.0) return false;
  const Step s{std::abs(v) * dt, omega * dt, dt};
  steps_.push_back(s);
  time_ += s.dt;
  travel_ += s.travel;
  turn_ += s.turn;
  // Drop the oldest steps beyond the window.
  while (!steps_.empty() && time_ - steps_.front().dt >= window_s_) {
    time_ -= steps_.front().dt;
    travel_ -= steps_.front().travel;
    turn_ -= steps_.front().turn;
    steps_.pop_front();
  }
  if (time_ + 1e-9 < window_s_) return false;
  const bool stuck = travel_ < max_travel_m_ && std::abs(turn_) < max_net_turn_rad_;
  if (stuck) Reset();
  return stuck;
}

void StuckDetector::Reset() {
  steps_.clear();
  time_ = travel_ = turn_ = 0.0;
}

}  // namespace tenax
