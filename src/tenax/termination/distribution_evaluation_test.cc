#include "tenax/termination/distribution_evaluation.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace tenax {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// n keyframes at the centre of cell (ix, iy) of a 1 m grid, headings from `first` in `step`s.
void AddCell(std::vector<PlanarKeyframe>* k, int ix, int iy, int n, double first, double step) {
  for (int i = 0; i < n; ++i) {
    PlanarKeyframe p;
    p.id = static_cast<int>(k->size());
    p.x = ix + 0.5 + 0.01 * i;
    p.y = iy + 0.5;
    p.heading = first + i * step;
    k->push_back(p);
  }
}

// A cell whose headings are Table 2's 20-degree samples, −180°…180° (both ends: the first just
// above −180°, which would wrap to +180°).
void AddIdealCell(std::vector<PlanarKeyframe>* k, int ix, int iy) {
  AddCell(k, ix, iy, 19, -180 * kDeg + 1e-9, 20 * kDeg);
}

TEST(DistributionEvaluation, Eq3Score) {
  const HeadingStats ideal{0.0, 1.964, 0};
  EXPECT_NEAR(CellScore({0.5, 1.0, 3}, ideal, 10.0), 1.0 / std::hypot(0.964, 0.5), 1e-12);
  EXPECT_DOUBLE_EQ(CellScore(ideal, ideal, 10.0), 10.0);  // capped, not infinite
}

TEST(DistributionEvaluation, EvenlyCoveredCellsHold) {
  std::vector<PlanarKeyframe> k;
  for (int ix = 0; ix < 2; ++ix)
    for (int iy = 0; iy < 2; ++iy) AddIdealCell(&k, ix, iy);
  for (Eq4Rule rule : {Eq4Rule::kLowerSide, Eq4Rule::kTwoSided}) {
    DistributionOptions o;
    o.rule = rule;
    const DistributionResult r = EvaluateDistribution(k, o);
    EXPECT_EQ(r.nx, 2);
    EXPECT_EQ(r.ny, 2);
    EXPECT_EQ(r.cells_scored, 4);
    EXPECT_NEAR(r.ideal.stddev, 1.964, 5e-4);
    EXPECT_TRUE(r.satisfied) << r.reason;
    EXPECT_DOUBLE_EQ(r.n_grid, o.max_score);
  }
}

// One cell seen in one direction only lags: Eq. 4 fails on it, under both rules.
TEST(DistributionEvaluation, ANeglectedCellBlocks) {
  std::vector<PlanarKeyframe> k;
  AddIdealCell(&k, 0, 0);
  AddIdealCell(&k, 1, 0);
  AddIdealCell(&k, 0, 1);
  AddCell(&k, 1, 1, 6, 30 * kDeg, 2 * kDeg);
  for (Eq4Rule rule : {Eq4Rule::kLowerSide, Eq4Rule::kTwoSided}) {
    DistributionOptions o;
    o.rule = rule;
    const DistributionResult r = EvaluateDistribution(k, o);
    ASSERT_EQ(r.cells_scored, 4);
    EXPECT_FALSE(r.satisfied);
    EXPECT_EQ(r.cells_out_of_band, 1);
    const GridCell& lagging = r.cells[1 * r.nx + 1];
    EXPECT_FALSE(lagging.in_band);
    EXPECT_LT(lagging.score, 0.6);
  }
}

// A cell better covered than the others blocks only the paper's literal (two-sided, one sigma) rule.
TEST(DistributionEvaluation, TheLowerSideRuleDoesNotPunishAGoodCell) {
  std::vector<PlanarKeyframe> k;
  for (int ix = 0; ix < 4; ++ix) AddCell(&k, ix, 0, 7, -90 * kDeg, 30 * kDeg);  // half the circle
  AddIdealCell(&k, 4, 0);
  DistributionOptions o;
  o.rule = Eq4Rule::kTwoSided;
  o.band_sigmas = 1.0;
  const DistributionResult two = EvaluateDistribution(k, o);
  EXPECT_FALSE(two.satisfied);
  EXPECT_FALSE(two.cells[4].in_band);
  o.rule = Eq4Rule::kLowerSide;
  const DistributionResult low = EvaluateDistribution(k, o);
  EXPECT_TRUE(low.satisfied) << low.reason;
}

