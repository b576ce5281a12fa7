#include "tenax/control/obstacle_memory.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tenax {

void ObstacleMemory::Move(double v, double omega, double dt) {
  // The base moves by the exact arc of (v, omega) over dt; points move by its inverse.
  const double dth = omega * dt;
  double dx, dy;
  if (std::abs(dth) < 1e-9) {
    dx = v * dt;
    dy = 0.0;
  } else {
    const double r = v / omega;
    dx = r * std::sin(dth);
    dy = r * (1.0 - std::cos(dth));
  }
  const double c = std::cos(dth), s = std::sin(dth);
  for (auto& q : points_) {
    const Eigen::Vector2d d = q.p - Eigen::Vector2d(dx, dy);
    q.p = Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
    q.age += dt;
    q.travel += std::abs(v) * dt;
    q.turn += std::abs(dth);
  }
  points_.erase(std::remove_if(points_.begin(), points_.end(),
                               [&](const Point& q) {
                                 return q.age > o_.max_age_s || q.travel > o_.max_travel_m || q.turn > o_.max_turn_rad ||
                                        q.p.norm() > o_.max_range_m;
                               }),
                points_.end());
}

void ObstacleMemory::Add(const std::vector<Eigen::Vector2d>& points_B) {
  for (const auto& p : points_B) {
    if (p.norm() <= o_.max_range_m) points_.push_back({p});
  }
  if (points_.size() > o_.max_points) {
    // Keep the newest.
    points_.erase(points_.begin(), points_.begin() + static_cast<long>(points_.size() - o_.max_points));
  }
}

bool ObstacleMemory::ArcIsFree(double v, double omega, double horizon_s, double clearance) const {
  if (points_.empty()) return true;
  const double travel = std::abs(v) * horizon_s, turn = std::abs(omega) * horizon_s;
  const int steps = std::max(1, static_cast<int>(std::ceil(std::max(travel / 0.05, turn / 0.1))));
  const double c2 = clearance * clearance;
  for (int i = 1; i <= steps; ++i) {
    const double t = horizon_s * i / steps;
    const double th = omega * t;
    Eigen::Vector2d pos;
    if (std::abs(omega) < 1e-9) {
      pos = {v * t, 0.0};
    } else {
      pos = {v / omega * std::sin(th), v / omega * (1.0 - std::cos(th))};
    }
    for (const auto& q : points_) {
      if ((q.p - pos).squaredNorm() < c2) return false;
    }
  }
  return true;
}

double ObstacleMemory::NearestDistance() const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : points_) best = std::min(best, q.p.norm());
  return best;
}

}  // namespace tenax
