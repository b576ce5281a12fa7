#include "tenax/termination/completeness_plots.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tenax/common/atomic_file.h"
#include "tenax/report/plot.h"
#include "tenax/report/png_file.h"

namespace tenax {
namespace {

// Red (0: a neglected cell) → yellow → green (1: seen from all sides), pale enough for the
// arrows drawn over it.
cv::Scalar ScoreColour(double v) {
  v = std::clamp(v, 0.0, 1.0);
  const double r = std::clamp(2.0 - 2.0 * v, 0.0, 1.0), g = std::clamp(2.0 * v, 0.0, 1.0);
  return cv::Scalar(110, 110 + 145 * g, 110 + 145 * r);  // BGR
}

}  // namespace

cv::Mat DrawCompletenessGrid(const DistributionResult& grid, const std::vector<PlanarKeyframe>& keyframes,
                             const std::string& title, const std::vector<GridMark>& marks) {
  const int margin = 50, top = 40, legend = 40;
  const int max_px = 720;
  const int nx = std::max(1, grid.nx), ny = std::max(1, grid.ny);
  const double px_per_cell = std::clamp(static_cast<double>(max_px) / std::max(nx, ny), 20.0, 160.0);
  const int w = static_cast<int>(nx * px_per_cell) + 2 * margin,
            h = static_cast<int>(ny * px_per_cell) + top + margin + legend;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  // Plane (x right, y up) → image.
  auto to_px = [&](double x, double y) {
    return cv::Point2d(margin + (x - grid.x0) / grid.cell_size * px_per_cell,
                       top + ny * px_per_cell - (y - grid.y0) / grid.cell_size * px_per_cell);
  };
  double max_score = 0.0;
  for (const GridCell& c : grid.cells) max_score = std::max(max_score, c.scored ? c.score : 0.0);
  for (const GridCell& c : grid.cells) {
    const cv::Point2d a = to_px(grid.x0 + c.ix * grid.cell_size, grid.y0 + (c.iy + 1) * grid.cell_size);
    const cv::Rect r(cv::Point(static_cast<int>(a.x), static_cast<int>(a.y)),
                     cv::Size(static_cast<int>(px_per_cell), static_cast<int>(px_per_cell)));
    if (c.keyframes == 0) {
      for (int d = 0; d < r.width + r.height; d += 8) {
        cv::Point p1(r.x + d, r.y), p2(r.x, r.y + d);
        if (cv::clipLine(r, p1, p2)) cv::line(img, p1, p2, cv::Scalar(215, 215, 215), 1);
      }
    } else if (!c.scored) {
      cv::rectangle(img, r, cv::Scalar(200, 200, 200), cv::FILLED);
    } else {
      cv::rectangle(img, r, ScoreColour(max_score > 0 ? c.score / max_score : 0.0), cv::FILLED);
    }
    cv::rectangle(img, r, cv::Scalar(150, 150, 150), 1);
    if (c.scored && !c.in_band) cv::rectangle(img, r, cv::Scalar(0, 0, 0), 3);
    if (c.scored && px_per_cell >= 34) {
      cv::putText(img, cv::format("%.2f", c.score), {r.x + 3, r.y + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.38, {0, 0, 0}, 1,
                  cv::LINE_AA);
    }
  }
  const double arrow = 0.35 * px_per_cell;
  for (const PlanarKeyframe& k : keyframes) {
    const cv::Point2d p = to_px(k.x, k.y);
    const cv::Point2d q = p + cv::Point2d(std::cos(k.heading), -std::sin(k.heading)) * arrow;
    cv::arrowedLine(img, p, q, cv::Scalar(30, 30, 30), 1, cv::LINE_AA, 0, 0.3);
  }
  for (const GridMark& m : marks) {
    const cv::Point2d p = to_px(m.x, m.y);
    cv::circle(img, p, 5, m.colour, cv::FILLED, cv::LINE_AA);
    cv::circle(img, p, 5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  cv::putText(img, title, {margin, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  const std::string caption = cv::format(
      "cell %.2f (margin %.2f)  scored %d  sparse %d  empty %d  n_grid %.2f  sigma %.2f  outside band %d (bold)",
      grid.cell_size, grid.cell_margin, grid.cells_scored, grid.cells_sparse, grid.cells_empty, grid.n_grid,
      grid.sigma_grid, grid.cells_out_of_band);
  cv::putText(img, caption, {margin / 2, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
  return img;
}

cv::Mat PlotDensityWindows(const DensityEvaluation& density, double t0, const std::string& title) {
  Series snv{"S_nv", {}, {}, {200, 90, 20}};
  Series limit{"N_keyframe", {}, {}, {40, 40, 220}};
  for (const DensityWindow& w : density.windows()) {
    snv.x.push_back(w.t_end - t0);
    snv.y.push_back(w.keyframes);
  }
  if (!snv.x.empty()) {
    limit.x = {0.0, snv.x.back()};
    limit.y = {static_cast<double>(density.options().dense_keyframes),
               static_cast<double>(density.options().dense_keyframes)};
  }
  std::vector<Marker> marks;
  if (density.satisfied()) marks.push_back({density.satisfied_at() - t0, {40, 170, 40}, "coarse test holds"});
  return PlotSeries({snv, limit}, title, "time (s)", "keyframes per window", 0.0, 0.0, {720, 360}, marks);
}

cv::Mat PlotGridScore(const CompletenessEvaluator& e, double t0, const std::string& title) {
  const DistributionOptions& d = e.options().distribution;
  Series n{"n_grid", {}, {}, {200, 90, 20}};
  Series low{cv::format("n_grid - %.3g sigma_grid (band)", d.band_sigmas), {}, {}, {150, 150, 150}};
  Series floor{"min_n_grid", {}, {}, {40, 40, 220}};
  for (const CompletenessSample& s : e.samples()) {
    n.x.push_back(s.t - t0);
    n.y.push_back(s.n_grid);
    low.x.push_back(s.t - t0);
    low.y.push_back(s.n_grid - d.band_sigmas * s.sigma_grid);
  }
  if (!n.x.empty() && d.min_n_grid > 0) floor.x = {n.x.front(), n.x.back()}, floor.y = {d.min_n_grid, d.min_n_grid};
  std::vector<Marker> marks;
  if (e.density().satisfied()) marks.push_back({e.density().satisfied_at() - t0, {40, 40, 220}, "coarse test holds"});
  if (e.complete()) marks.push_back({e.complete_at() - t0, {40, 170, 40}, "complete"});
  return PlotSeries({n, low, floor}, title, "time (s)", "score", 0.0, 0.0, {720, 360}, marks);
}

Status WriteCompletenessPlots(const CompletenessEvaluator& e, double t0, const std::string& name,
                              const std::filesystem::path& dir) {
  if (auto s = WritePng(dir / "completeness_grid.png",
                        DrawCompletenessGrid(e.last_grid(), e.last_keyframes(), name + ": completeness grid (Fig. 8)"));
      !s) {
    return s;
  }
  if (auto s = WritePng(dir / "density_windows.png", PlotDensityWindows(e.density(), t0, name + ": S_nv (Fig. 16)"));
      !s) {
    return s;
  }
  return WritePng(dir / "grid_score.png", PlotGridScore(e, t0, name + ": n_grid (Fig. 17)"));
}

}  // namespace tenax
