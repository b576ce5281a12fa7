#include "tenax/control/confinement_detector.h"

namespace tenax {

bool ConfinementDetector::Update(double v, double omega, double dt) {
  if (window_s_ <= 0.0 || dt <= 0.0) return false;
  odometry_.Move(v, omega, dt);
  samples_.push_back({odometry_.position(), dt});
  sum_ += odometry_.position();
  time_ += dt;
  while (samples_.size() > 1 && time_ - samples_.front().dt >= window_s_) {
    time_ -= samples_.front().dt;
    sum_ -= samples_.front().p;
    samples_.pop_front();
  }
  if (time_ + 1e-9 < window_s_) return false;
  const Eigen::Vector2d mean = sum_ / static_cast<double>(samples_.size());
  for (const Sample& s : samples_) {
    if ((s.p - mean).norm() >= radius_m_) return false;
  }
  Reset();
  return true;
}

void ConfinementDetector::Reset() {
  samples_.clear();
  time_ = 0.0;
  sum_.setZero();
}

}  // namespace tenax
