#include "tenax/vlm/keyframe_database.h"

#include <algorithm>

namespace tenax {

void KeyframeDatabase::Add(int keyframe, BowVector bow) {
  Remove(keyframe);
  for (const auto& [word, weight] : bow) inverted_[word].push_back(keyframe);
  bows_[keyframe] = std::move(bow);
}

void KeyframeDatabase::Remove(int keyframe) {
  auto it = bows_.find(keyframe);
  if (it == bows_.end()) return;
  for (const auto& [word, weight] : it->second) {
    auto& list = inverted_[word];
    list.erase(std::remove(list.begin(), list.end(), keyframe), list.end());
  }
  bows_.erase(it);
}

const BowVector* KeyframeDatabase::bow(int keyframe) const {
  auto it = bows_.find(keyframe);
  return it == bows_.end() ? nullptr : &it->second;
}

std::vector<PlaceMatch> KeyframeDatabase::Query(const BowVector& query, int top_k,
                                                const std::function<bool(int)>& accept) const {
  std::vector<int> candidates;
  for (const auto& [word, weight] : query) {
    auto it = inverted_.find(word);
    if (it != inverted_.end()) candidates.insert(candidates.end(), it->second.begin(), it->second.end());
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  std::vector<PlaceMatch> hits;
  for (int k : candidates) {
    if (accept && !accept(k)) continue;
    hits.push_back({k, Vocabulary::Score(query, bows_.at(k))});
  }
  std::sort(hits.begin(), hits.end(), [](const PlaceMatch& a, const PlaceMatch& b) {
    return a.score != b.score ? a.score > b.score : a.keyframe < b.keyframe;
  });
  if (static_cast<int>(hits.size()) > top_k) hits.resize(std::max(0, top_k));
  return hits;
}

}  // namespace tenax
