#include "tenax/vlm/leftover_merges.h"

#include <chrono>
#include <map>
#include <set>
#include <utility>

namespace tenax {

LeftoverMergeStats MergeLeftoverSubmaps(const FrontEnd& fe, BackEnd& be, double t) {
  const auto t0 = std::chrono::steady_clock::now();
  LeftoverMergeStats s;
  const int merged_before = be.stats().submaps_merged;
  std::set<int> searched;
  while (true) {
    // The submaps as they are now (an earlier search may have merged some).
    const std::map<int, BackEndKeyframeState> keyframes = be.keyframes();
    std::map<int, std::vector<int>> by_submap;  // keyframe ids ascending (map order)
    for (const auto& [id, kf] : keyframes) by_submap[kf.submap].push_back(id);
    if (by_submap.size() < 2) break;
    int largest = by_submap.begin()->first;
    for (const auto& [submap, ids] : by_submap) {
      if (ids.size() > by_submap[largest].size()) largest = submap;
    }
    int next = -1;
    for (const auto& [submap, ids] : by_submap) {
      if (submap != largest && !searched.count(submap)) {
        next = submap;
        break;
      }
    }
    if (next < 0) break;
    searched.insert(next);
    ++s.submaps_searched;
    const auto in_other_submap = [&](int k) {
      auto it = keyframes.find(k);
      return it != keyframes.end() && it->second.submap != next;
    };
    std::vector<std::pair<int, std::vector<Constraint>>> loops;
    for (int id : by_submap[next]) {
      ++s.keyframes_searched;
      std::vector<Constraint> found = fe.SearchMergeLoops(id, in_other_submap);
      s.loops_found += static_cast<int>(found.size());
      if (!found.empty()) loops.emplace_back(id, std::move(found));
    }
    be.AddLateLoops(loops, t);
  }
  s.submaps_merged = be.stats().submaps_merged - merged_before;
  s.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace tenax
