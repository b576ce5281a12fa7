#include "tenax/termination/distribution_evaluation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace tenax {

bool DistributionOptions::Check(std::string* why) const {
  if (!(cell_size > 0.0)) return *why = "distribution.cell_size must be > 0", false;
  if (!(interval_deg >= 0.0 && interval_deg < 360.0))
    return *why = "distribution.interval_deg must be in [0, 360)", false;
  if (samples == HeadingSamples::kDirections && !(interval_deg > 0.0))
    return *why = "distribution.samples directions needs distribution.interval_deg > 0", false;
  if (!(cell_margin >= 0.0)) return *why = "distribution.cell_margin must be >= 0", false;
  if (min_cell_keyframes < 1) return *why = "distribution.min_cell_keyframes must be >= 1", false;
  if (min_cells < 1) return *why = "distribution.min_cells must be >= 1", false;
  if (!(band_sigmas >= 0.0)) return *why = "distribution.band_sigmas must be >= 0", false;
  if (!(max_score > 0.0)) return *why = "distribution.max_score must be > 0", false;
  if (!(min_cell_score >= 0.0 && min_cell_score <= max_score))
    return *why = "distribution.min_cell_score must be in [0, max_score]", false;
  if (!(min_n_grid >= 0.0 && min_n_grid <= max_score))
    return *why = "distribution.min_n_grid must be in [0, max_score]", false;
  return true;
}

const char* Eq4RuleName(Eq4Rule rule) { return rule == Eq4Rule::kLowerSide ? "lower_side" : "two_sided"; }
const char* HeadingStatisticName(HeadingStatistic s) { return s == HeadingStatistic::kLinear ? "linear" : "circular"; }
const char* HeadingSamplesName(HeadingSamples s) {
  return s == HeadingSamples::kKeyframes ? "keyframes" : "directions";
}

std::optional<Eq4Rule> ParseEq4Rule(const std::string& name) {
  for (Eq4Rule r : {Eq4Rule::kLowerSide, Eq4Rule::kTwoSided}) {
    if (name == Eq4RuleName(r)) return r;
  }
  return std::nullopt;
}

std::optional<HeadingStatistic> ParseHeadingStatistic(const std::string& name) {
  for (HeadingStatistic s : {HeadingStatistic::kLinear, HeadingStatistic::kCircular}) {
    if (name == HeadingStatisticName(s)) return s;
  }
  return std::nullopt;
}

std::optional<HeadingSamples> ParseHeadingSamples(const std::string& name) {
  for (HeadingSamples s : {HeadingSamples::kDirections, HeadingSamples::kKeyframes}) {
    if (name == HeadingSamplesName(s)) return s;
  }
  return std::nullopt;
}

double CellScore(const HeadingStats& cell, const HeadingStats& ideal, double max_score) {
  const double d = std::hypot(cell.stddev - ideal.stddev, cell.mean - ideal.mean);
  return d * max_score <= 1.0 ? max_score : 1.0 / d;
}

