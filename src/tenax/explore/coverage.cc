#include "tenax/explore/coverage.h"

#include <cmath>
#include <deque>

#include "tenax/sim/free_space.h"

namespace tenax {

CoverageGrid::CoverageGrid(const WorldInfo& world, double cell_m, double robot_radius, const Eigen::Vector2d& start)
    : x0_(world.floor_min_x), y0_(world.floor_min_y), cell_(cell_m) {
  nx_ = std::max(1, static_cast<int>(std::ceil((world.floor_max_x - world.floor_min_x) / cell_m)));
  ny_ = std::max(1, static_cast<int>(std::ceil((world.floor_max_y - world.floor_min_y) / cell_m)));
  std::vector<uint8_t> free(static_cast<size_t>(nx_) * ny_, 0);
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      free[j * nx_ + i] = IsFree(world, x0_ + (i + 0.5) * cell_, y0_ + (j + 0.5) * cell_, robot_radius) ? 1 : 0;
    }
  }
  reachable_.assign(free.size(), 0);
  seen_.assign(free.size(), 0);
  visited_.assign(free.size(), 0);
  int s;
  if (!Index(start.x(), start.y(), &s)) return;
  // The start cell may sit just inside the clearance of a wall: search its neighbourhood.
  if (!free[s]) {
    const int si = s % nx_, sj = s / nx_;
    for (int r = 1; r <= 3 && !free[s]; ++r) {
      for (int dj = -r; dj <= r; ++dj) {
        for (int di = -r; di <= r; ++di) {
          const int i = si + di, j = sj + dj;
          if (i >= 0 && j >= 0 && i < nx_ && j < ny_ && free[j * nx_ + i]) s = j * nx_ + i;
        }
      }
    }
    if (!free[s]) return;
  }
  std::deque<int> queue = {s};
  reachable_[s] = 1;
  while (!queue.empty()) {
    const int c = queue.front();
    queue.pop_front();
    ++reachable_count_;
    const int i = c % nx_, j = c / nx_;
    const int next[4][2] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
    for (const auto& n : next) {
      if (n[0] < 0 || n[1] < 0 || n[0] >= nx_ || n[1] >= ny_) continue;
      const int k = n[1] * nx_ + n[0];
      if (free[k] && !reachable_[k]) {
        reachable_[k] = 1;
        queue.push_back(k);
      }
    }
  }
}

bool CoverageGrid::Index(double x, double y, int* k) const {
  const int i = static_cast<int>(std::floor((x - x0_) / cell_)), j = static_cast<int>(std::floor((y - y0_) / cell_));
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return false;
  *k = j * nx_ + i;
  return true;
}

void CoverageGrid::AddView(const cv::Mat& mask, const cv::Mat& depth, const PinholeCamera& camera, const SE3& T_W_C,
                           double range_m, int stride) {
  if (mask.empty() || depth.empty()) return;
  const double sx = static_cast<double>(camera.width) / mask.cols, sy = static_cast<double>(camera.height) / mask.rows;
  for (int v = stride / 2; v < mask.rows; v += stride) {
    const uint8_t* m = mask.ptr<uint8_t>(v);
    const float* d = depth.ptr<float>(v);
    for (int u = stride / 2; u < mask.cols; u += stride) {
      if (!m[u] || d[u] <= 0.0f) continue;
      const Eigen::Vector3d p_C = camera.Unproject({u * sx, v * sy}) * d[u];
      if (p_C.norm() > range_m) continue;
      const Eigen::Vector3d p_W = T_W_C * p_C;
      int k;
      if (Index(p_W.x(), p_W.y(), &k) && reachable_[k] && !seen_[k]) {
        seen_[k] = 1;
        ++seen_count_;
      }
    }
  }
}

void CoverageGrid::AddVisit(const Eigen::Vector2d& xy, double radius) {
  const int r = static_cast<int>(std::ceil(radius / cell_));
  int c;
  if (!Index(xy.x(), xy.y(), &c)) return;
  const int ci = c % nx_, cj = c / nx_;
  for (int j = cj - r; j <= cj + r; ++j) {
    for (int i = ci - r; i <= ci + r; ++i) {
      if (i < 0 || j < 0 || i >= nx_ || j >= ny_) continue;
      const double dx = x0_ + (i + 0.5) * cell_ - xy.x(), dy = y0_ + (j + 0.5) * cell_ - xy.y();
      const int k = j * nx_ + i;
      if (dx * dx + dy * dy <= radius * radius && reachable_[k] && !visited_[k]) {
        visited_[k] = 1;
        ++visited_count_;
      }
    }
  }
}

double CoverageGrid::seen_fraction() const { return reachable_count_ ? double(seen_count_) / reachable_count_ : 0.0; }
double CoverageGrid::visited_fraction() const {
  return reachable_count_ ? double(visited_count_) / reachable_count_ : 0.0;
}

std::vector<Eigen::Vector2d> CoverageGrid::Centres(int which) const {
  const std::vector<uint8_t>& layer = which == 0 ? reachable_ : which == 1 ? seen_ : visited_;
  std::vector<Eigen::Vector2d> out;
  for (int j = 0; j < ny_; ++j) {
    for (int i = 0; i < nx_; ++i) {
      if (layer[j * nx_ + i]) out.emplace_back(x0_ + (i + 0.5) * cell_, y0_ + (j + 0.5) * cell_);
    }
  }
  return out;
}

}  // namespace tenax
