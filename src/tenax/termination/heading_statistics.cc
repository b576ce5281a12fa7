#include "tenax/termination/heading_statistics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tenax {
namespace {

HeadingStats MeanAndSampleStd(const std::vector<double>& x) {
  HeadingStats s;
  s.count = static_cast<int>(x.size());
  if (x.empty()) return s;
  double sum = 0.0;
  for (double v : x) sum += v;
  s.mean = sum / x.size();
  if (x.size() < 2) return s;
  double ss = 0.0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(ss / (x.size() - 1));
  return s;
}

}  // namespace

double WrapAngle(double a) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  a = std::fmod(a, kTwoPi);
  if (a <= -std::numbers::pi) a += kTwoPi;
  if (a > std::numbers::pi) a -= kTwoPi;
  return a;
}

double SampledUniformStdDev(double interval_rad) {
  if (!(interval_rad > 0.0)) return std::numbers::pi / std::sqrt(3.0);
  std::vector<double> h;
  const int n = static_cast<int>(std::floor(2.0 * std::numbers::pi / interval_rad + 1e-9));
  for (int k = 0; k <= n; ++k) h.push_back(-std::numbers::pi + k * interval_rad);
  return MeanAndSampleStd(h).stddev;
}

double SampledUniformCircularStdDev(double interval_rad) {
  if (!(interval_rad > 0.0)) return std::numbers::pi / std::sqrt(3.0);
  std::vector<double> h;
  const int n = std::max(1, static_cast<int>(std::round(2.0 * std::numbers::pi / interval_rad)));
  for (int k = 0; k < n; ++k) h.push_back(k * 2.0 * std::numbers::pi / n);
  return CircularHeadingStats(h).stddev;
}

std::vector<double> DistinctDirections(const std::vector<double>& headings, double interval_rad) {
  const int n = std::max(1, static_cast<int>(std::round(2.0 * std::numbers::pi / interval_rad)));
  const double width = 2.0 * std::numbers::pi / n;
  std::vector<bool> seen(static_cast<size_t>(n), false);
  for (double h : headings) {
    const int k = static_cast<int>(std::lround((WrapAngle(h) + std::numbers::pi) / width)) % n;
    seen[static_cast<size_t>(k)] = true;
  }
  std::vector<double> directions;
  for (int k = 0; k < n; ++k) {
    if (seen[static_cast<size_t>(k)]) directions.push_back(WrapAngle(-std::numbers::pi + k * width));
  }
  std::sort(directions.begin(), directions.end());
  return directions;
}

HeadingStats IdealHeadingStats(HeadingStatistic statistic, double interval_rad) {
  HeadingStats s;
  s.mean = 0.0;
  s.stddev = statistic == HeadingStatistic::kLinear ? SampledUniformStdDev(interval_rad)
                                                    : SampledUniformCircularStdDev(interval_rad);
  return s;
}

HeadingStats LinearHeadingStats(const std::vector<double>& headings) {
  std::vector<double> wrapped;
  wrapped.reserve(headings.size());
  for (double h : headings) wrapped.push_back(WrapAngle(h));
  return MeanAndSampleStd(wrapped);
}

HeadingStats CircularHeadingStats(const std::vector<double>& headings) {
  HeadingStats s;
  s.count = static_cast<int>(headings.size());
  if (headings.empty()) return s;
  std::vector<double> a;
  double c = 0.0, si = 0.0;
  for (double h : headings) {
    a.push_back(WrapAngle(h));
    c += std::cos(h);
    si += std::sin(h);
  }
  const double resultant = std::hypot(c, si) / headings.size();
  std::sort(a.begin(), a.end());
  // The widest gap (the one across ±π included) is where the circle is cut.
  double widest = a.front() + 2.0 * std::numbers::pi - a.back();
  double cut = a.back() + 0.5 * widest;
  for (size_t i = 1; i < a.size(); ++i) {
    if (a[i] - a[i - 1] > widest + 1e-12) {
      widest = a[i] - a[i - 1];
      cut = a[i - 1] + 0.5 * widest;
    }
  }
  // Unrolled from the cut: every heading as an angle in (cut, cut + 2π), centred.
  std::vector<double> unrolled;
  for (double h : a) {
    double d = h - cut;
    while (d <= 0.0) d += 2.0 * std::numbers::pi;
    while (d > 2.0 * std::numbers::pi) d -= 2.0 * std::numbers::pi;
    unrolled.push_back(d);
  }
  s.stddev = MeanAndSampleStd(unrolled).stddev;
  s.mean = std::numbers::pi * resultant;
  return s;
}

HeadingStats ComputeHeadingStats(HeadingStatistic statistic, const std::vector<double>& headings) {
  return statistic == HeadingStatistic::kLinear ? LinearHeadingStats(headings) : CircularHeadingStats(headings);
}

}  // namespace tenax
