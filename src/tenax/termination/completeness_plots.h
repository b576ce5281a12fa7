#pragma once
// The termination condition's pictures: Fig. 8 (the grid of cell scores with the keyframes as
// arrows), Fig. 16 (S_nv, keyframes per density window, until the coarse test holds) and Fig. 17
// (n_grid over time, the moment the coarse test held marked).

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "tenax/common/result.h"
#include "tenax/termination/completeness.h"

namespace tenax {

// A point drawn over Fig. 8's grid (floor-plane coordinates), e.g. a relocalisation query.
struct GridMark {
  double x = 0.0, y = 0.0;
  cv::Scalar colour;  // BGR
};

// Fig. 8: each cell coloured by its score (red low → green high; grey: sparse; hatched: empty),
// cells outside Eq. 4's band outlined in bold, the keyframes drawn as arrows along their heading,
// then the marks as dots.
cv::Mat DrawCompletenessGrid(const DistributionResult& grid, const std::vector<PlanarKeyframe>& keyframes,
                             const std::string& title, const std::vector<GridMark>& marks = {});

// Fig. 16. t0 is subtracted from the times.
cv::Mat PlotDensityWindows(const DensityEvaluation& density, double t0, const std::string& title);
// Fig. 17.
cv::Mat PlotGridScore(const CompletenessEvaluator& evaluator, double t0, const std::string& title);

// Writes plots/completeness_grid.png, plots/density_windows.png and plots/grid_score.png.
Status WriteCompletenessPlots(const CompletenessEvaluator& evaluator, double t0, const std::string& name,
                              const std::filesystem::path& plots_dir);

}  // namespace tenax
