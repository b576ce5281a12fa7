#include "tenax/termination/completeness.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

namespace tenax {
namespace {

// A level camera at (x, y) looking along heading ψ (map = world, z up; OpenCV camera axes).
Sim3 LevelCamera(double x, double y, double heading) {
  Eigen::Matrix3d R;
  R.col(2) = Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);  // optical axis
  R.col(1) = -Eigen::Vector3d::UnitZ();                                   // image down
  R.col(0) = R.col(1).cross(R.col(2));
  return Sim3(Eigen::Quaterniond(R), Eigen::Vector3d(x, y, 0.35), 1.0);
}

struct Exploration {
  CompletenessEvaluator evaluator{CompletenessOptions{}};
  std::vector<int> ids;
  std::vector<Sim3> poses;
  double t = 0.0;
  void Add(double x, double y, double heading, int edges) {
    ids.push_back(static_cast<int>(ids.size()));
    poses.push_back(LevelCamera(x, y, heading));
    t += 1.0;
    evaluator.AddKeyframe(t, edges);
    if (evaluator.ShouldEvaluate()) evaluator.Evaluate(t, ids, poses);
  }
  // A first pass through a 3 × 3 m room, row by row; each keyframe is covisible with the 9 before
  // it (what a keyframe in new space gets, measured on simulated walks).
  void FirstPass() {
    for (int row = 0; row < 3; ++row) {
      for (int i = 0; i < 15; ++i) {
        const double x = row % 2 == 0 ? 0.1 + 0.2 * i : 2.9 - 0.2 * i;
        Add(x, row + 0.5, row % 2 == 0 ? 0.0 : std::numbers::pi, 9);
      }
    }
  }
  // Turning on the spot in a cell, 20° at a time, where the map was made before: 25 edges each.
  void TurnInCell(int ix, int iy) {
    for (int k = 0; k < 18; ++k)
      Add(ix + 0.5, iy + 0.5, -std::numbers::pi + 1e-6 + k * 20.0 * std::numbers::pi / 180.0, 25);
  }
};

TEST(Completeness, CoarseThenFineEndsTheExploration) {
  Exploration run;
  run.FirstPass();
  EXPECT_FALSE(run.evaluator.density().satisfied());
  EXPECT_FALSE(run.evaluator.complete());
  const double n_grid_first_pass = run.evaluator.samples().back().n_grid;
  for (int ix = 0; ix < 3; ++ix)
    for (int iy = 0; iy < 3; ++iy) run.TurnInCell(ix, iy);
  if (!run.evaluator.complete()) run.evaluator.Evaluate(run.t, run.ids, run.poses);  // the last keyframes too
  ASSERT_TRUE(run.evaluator.density().satisfied());
  ASSERT_TRUE(run.evaluator.complete()) << run.evaluator.last_grid().reason;
  EXPECT_GT(run.evaluator.complete_at(), run.evaluator.density().satisfied_at());
  EXPECT_GT(run.evaluator.samples().back().n_grid, n_grid_first_pass);
  EXPECT_EQ(run.evaluator.last_grid().cells_scored, 9);
  // Fig. 16's windows: sparse during the first pass (23 keyframes for 200 edges), dense after.
  EXPECT_EQ(run.evaluator.density().windows().front().keyframes, 23);
  EXPECT_EQ(run.evaluator.density().windows().back().keyframes, 8);
  const nlohmann::json m = run.evaluator.Metrics();
  EXPECT_TRUE(m["completeness_complete"].get<bool>());
  EXPECT_EQ(m["completeness_cells_scored"].get<int>(), 9);
}

// Dense enough locally (the coarse test holds) but one cell only ever seen in passing: the fine
// test keeps the exploration going — the case the coarse-to-fine design is for.
TEST(Completeness, ALocallyDenseMapWithANeglectedCellIsNotComplete) {
  Exploration run;
  run.FirstPass();
  for (int ix = 0; ix < 3; ++ix)
    for (int iy = 0; iy < 3; ++iy)
      if (!(ix == 2 && iy == 2)) run.TurnInCell(ix, iy);
  for (int k = 0; k < 40; ++k) run.TurnInCell(0, 0);  // and again where it is dense already
  EXPECT_TRUE(run.evaluator.density().satisfied());
  EXPECT_FALSE(run.evaluator.complete());
  const DistributionResult& g = run.evaluator.last_grid();
  EXPECT_EQ(g.cells_out_of_band, 1);
  EXPECT_FALSE(g.cells[2 * g.nx + 2].in_band);
}

// A map seen from all sides while it still grows (each new cell is turned in as it is reached) is
// not complete until its explored space has stopped growing for min_stable_s.
TEST(Completeness, AMapStillGrowingIsNotCompleteYet) {
  Exploration run;
  for (int ix = 0; ix < 8; ++ix) run.TurnInCell(ix, 0);  // a new cell every 18 s, each complete
  run.evaluator.Evaluate(run.t, run.ids, run.poses);
  EXPECT_TRUE(run.evaluator.density().satisfied());
  EXPECT_TRUE(run.evaluator.last_grid().satisfied) << run.evaluator.last_grid().reason;
  EXPECT_FALSE(run.evaluator.complete());
  const double last_growth = run.t - 17.0;  // the last cell's first keyframe
  for (int k = 0; k < 4 && !run.evaluator.complete(); ++k) run.TurnInCell(7, 0);
  ASSERT_TRUE(run.evaluator.complete());
  EXPECT_GE(run.evaluator.complete_at(), last_growth + run.evaluator.options().min_stable_s);
  // Growth is seen at the fine test, every 5 keyframes; so is completeness.
  EXPECT_LE(run.evaluator.complete_at(), last_growth + run.evaluator.options().min_stable_s + 10.0);
}

// The same complete room, graded as the largest of two submaps: while another submap holds more
// than a tenth of the map's keyframes (min_graded_share 0.9), the map is not one piece and not
// complete, however long its largest part stands still; once that share is reached, it is.
TEST(Completeness, AMapInPiecesIsNotComplete) {
  Exploration run;
  run.FirstPass();
  for (int ix = 0; ix < 3; ++ix)
    for (int iy = 0; iy < 3; ++iy) run.TurnInCell(ix, iy);
  Exploration graded;  // the same keyframes, graded with another submap of 40 beside them
  const int in_pieces = static_cast<int>(run.ids.size()) + 40;
  for (size_t k = 0; k < run.ids.size(); ++k) {
    graded.evaluator.AddKeyframe(static_cast<double>(k + 1), k < 45 ? 9 : 25);
  }
  for (int k = 0; k < 20; ++k) graded.evaluator.Evaluate(run.t + 10.0 * k, run.ids, run.poses, in_pieces);
  EXPECT_TRUE(graded.evaluator.last_grid().satisfied) << graded.evaluator.last_grid().reason;
  EXPECT_FALSE(graded.evaluator.complete());
  EXPECT_NEAR(graded.evaluator.samples().back().graded_share, run.ids.size() / static_cast<double>(in_pieces), 1e-12);
  EXPECT_LT(graded.evaluator.Metrics()["completeness_graded_share"].get<double>(), 0.9);
  // A submap of a tenth of the keyframes or less beside it does not hold it back.
  const int nearly_one = static_cast<int>(run.ids.size() + run.ids.size() / 10 - 1);  // share 0.92
  graded.evaluator.Evaluate(run.t + 300.0, run.ids, run.poses, nearly_one);
  EXPECT_TRUE(graded.evaluator.complete());
}

TEST(Completeness, OptionsAreReadFromYaml) {
  const YAML::Node node = YAML::Load(
      "min_stable_s: 30\nmin_graded_share: 0.75\ndensity: {dense_keyframes: 10}\n"
      "distribution: {cell_size: 1.5, statistic: circular, samples: keyframes, rule: two_sided, band_sigmas: 1}\n");
  YamlFields f(node, "explore.yaml");
  CompletenessOptions o;
  ReadCompletenessOptions(f, &o);
  ASSERT_TRUE(f.Finish()) << f.Finish().error().message;
  EXPECT_DOUBLE_EQ(o.min_stable_s, 30.0);
  EXPECT_DOUBLE_EQ(o.min_graded_share, 0.75);
  std::string why;
  EXPECT_TRUE(o.Check(&why)) << why;
  o.min_graded_share = 1.5;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("min_graded_share"), std::string::npos) << why;
  EXPECT_EQ(o.density.dense_keyframes, 10);
  EXPECT_DOUBLE_EQ(o.distribution.cell_size, 1.5);
  EXPECT_EQ(o.distribution.statistic, HeadingStatistic::kCircular);
  EXPECT_EQ(o.distribution.samples, HeadingSamples::kKeyframes);
  EXPECT_EQ(o.distribution.rule, Eq4Rule::kTwoSided);
  EXPECT_DOUBLE_EQ(o.distribution.band_sigmas, 1.0);
  // A misspelt key and a word that is not an option are errors naming the key.
  YamlFields bad(YAML::Load("distribution: {samples: frames, cel_size: 2}\n"), "explore.yaml");
  CompletenessOptions p;
  ReadCompletenessOptions(bad, &p);
  const Status s = bad.Finish();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("distribution.samples"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("cel_size"), std::string::npos) << s.error().message;
}

// The explorer's wish for a look-around loop: the newest keyframe's cell, seen in one direction,
// is incomplete; once turned in, it is not; and a map that stopped growing says nothing.
TEST(IncompletePlace, FollowsTheNewestKeyframesCellWhileItsMapGrows) {
  Exploration run;
  IncompletePlace place(5.0);
  run.FirstPass();  // the last keyframes pass through cell (2, 2) heading along +x
  EXPECT_TRUE(place.Incomplete(run.t, run.evaluator));
  run.TurnInCell(2, 2);
  run.evaluator.Evaluate(run.t, run.ids, run.poses);
  EXPECT_FALSE(place.Incomplete(run.t, run.evaluator)) << run.evaluator.last_grid().reason;
  for (int k = 0; k < 5; ++k) run.Add(0.5, 1.1 + 0.2 * k, std::numbers::pi / 2, 9);  // up through (0, 1): one direction
  run.evaluator.Evaluate(run.t, run.ids, run.poses);
  EXPECT_TRUE(place.Incomplete(run.t, run.evaluator));
  EXPECT_FALSE(place.Incomplete(run.t + 6.0, run.evaluator));  // no new keyframe for 6 s: another map grows
}

}  // namespace
}  // namespace tenax
