#include "tenax/control/obstacle_memory.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_set>

#include "tenax/control/floor_square.h"

namespace tenax {

void ObstacleMemory::Move(double v, double omega, double dt) {
  // The base moves by the exact arc of (v, omega) over dt; points move by its inverse.
  const double dth = omega * dt;
  const Eigen::Vector2d moved = ArcDisplacement(v, omega, dt);
  const double c = std::cos(dth), s = std::sin(dth);
  for (auto& q : points_) {
    const Eigen::Vector2d d = q.p - moved;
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
  // One point per merge_distance_m square of the base frame: a new point replaces what its
  // square held, and the first new point in a square stands for the others.
  const double cell = o_.merge_distance_m;
  auto key = [cell](const Eigen::Vector2d& p) { return FloorSquareKey(p, cell); };
  std::unordered_set<std::int64_t> fresh_squares;
  std::vector<Point> fresh;
  for (const auto& p : points_B) {
    if (p.norm() > o_.max_range_m) continue;
    if (cell > 0.0 && !fresh_squares.insert(key(p)).second) continue;
    fresh.push_back({p});
  }
  if (fresh.empty()) return;
  if (cell > 0.0) {
    points_.erase(std::remove_if(points_.begin(), points_.end(),
                                 [&](const Point& q) { return fresh_squares.count(key(q.p)) > 0; }),
                  points_.end());
  }
  points_.insert(points_.end(), fresh.begin(), fresh.end());
  if (points_.size() > o_.max_points) {
    // Keep the newest.
    points_.erase(points_.begin(), points_.begin() + static_cast<long>(points_.size() - o_.max_points));
  }
}

void ObstacleMemory::ForgetIf(const std::function<bool(const Eigen::Vector2d&)>& seen_free) {
  points_.erase(std::remove_if(points_.begin(), points_.end(), [&](const Point& q) { return seen_free(q.p); }),
                points_.end());
}

bool ObstacleMemory::ArcIsFree(double v, double omega, double horizon_s, double clearance) const {
  if (points_.empty()) return true;
  const int steps = ArcSamples(v, omega, horizon_s);
  const double c2 = clearance * clearance;
  for (int i = 1; i <= steps; ++i) {
    const Eigen::Vector2d pos = ArcDisplacement(v, omega, horizon_s * i / steps);
    for (const auto& q : points_) {
      if ((q.p - pos).squaredNorm() < c2) return false;
    }
  }
  return true;
}

std::vector<Eigen::Vector2d> ObstacleMemory::Points() const {
  std::vector<Eigen::Vector2d> out;
  out.reserve(points_.size());
  for (const auto& q : points_) out.push_back(q.p);
  return out;
}

double ObstacleMemory::NearestDistance() const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : points_) best = std::min(best, q.p.norm());
  return best;
}

}  // namespace tenax