DistributionResult EvaluateDistribution(const std::vector<PlanarKeyframe>& keyframes, const DistributionOptions& o) {
  DistributionResult r;
  r.cell_size = o.cell_size;
  r.cell_margin = o.cell_margin;
  const double interval_rad = o.interval_deg * std::numbers::pi / 180.0;
  r.ideal = IdealHeadingStats(o.statistic, interval_rad);
  if (keyframes.empty()) {
    r.reason = "no keyframes";
    return r;
  }
  double min_x = keyframes[0].x, max_x = min_x, min_y = keyframes[0].y, max_y = min_y;
  for (const auto& k : keyframes) {
    min_x = std::min(min_x, k.x), max_x = std::max(max_x, k.x);
    min_y = std::min(min_y, k.y), max_y = std::max(max_y, k.y);
  }
  r.x0 = std::floor(min_x / o.cell_size) * o.cell_size;
  r.y0 = std::floor(min_y / o.cell_size) * o.cell_size;
  r.nx = static_cast<int>(std::floor((max_x - r.x0) / o.cell_size)) + 1;
  r.ny = static_cast<int>(std::floor((max_y - r.y0) / o.cell_size)) + 1;
  r.cells.resize(static_cast<size_t>(r.nx) * r.ny);
  std::vector<int> own(r.cells.size(), 0);
  std::vector<std::vector<double>> headings(r.cells.size());
  const auto cell_index = [&](double v, double v0, int n) {
    return std::clamp(static_cast<int>(std::floor((v - v0) / o.cell_size)), 0, n - 1);
  };
  for (const auto& k : keyframes) {
    const int kx = cell_index(k.x, r.x0, r.nx), ky = cell_index(k.y, r.y0, r.ny);
    ++own[static_cast<size_t>(ky) * r.nx + kx];
    // Its own cell, and every other cell whose square lies within cell_margin of it (Euclidean
    // distance to the square).
    const int ix0 = cell_index(k.x - o.cell_margin, r.x0, r.nx), ix1 = cell_index(k.x + o.cell_margin, r.x0, r.nx);
    const int iy0 = cell_index(k.y - o.cell_margin, r.y0, r.ny), iy1 = cell_index(k.y + o.cell_margin, r.y0, r.ny);
    for (int iy = std::min(iy0, ky); iy <= std::max(iy1, ky); ++iy) {
      for (int ix = std::min(ix0, kx); ix <= std::max(ix1, kx); ++ix) {
        const double cx0 = r.x0 + ix * o.cell_size, cy0 = r.y0 + iy * o.cell_size;
        const double dx = std::max({cx0 - k.x, 0.0, k.x - (cx0 + o.cell_size)});
        const double dy = std::max({cy0 - k.y, 0.0, k.y - (cy0 + o.cell_size)});
        if ((ix == kx && iy == ky) || std::hypot(dx, dy) <= o.cell_margin) {
          headings[static_cast<size_t>(iy) * r.nx + ix].push_back(k.heading);
        }
      }
    }
  }
  std::vector<double> scores;
  for (int iy = 0; iy < r.ny; ++iy) {
    for (int ix = 0; ix < r.nx; ++ix) {
      const size_t i = static_cast<size_t>(iy) * r.nx + ix;
      GridCell& c = r.cells[i];
      c.ix = ix, c.iy = iy;
      c.keyframes = own[i];
      c.headings = static_cast<int>(headings[i].size());
      if (c.keyframes == 0) {
        ++r.cells_empty;
        continue;
      }
      c.stats = ComputeHeadingStats(o.statistic, o.samples == HeadingSamples::kDirections
                                                     ? DistinctDirections(headings[i], interval_rad)
                                                     : headings[i]);
      if (c.keyframes < o.min_cell_keyframes) {
        ++r.cells_sparse;
        continue;
      }
      c.scored = true;
      c.score = CellScore(c.stats, r.ideal, o.max_score);
      scores.push_back(c.score);
    }
  }
  r.cells_scored = static_cast<int>(scores.size());
  if (!scores.empty()) {
    double sum = 0.0;
    for (double s : scores) sum += s;
    r.n_grid = sum / scores.size();
    double ss = 0.0;
    for (double s : scores) ss += (s - r.n_grid) * (s - r.n_grid);
    r.sigma_grid = scores.size() > 1 ? std::sqrt(ss / (scores.size() - 1)) : 0.0;
  }
  for (GridCell& c : r.cells) {
    if (!c.scored) continue;
    const double band = o.band_sigmas * r.sigma_grid + 1e-12;
    c.in_band = o.rule == Eq4Rule::kLowerSide ? c.score >= r.n_grid - band : std::abs(r.n_grid - c.score) <= band;
    c.in_band = c.in_band && c.score >= o.min_cell_score;
    r.cells_out_of_band += !c.in_band;
  }
  std::ostringstream why;
  if (r.cells_scored < o.min_cells) {
    why << r.cells_scored << " scored cells, fewer than " << o.min_cells;
  } else if (r.n_grid < o.min_n_grid) {
    why << "n_grid " << r.n_grid << " below " << o.min_n_grid << " (cells seen from too few directions)";
  } else if (r.cells_out_of_band > 0) {
    why << r.cells_out_of_band << " of " << r.cells_scored << " cells outside Eq. 4's band or below "
        << o.min_cell_score << " (n_grid " << r.n_grid << ", sigma_grid " << r.sigma_grid << ", rule "
        << Eq4RuleName(o.rule) << ")";
  } else {
    r.satisfied = true;
    why << "all " << r.cells_scored << " scored cells within Eq. 4's band (n_grid " << r.n_grid << ", sigma_grid "
        << r.sigma_grid << ")";
  }
  r.reason = why.str();
  return r;
}

const GridCell* CellAt(const DistributionResult& grid, double x, double y) {
  if (grid.nx <= 0 || grid.ny <= 0 || !(grid.cell_size > 0)) return nullptr;
  const double fx = std::floor((x - grid.x0) / grid.cell_size), fy = std::floor((y - grid.y0) / grid.cell_size);
  if (fx < 0 || fy < 0 || fx >= grid.nx || fy >= grid.ny) return nullptr;
  const size_t i = static_cast<size_t>(fy) * grid.nx + static_cast<size_t>(fx);
  return i < grid.cells.size() ? &grid.cells[i] : nullptr;
}

}  // namespace tenax
