#pragma once
// The base's planar pose integrated from its own motion (commanded or wheel-odometry velocities),
// in the frame of where the integration began: dead reckoning, not a localization — it drifts,
// and the controller uses it only over a spell (a confinement window, one wall-following lap).
//
//   DeadReckoning odometry;
//   odometry.Move(v, omega, dt);
//   if ((odometry.position() - start).norm() < 1.0) ...

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace tenax {

// Where the base is, in its frame at the start, after following the arc of forward speed v (m/s)
// and yaw rate omega (rad/s) for t seconds (x forward, y left).
inline Eigen::Vector2d ArcDisplacement(double v, double omega, double t) {
  const double th = omega * t;
  if (std::abs(th) < 1e-9) return {v * t, 0.0};
  const double r = v / omega;
  return {r * std::sin(th), r * (1.0 - std::cos(th))};
}

// How many samples an arc check takes over horizon_s: one per 5 cm of travel and 0.1 rad of
// turn, at least one (the obstacle memory's and the unseen-floor checks').
inline int ArcSamples(double v, double omega, double horizon_s) {
  return std::max(
      1, static_cast<int>(std::ceil(std::max(std::abs(v) * horizon_s / 0.05, std::abs(omega) * horizon_s / 0.1))));
}

class DeadReckoning {
 public:
  // Adds the motion (v m/s forward, omega rad/s left) held for dt.
  void Move(double v, double omega, double dt) {
    // Midpoint heading over the step: exact for a constant-curvature arc's chord direction.
    const double mid = heading_ + 0.5 * omega * dt;
    position_ += v * dt * Eigen::Vector2d(std::cos(mid), std::sin(mid));
    heading_ += omega * dt;
    cos_ = std::cos(heading_), sin_ = std::sin(heading_);
    travelled_ += std::abs(v * dt);
    turned_ += std::abs(omega * dt);
  }
  const Eigen::Vector2d& position() const { return position_; }
  double heading() const { return heading_; }  // rad, unwrapped
  double travelled() const { return travelled_; }  // metres driven, either way
  double turned() const { return turned_; }        // radians turned, either way
  // A point given in the base frame (x forward, y left), in the integration's frame.
  // (Called for thousands of floor points a frame: the heading's cosine and sine are kept.)
  Eigen::Vector2d ToStart(const Eigen::Vector2d& p_B) const {
    return position_ + Eigen::Vector2d(cos_ * p_B.x() - sin_ * p_B.y(), sin_ * p_B.x() + cos_ * p_B.y());
  }

 private:
  Eigen::Vector2d position_ = Eigen::Vector2d::Zero();
  double heading_ = 0.0;
  double cos_ = 1.0, sin_ = 0.0;  // of heading_
  double travelled_ = 0.0, turned_ = 0.0;
};

}  // namespace tenax
