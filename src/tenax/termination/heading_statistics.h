#pragma once
// Statistics of keyframe headings (radians) for the distribution-based completeness test (paper
// Sec. 5.2, Eq. 3 and Table 2).
//
//   double ideal = SampledUniformStdDev(DegToRad(20));       // 1.964: Table 2's 20-degree row
//   HeadingStats s = LinearHeadingStats({0.1, 1.2, -2.0});   // mean and sample standard deviation
//
// Table 2 lists the standard deviation of headings sampled from −180° to 180° (both ends) at a
// fixed interval; its "ideal" row is the continuous uniform U(−π, π), σ = π/√3. The paper's
// Eq. 3 compares a cell's heading mean and spread with them. The linear statistics treat the
// heading as a number in (−π, π], as the paper does, so they depend on where the circle is cut
// (headings of 179° and −179° look widely spread). The circular variant does not: it cuts the
// circle in the middle of the widest gap between the headings and measures the spread there, and
// replaces the mean (meaningless for a uniform set) by π times the mean resultant length (0 for
// evenly spread headings, π when all headings agree).

#include <vector>

namespace tenax {

enum class HeadingStatistic { kLinear, kCircular };

struct HeadingStats {
  double mean = 0.0;    // linear: mean heading; circular: π × mean resultant length
  double stddev = 0.0;  // sample standard deviation (n − 1); 0 for a single heading
  int count = 0;
};

// The standard deviation of headings −π, −π + d, …, π (interval d > 0; Table 2: 1°, 10°, 20°,
// 30° → 1.821, 1.889, 1.964, 2.039); d <= 0 gives the continuous uniform's π/√3 = 1.814.
double SampledUniformStdDev(double interval_rad);

// The same for the circular statistic: headings spaced by d over the circle (each direction
// once), cut in the middle of a gap: the spread a perfectly covered cell reaches.
double SampledUniformCircularStdDev(double interval_rad);

// The reference (mean, standard deviation) of a cell covered at the interval, for the statistic.
HeadingStats IdealHeadingStats(HeadingStatistic statistic, double interval_rad);

// Mean and sample standard deviation of headings in (−π, π] (wrapped first). Empty: count 0.
HeadingStats LinearHeadingStats(const std::vector<double>& headings);
// The rotation-invariant variant described above.
HeadingStats CircularHeadingStats(const std::vector<double>& headings);
HeadingStats ComputeHeadingStats(HeadingStatistic statistic, const std::vector<double>& headings);

// The distinct directions among `headings` at the interval (> 0): the circle is cut into
// round(2π / interval) equal bins centred at −π + k·interval, the reference samples of Table 2,
// and every bin some heading falls in gives its centre once (sorted). Why: one keyframe "covers a
// certain range" (paper Sec. 5.2), so what a cell has is the set of directions it was seen from;
// ten keyframes of one pass in one direction are still one direction.
std::vector<double> DistinctDirections(const std::vector<double>& headings, double interval_rad);

// Wraps an angle into (−π, π].
double WrapAngle(double a);

}  // namespace tenax
