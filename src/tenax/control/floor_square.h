#pragma once
// The key of the square of side `side` (metres) holding floor point p: one integer for both
// indices, for hashing the squares (the obstacle memory's merging, the free-floor memory).

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace tenax {

inline std::int64_t FloorSquareKey(const Eigen::Vector2d& p, double side) {
  return (static_cast<std::int64_t>(std::floor(p.x() / side)) << 32) ^
         static_cast<std::uint32_t>(static_cast<std::int32_t>(std::floor(p.y() / side)));
}

}  // namespace tenax
