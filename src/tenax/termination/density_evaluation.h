#pragma once
// The coarse, density-based completeness test (paper Alg. 3), fed by the pose graph as it grows.
//
//   DensityEvaluation density(DensityOptions{});
//   density.AddKeyframe(t, new_edges);   // per new keyframe: the edges built for it
//   if (density.satisfied()) ...         // latched once it holds
//
// The keyframes are counted in windows: a window closes when its keyframes have gathered N_edge
// new edges; its size f_new is the number of keyframes that took (S_nv of Fig. 16). Where the map
// is already dense, each new keyframe overlaps many older ones and brings many edges, so windows
// close after few keyframes. What an edge is, is the caller's: tenax counts a keyframe's
// covisibility edges to older keyframes (>= 15 shared map points) plus its verified loops beyond
// them — the paper's premise is that edges grow with the overlap between keyframes, and a loop
// search (ours, ORB-SLAM's) skips keyframes that are covisible already. A window is dense when
// f_new < N_keyframe; d_count counts consecutive dense windows (a sparse window resets it); the
// test holds when d_count > D_dense, and stays held (the paper's Fig. 16 ends there and the fine
// test takes over).

#include <string>
#include <vector>

namespace tenax {

struct DensityOptions {
  // Measured on 5-minute simulated walks: a keyframe in new space is covisible with ~9 older ones
  // (those its points stay in view for), one in a place mapped before with 20–26.
  int edges_per_window = 200;  // N_edge: new edges that close a window
  int dense_keyframes = 12;    // N_keyframe: a window of fewer keyframes is dense (> 16.7 edges each)
  int dense_windows = 3;       // D_dense: the test holds after more consecutive dense windows
  bool Check(std::string* why) const;
};

struct DensityWindow {
  double t_end = 0.0;  // time of the keyframe that closed it
  int keyframes = 0;   // f_new (S_nv)
  int edges = 0;       // e_count at closing (>= N_edge)
  bool dense = false;
};

class DensityEvaluation {
 public:
  explicit DensityEvaluation(DensityOptions options = {});
  // One new keyframe with the `new_edges` edges built for it (>= 0).
  void AddKeyframe(double t, int new_edges);
  bool satisfied() const { return satisfied_; }
  double satisfied_at() const { return satisfied_at_; }  // time of the window that made it hold
  int consecutive_dense() const { return d_count_; }
  const std::vector<DensityWindow>& windows() const { return windows_; }
  const DensityOptions& options() const { return o_; }

 private:
  DensityOptions o_;
  int e_count_ = 0, f_new_ = 0, d_count_ = 0;
  bool satisfied_ = false;
  double satisfied_at_ = -1.0;
  std::vector<DensityWindow> windows_;
};

}  // namespace tenax
