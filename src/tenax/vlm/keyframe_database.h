#pragma once
// Place recognition: an inverted index from visual words to the keyframes that contain them, so
// that a query bag of words is scored (Vocabulary::Score, tf-idf L1) only against keyframes that
// share a word with it. Answers the top-K most similar keyframes.
//
//   KeyframeDatabase db;
//   db.Add(kf_id, bow);
//   auto hits = db.Query(query_bow, 5, [&](int id) { return id < kf_id - 10; });

#include <functional>
#include <unordered_map>
#include <vector>

#include "tenax/vlm/vocabulary.h"

namespace tenax {

struct PlaceMatch {
  int keyframe = -1;
  double score = 0.0;
};

class KeyframeDatabase {
 public:
  void Add(int keyframe, BowVector bow);
  void Remove(int keyframe);
  // The `top_k` keyframes that `accept` lets through, best score first (ties: older keyframe
  // first); keyframes sharing no word with the query are never returned.
  std::vector<PlaceMatch> Query(const BowVector& query, int top_k,
                                const std::function<bool(int)>& accept = nullptr) const;
  const BowVector* bow(int keyframe) const;
  int size() const { return static_cast<int>(bows_.size()); }

 private:
  std::unordered_map<int, std::vector<int>> inverted_;  // word -> keyframes containing it
  std::unordered_map<int, BowVector> bows_;
};

}  // namespace tenax
