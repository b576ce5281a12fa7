#include "tenax/termination/density_evaluation.h"

#include "tenax/common/result.h"

namespace tenax {

bool DensityOptions::Check(std::string* why) const {
  if (edges_per_window < 1) return *why = "density.edges_per_window must be >= 1", false;
  if (dense_keyframes < 1) return *why = "density.dense_keyframes must be >= 1", false;
  if (dense_windows < 0) return *why = "density.dense_windows must be >= 0", false;
  return true;
}

DensityEvaluation::DensityEvaluation(DensityOptions options) : o_(options) {
  std::string why;
  TENAX_CHECK(o_.Check(&why), why.c_str());
}

void DensityEvaluation::AddKeyframe(double t, int new_edges) {
  TENAX_CHECK(new_edges >= 0, "a keyframe cannot bring a negative number of edges");
  if (satisfied_) return;
  e_count_ += new_edges;
  f_new_ += 1;
  if (e_count_ < o_.edges_per_window) return;
  DensityWindow w;
  w.t_end = t;
  w.keyframes = f_new_;
  w.edges = e_count_;
  w.dense = f_new_ < o_.dense_keyframes;
  windows_.push_back(w);
  d_count_ = w.dense ? d_count_ + 1 : 0;
  e_count_ = 0;
  f_new_ = 0;
  if (d_count_ > o_.dense_windows) {
    satisfied_ = true;
    satisfied_at_ = t;
  }
}

}  // namespace tenax
