#include "tenax/vlm/epipolar_search.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#include "tenax/vlm/vocabulary.h"

namespace tenax {

std::vector<std::pair<int, int>> MatchAlongEpipolarLines(const EpipolarView& a, const EpipolarView& b, const SE3& T_B_A,
                                                         double focal_px, float scale_factor,
                                                         const EpipolarSearchOptions& o) {
  const Eigen::Vector3d t = T_B_A.translation();
  if (t.norm() < 1e-12) return {};
  // x_B^T E x_A = 0 with E = [t]x R.
  const Eigen::Matrix3d E = Hat(t) * T_B_A.R();
  // B's candidates, with their level's tolerances; those near the epipole (A's centre seen from
  // B) are dropped once here.
  struct Candidate {
    int index;
    double x, y, line_tolerance;
  };
  std::vector<Candidate> candidates;
  const std::vector<cv::KeyPoint>& kb = b.features->keypoints;
  const bool epipole_in_front = t.z() > 1e-9 * t.norm();
  const Eigen::Vector2d epipole = epipole_in_front ? Eigen::Vector2d(t.head<2>() / t.z()) : Eigen::Vector2d::Zero();
  for (size_t j = 0; j < kb.size(); ++j) {
    if (!(*b.free)[j]) continue;
    const double level_scale = std::pow(static_cast<double>(scale_factor), kb[j].octave);
    const Eigen::Vector2d& x = (*b.x)[j];
    if (epipole_in_front && focal_px * (x - epipole).norm() < o.min_epipole_distance_px * level_scale) continue;
    candidates.push_back({static_cast<int>(j), x.x(), x.y(), o.max_line_distance_px * level_scale / focal_px});
  }
  // For each keypoint of B, the best keypoint of A that chose it: (distance, A's index).
  std::map<int, std::pair<int, int>> best_of_b;
  const std::vector<cv::KeyPoint>& ka = a.features->keypoints;
  for (size_t i = 0; i < ka.size(); ++i) {
    if (!(*a.free)[i]) continue;
    const Eigen::Vector3d line = E * (*a.x)[i].homogeneous();
    const double norm = std::hypot(line.x(), line.y());
    if (norm < 1e-12) continue;
    const Eigen::Vector3d l = line / norm;  // distance to the line = |l . (x, y, 1)|, normalized units
    const uchar* da = a.features->descriptors.ptr<uchar>(static_cast<int>(i));
    NearestTwo nearest;
    for (const Candidate& c : candidates) {
      if (std::abs(l.x() * c.x + l.y() * c.y + l.z()) > c.line_tolerance) continue;
      if (std::abs(kb[c.index].octave - ka[i].octave) > o.max_octave_difference) continue;
      nearest.Offer(HammingDistance(da, b.features->descriptors.ptr<uchar>(c.index)), c.index);
    }
    if (!nearest.Passes(o.max_descriptor_distance, o.ratio)) continue;
    const int best = nearest.best, best_j = nearest.index;
    auto it = best_of_b.find(best_j);
    if (it == best_of_b.end() || best < it->second.first) best_of_b[best_j] = {best, static_cast<int>(i)};
  }
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [j, match] : best_of_b) pairs.push_back({match.second, j});
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace tenax