TEST(DistributionEvaluation, EmptyAndSparseCellsAreNotScored) {
  std::vector<PlanarKeyframe> k;
  AddIdealCell(&k, 0, 0);
  AddIdealCell(&k, 2, 0);  // (1, 0) empty
  AddIdealCell(&k, 0, 1);
  AddIdealCell(&k, 2, 1);
  AddCell(&k, 1, 1, 1, 0.3, 0.0);  // one keyframe: sparse
  DistributionOptions o;
  DistributionResult r = EvaluateDistribution(k, o);
  EXPECT_EQ(r.cells_empty, 1);
  EXPECT_EQ(r.cells_sparse, 1);
  EXPECT_EQ(r.cells_scored, 4);
  EXPECT_FALSE(r.cells[1].scored);
  EXPECT_EQ(r.cells[1].keyframes, 0);
  EXPECT_TRUE(r.satisfied) << r.reason;
  // Scored on purpose, a one-keyframe cell has no spread and lags.
  o.min_cell_keyframes = 1;
  r = EvaluateDistribution(k, o);
  EXPECT_EQ(r.cells_scored, 5);
  EXPECT_DOUBLE_EQ(r.cells[r.nx + 1].stats.stddev, 0.0);
  EXPECT_FALSE(r.satisfied);
}

TEST(DistributionEvaluation, TooFewCellsToJudge) {
  std::vector<PlanarKeyframe> k;
  AddIdealCell(&k, 0, 0);
  AddIdealCell(&k, 1, 0);
  const DistributionResult r = EvaluateDistribution(k, DistributionOptions{});
  EXPECT_FALSE(r.satisfied);
  EXPECT_NE(r.reason.find("fewer than"), std::string::npos);
  EXPECT_FALSE(EvaluateDistribution({}, DistributionOptions{}).satisfied);
}

// Cells sit at multiples of the cell size, so a cell keeps its place as the map grows.
TEST(DistributionEvaluation, GridIsAnchored) {
  std::vector<PlanarKeyframe> k = {{0, -0.2, 0.3, 0.0}, {1, 0.99, 0.3, 0.0}, {2, 1.01, 0.3, 0.0}};
  const DistributionResult r = EvaluateDistribution(k, DistributionOptions{});
  EXPECT_DOUBLE_EQ(r.x0, -1.0);
  EXPECT_DOUBLE_EQ(r.y0, 0.0);
  EXPECT_EQ(r.nx, 3);
  EXPECT_EQ(r.cells[1].keyframes, 1);
  EXPECT_EQ(r.cells[2].keyframes, 1);
}

// A cell turned in evenly and also crossed along one heading (a pass lays down several keyframes):
// counted per keyframe, the crossing pulls its mean and narrows its spread, and it lags the cells
// that were only turned in (its score falls from the cap to about 1); counted per direction, it is
// as complete as they are.
TEST(DistributionEvaluation, DirectionsNotKeyframesAreCounted) {
  std::vector<PlanarKeyframe> k;
  for (int ix = 0; ix < 4; ++ix) AddIdealCell(&k, ix, 0);
  AddIdealCell(&k, 4, 0);
  AddCell(&k, 4, 0, 30, 90 * kDeg, 0.3 * kDeg);  // the crossing
  DistributionOptions o;
  o.samples = HeadingSamples::kKeyframes;
  const DistributionResult per_keyframe = EvaluateDistribution(k, o);
  EXPECT_LT(per_keyframe.cells[4].score, 0.4 * o.max_score);
  EXPECT_LT(per_keyframe.n_grid, o.max_score);
  o.samples = HeadingSamples::kDirections;
  const DistributionResult per_direction = EvaluateDistribution(k, o);
  EXPECT_TRUE(per_direction.satisfied) << per_direction.reason;
  EXPECT_DOUBLE_EQ(per_direction.cells[4].score, o.max_score);
  EXPECT_EQ(per_direction.cells[4].stats.count, 18);  // 19 headings, −180° and 180° one direction
  EXPECT_EQ(per_direction.cells[4].keyframes, 49);
  // Without an interval there are no directions to count.
  o.interval_deg = 0.0;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("interval_deg"), std::string::npos);
}

