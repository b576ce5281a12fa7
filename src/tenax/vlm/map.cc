#include "tenax/vlm/map.h"

#include <algorithm>

namespace tenax {

int Map::AddKeyframe(Keyframe keyframe) {
  keyframe.id = next_keyframe_++;
  const int id = keyframe.id;
  keyframes_.emplace(id, std::move(keyframe));
  return id;
}

int Map::AddPoint(MapPoint point) {
  const int id = next_point_++;
  points_.emplace(id, std::move(point));
  return id;
}

void Map::AddObservation(int point, int keyframe, const Eigen::Vector2d& x) {
  MapPoint* p = this->point(point);
  Keyframe* k = this->keyframe(keyframe);
  if (!p || !k) return;
  for (const auto& o : p->observations) {
    if (o.keyframe == keyframe) return;
  }
  p->observations.push_back({keyframe, x});
  k->points.push_back(point);
}

void Map::RemoveObservation(int point, int keyframe) {
  MapPoint* p = this->point(point);
  if (!p) return;
  auto& obs = p->observations;
  obs.erase(std::remove_if(obs.begin(), obs.end(), [&](const PointObservation& o) { return o.keyframe == keyframe; }),
            obs.end());
  if (Keyframe* k = this->keyframe(keyframe)) {
    k->points.erase(std::remove(k->points.begin(), k->points.end(), point), k->points.end());
    for (int& f : k->point_of_feature) {
      if (f == point) f = -1;
    }
  }
  if (obs.size() < 2) p->bad = true;
}

Keyframe* Map::keyframe(int id) {
  auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : &it->second;
}
const Keyframe* Map::keyframe(int id) const {
  auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : &it->second;
}
MapPoint* Map::point(int id) {
  auto it = points_.find(id);
  return it == points_.end() ? nullptr : &it->second;
}
const MapPoint* Map::point(int id) const {
  auto it = points_.find(id);
  return it == points_.end() ? nullptr : &it->second;
}

int Map::good_points() const {
  int n = 0;
  for (const auto& [id, p] : points_) n += !p.bad;
  return n;
}

std::vector<int> Map::Covisible(int id, int min_shared) const {
  const Keyframe* k = keyframe(id);
  if (!k) return {};
  std::map<int, int> shared;
  for (int pid : k->points) {
    const MapPoint* p = point(pid);
    if (!p || p->bad) continue;
    for (const auto& o : p->observations) {
      if (o.keyframe != id) ++shared[o.keyframe];
    }
  }
  std::vector<std::pair<int, int>> v;
  for (const auto& [kf, n] : shared) {
    if (n >= min_shared) v.push_back({n, kf});
  }
  std::sort(v.rbegin(), v.rend());
  std::vector<int> out;
  for (const auto& [n, kf] : v) out.push_back(kf);
  return out;
}

std::vector<int> Map::LatestKeyframes(int n) const {
  std::vector<int> ids;
  for (auto it = keyframes_.rbegin(); it != keyframes_.rend() && static_cast<int>(ids.size()) < n; ++it) {
    ids.push_back(it->first);
  }
  return ids;
}

void Map::Scale(double s) {
  for (auto& [id, p] : points_) {
    p.p_W *= s;
    p.reference_distance *= s;
  }
  for (auto& [id, k] : keyframes_) k.T_C_W = SE3(k.T_C_W.rotation(), k.T_C_W.translation() * s);
}

void Map::Clear() {
  keyframes_.clear();
  points_.clear();
}

}  // namespace tenax
