#pragma once
// The fine, distribution-based completeness test (paper Sec. 5.2, Eq. 3–4, Fig. 8).
//
//   DistributionResult r = EvaluateDistribution(planar_keyframes, DistributionOptions{});
//   if (r.satisfied) ...   // every scored cell's score s_i within Eq. 4's band
//
// The explored space is cut into square cells (cell_size, metres when the map is metric, else map
// units) on a grid anchored at multiples of the cell size, so a cell keeps its place as the map
// grows. Per cell, the headings of the keyframes in it — by default the distinct directions
// among them at the interval — give a mean m_i and standard deviation v_i (linear or circular,
// heading_statistics.h); Eq. 3 scores the cell against the sampled uniform
// distribution of Table 2 at `interval_deg`:  s_i = 1 / sqrt((v_i − v_ideal)² + (m_i − m_ideal)²)
// (capped at max_score, reached by a cell that matches the ideal). The scores' mean n_grid and
// sample standard deviation σ_grid give Eq. 4.
//
// Cells, on purpose:
//  * no keyframe: not scored. The map alone cannot tell a wall, a piece of furniture or unreached
//    floor apart there, and the robot never stands in the first two; such cells are counted
//    (cells_empty) and drawn hatched in Fig. 8.
//  * fewer than min_cell_keyframes keyframes (default 2: one heading has no spread): "sparse",
//    scored as v_i = 0 when min_cell_keyframes <= 1, otherwise left out and counted (cells_sparse).
//    Such cells are the grid's rim — the robot passing a cell's corner — not floor it explored.
//  * a cell is floor when the robot stood in it: a keyframe is a camera on the robot, so every
//    scored cell is floor by construction.
//
// Eq. 4 as printed, ∀ s_i: |n_grid − s_i| <= σ_grid, asks every score to lie within one standard
// deviation of the mean. For more than a handful of cells that almost never holds (the largest
// deviation of n values exceeds their standard deviation unless they take two values): a map
// whose cells are all turned in evenly but a third of them also passed through in one direction
// fails it. And a cell better explored than the rest blocks termination as much as a neglected one.
// The test here is Eq. 4 with its band's width in σ_grid as an option (band_sigmas) and, by
// default, only its lower side — no cell lags behind the others: ∀ s_i: s_i >= n_grid − k·σ_grid,
// k = 2 — on scores capped so that a near-ideal cell cannot widen σ_grid. A relative band alone
// passes a map whose cells are all poor alike, or half good and half poor (σ_grid grows with
// them), so the mean score must reach min_n_grid and every cell min_cell_score as well.
// The paper's literal test: rule two_sided, band_sigmas 1, min_n_grid 0, min_cell_score 0.

#include <optional>
#include <string>
#include <vector>

#include "tenax/termination/heading_statistics.h"

namespace tenax {

// A keyframe on the floor plane: position and heading (radians) in the plane's 2-D frame.
struct PlanarKeyframe {
  int id = -1;
  double x = 0.0, y = 0.0;
  double heading = 0.0;
};

enum class Eq4Rule { kLowerSide, kTwoSided };

// What a cell's heading statistics are computed over: every keyframe's heading (the paper's
// literal reading), or the distinct directions among them at the interval (DistinctDirections,
// heading_statistics.h; the default). With keyframes, a cell turned in evenly but also crossed
// once in one direction (a pass lays down several keyframes of one heading) has its mean pulled
// to that heading and its spread narrowed: more driving makes a complete cell score worse.
enum class HeadingSamples { kKeyframes, kDirections };

struct DistributionOptions {
  double cell_size = 1.0;      // metres (map units when the map is not metric)
  double interval_deg = 20.0;  // Table 2's sampling interval of the reference distribution
  HeadingStatistic statistic = HeadingStatistic::kLinear;
  // What the statistics count (needs interval_deg > 0 for directions).
  HeadingSamples samples = HeadingSamples::kDirections;
  int min_cell_keyframes = 2;  // fewer: the cell is sparse and not scored
  // A keyframe's heading also counts for every cell within this distance of its position
  // (metres, or map units): a cell's border is where the grid happens to be anchored, and a
  // keyframe 10 cm beyond it sees what one 10 cm inside would ("one frame can cover a certain
  // range", paper Sec. 5.2). Which cells exist, and which are sparse, still depends on the
  // keyframes inside each cell alone. 0: only the cell's own keyframes (the paper).
  double cell_margin = 0.0;
  int min_cells = 4;           // fewer scored cells: the test does not hold (too little to judge)
  // s_i cap: a cell whose heading mean and spread are within 1/3 rad of the ideal's is fully
  // covered (Table 2's rows differ by 0.07–0.22); higher scores would only let one such cell
  // widen σ_grid until a neglected cell fits in the band.
  double max_score = 3.0;
  Eq4Rule rule = Eq4Rule::kLowerSide;
  double band_sigmas = 2.0;  // Eq. 4's band: n_grid ± band_sigmas · σ_grid (the paper: 1)
  // Eq. 4 is relative: a map whose cells are all seen from one direction is as homogeneous as a
  // complete one. The mean score must also reach this: 1.0 is a cell whose headings cover half
  // the circle evenly (a one-direction cell scores at most 0.51). 0 turns it off (the paper).
  double min_n_grid = 1.0;
  // And no cell below this (a relative band lets half the cells be poor when the other half is
  // good: σ_grid grows with them): 0.6 is above what a cell seen from one direction can score
  // (0.51), so each scored cell must have been seen from more than one side. 0: off.
  double min_cell_score = 0.6;
  bool Check(std::string* why) const;
};

struct GridCell {
  int ix = 0, iy = 0;  // cell (ix, iy) covers [x0 + ix·size, x0 + (ix+1)·size) × …
  int keyframes = 0;   // keyframes inside the cell
  int headings = 0;    // keyframes whose headings its statistics count: its own and those within cell_margin
  HeadingStats stats;
  bool scored = false;
  double score = 0.0;    // s_i (Eq. 3), when scored
  bool in_band = false;  // satisfies Eq. 4's condition and min_cell_score (scored cells)
};

struct DistributionResult {
  double x0 = 0.0, y0 = 0.0, cell_size = 1.0, cell_margin = 0.0;
  int nx = 0, ny = 0;
  std::vector<GridCell> cells;  // row-major: cells[iy * nx + ix]
  int cells_scored = 0, cells_sparse = 0, cells_empty = 0, cells_out_of_band = 0;
  double n_grid = 0.0, sigma_grid = 0.0;  // mean and sample standard deviation of the scores
  HeadingStats ideal;                     // the reference (m_ideal, v_ideal)
  bool satisfied = false;
  std::string reason;  // why it holds or not, for the log
};

// Eq. 3's score of a cell's statistics against the ideal ones, capped at max_score.
double CellScore(const HeadingStats& cell, const HeadingStats& ideal, double max_score);

// The cell holding floor point (x, y), or null when the grid does not reach it.
const GridCell* CellAt(const DistributionResult& grid, double x, double y);

DistributionResult EvaluateDistribution(const std::vector<PlanarKeyframe>& keyframes,
                                        const DistributionOptions& options);

const char* Eq4RuleName(Eq4Rule rule);
const char* HeadingStatisticName(HeadingStatistic statistic);
const char* HeadingSamplesName(HeadingSamples samples);
// The inverses of the names above; empty for any other word.
std::optional<Eq4Rule> ParseEq4Rule(const std::string& name);
std::optional<HeadingStatistic> ParseHeadingStatistic(const std::string& name);
std::optional<HeadingSamples> ParseHeadingSamples(const std::string& name);

}  // namespace tenax