TEST(DistributionEvaluation, CircularOptionSeesHeadingsAcrossTheCut) {
  // Every cell looks at nearly the same direction, just either side of ±180°.
  std::vector<PlanarKeyframe> k;
  for (int ix = 0; ix < 4; ++ix) AddCell(&k, ix, 0, 6, 175 * kDeg, 2 * kDeg);
  DistributionOptions o;
  o.samples = HeadingSamples::kKeyframes;  // (as distinct directions they are one: 180°)
  const DistributionResult linear = EvaluateDistribution(k, o);
  o.statistic = HeadingStatistic::kCircular;
  const DistributionResult circular = EvaluateDistribution(k, o);
  // The linear statistic takes them for well spread; the circular one does not.
  EXPECT_GT(linear.cells[0].score, 2.0 * circular.cells[0].score);
  EXPECT_LT(circular.cells[0].score, 0.4);
}

// A cell crossed along one heading beside a cell that was turned in near their shared border:
// with cell_margin the border keyframes' headings count for both; a cell farther than the margin
// from any turned keyframe still lags, and no cell without keyframes of its own is scored.
TEST(DistributionEvaluation, TheCellMarginCountsKeyframesJustBeyondACellsBorder) {
  std::vector<PlanarKeyframe> k;
  auto add = [&k](double x, double y, double heading) { k.push_back({static_cast<int>(k.size()), x, y, heading}); };
  for (int i = 0; i < 19; ++i) add(0.8 + 0.01 * i, 0.5, -180 * kDeg + 1e-9 + i * 20 * kDeg);  // cell 0, at x < 1
  for (int i = 0; i < 6; ++i) add(1.2 + 0.1 * i, 0.5, 0.0);                                   // cell 1, one heading
  AddIdealCell(&k, 2, 0);                                                                     // x 2.50–2.68
  for (int i = 0; i < 6; ++i) add(3.2 + 0.1 * i, 0.5, 0.0);                                   // cell 3, one heading
  AddIdealCell(&k, 4, 0);
  add(3.1, 1.1, 0.0);  // row 1: cell (3, 1) holds it; (2, 1), 0.1 m from it, holds nothing
  DistributionOptions o;
  o.min_cell_keyframes = 1;
  const DistributionResult without = EvaluateDistribution(k, o);
  o.cell_margin = 0.25;
  const DistributionResult with = EvaluateDistribution(k, o);
  ASSERT_EQ(without.nx, 5);
  ASSERT_EQ(with.ny, 2);
  EXPECT_LT(without.cells[1].score, 0.6);
  EXPECT_EQ(with.cells[1].keyframes, 6);
  EXPECT_EQ(with.cells[1].headings, 6 + 19);
  EXPECT_GE(with.cells[1].score, 0.6);
  EXPECT_TRUE(with.cells[1].in_band);
  EXPECT_LT(with.cells[3].score, 0.6);  // its neighbours' turned keyframes are 0.32 m and 0.5 m away
  EXPECT_EQ(with.cells[3].headings, 6 + 1);
  EXPECT_EQ(with.cells_empty, without.cells_empty);
  const GridCell& empty = with.cells[1 * with.nx + 2];
  EXPECT_EQ(empty.keyframes, 0);
  EXPECT_EQ(empty.headings, 1);
  EXPECT_FALSE(empty.scored);
  EXPECT_FALSE(with.satisfied);
  std::string why;
  o.cell_margin = -0.1;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("cell_margin"), std::string::npos);
}

}  // namespace
}  // namespace tenax
