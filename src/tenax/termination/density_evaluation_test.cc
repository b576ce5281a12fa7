#include "tenax/termination/density_evaluation.h"

#include <gtest/gtest.h>

namespace tenax {
namespace {

DensityOptions Small() {
  DensityOptions o;
  o.edges_per_window = 10;  // N_edge
  o.dense_keyframes = 5;    // N_keyframe
  o.dense_windows = 2;      // D_dense
  return o;
}

// Exploring new space: one edge (the sequential one) per keyframe: windows of 10 keyframes,
// never dense.
TEST(DensityEvaluation, SparseExplorationNeverHolds) {
  DensityEvaluation d(Small());
  for (int k = 0; k < 200; ++k) d.AddKeyframe(k, 1);
  EXPECT_FALSE(d.satisfied());
  ASSERT_EQ(d.windows().size(), 20u);
  for (const auto& w : d.windows()) {
    EXPECT_EQ(w.keyframes, 10);
    EXPECT_FALSE(w.dense);
  }
}

// Revisiting: three edges per keyframe close a window after 4 keyframes (dense); the test holds
// after D_dense + 1 consecutive dense windows, at that window's time, and stays held.
TEST(DensityEvaluation, DenseWindowsInARowHold) {
  DensityEvaluation d(Small());
  int t = 0;
  for (; t < 30; ++t) d.AddKeyframe(t, 1);               // 3 sparse windows
  for (int k = 0; k < 8; ++k, ++t) d.AddKeyframe(t, 3);  // two dense windows (4 keyframes each)
  EXPECT_FALSE(d.satisfied());
  EXPECT_EQ(d.consecutive_dense(), 2);
  for (int k = 0; k < 4; ++k, ++t) d.AddKeyframe(t, 3);
  EXPECT_TRUE(d.satisfied());
  EXPECT_DOUBLE_EQ(d.satisfied_at(), t - 1);
  EXPECT_EQ(d.windows().back().keyframes, 4);
  for (int k = 0; k < 50; ++k, ++t) d.AddKeyframe(t, 0);
  EXPECT_TRUE(d.satisfied());
}

// A sparse window between dense ones resets d_count.
TEST(DensityEvaluation, SparseWindowResetsTheCount) {
  DensityEvaluation d(Small());
  int t = 0;
  for (int k = 0; k < 8; ++k) d.AddKeyframe(t++, 3);   // 2 dense
  for (int k = 0; k < 10; ++k) d.AddKeyframe(t++, 1);  // sparse
  EXPECT_EQ(d.consecutive_dense(), 0);
  for (int k = 0; k < 8; ++k) d.AddKeyframe(t++, 3);  // 2 dense
  EXPECT_FALSE(d.satisfied());
  for (int k = 0; k < 4; ++k) d.AddKeyframe(t++, 3);
  EXPECT_TRUE(d.satisfied());
}

TEST(DensityEvaluation, ChecksOptions) {
  DensityOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.edges_per_window = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("edges_per_window"), std::string::npos);
}

}  // namespace
}  // namespace tenax
