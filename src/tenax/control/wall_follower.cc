#include "tenax/control/wall_follower.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tenax {

std::optional<WallFollowing> FollowWall(const std::vector<Eigen::Vector2d>& points_B, double side,
                                        const WallFollowerOptions& o) {
  const Eigen::Vector2d c(o.lookahead_m, 0.0);
  std::optional<Eigen::Vector2d> nearest;  // to c, from c
  double best = std::numeric_limits<double>::infinity();
  double clearance = std::numeric_limits<double>::infinity();  // from the base centre
  for (const Eigen::Vector2d& p : points_B) {
    if (side * p.y() < -o.side_tolerance_m) continue;
    const double r = (p - c).norm();
    if (r > o.range_m) continue;
    clearance = std::min(clearance, p.norm());
    if (r < best) best = r, nearest = p - c;
  }
  if (!nearest) return std::nullopt;
  const double theta = std::atan2(nearest->y(), nearest->x());
  const double tangent = std::remainder(theta - side * M_PI / 2.0, 2.0 * M_PI);
  const double error_m = clearance - o.distance_m;
  const double correction =
      std::clamp((error_m > 0 ? o.gain : o.away_gain) * error_m, -o.max_away_rad, o.max_toward_rad);
  return WallFollowing{tangent + side * correction, clearance};
}

}  // namespace tenax
