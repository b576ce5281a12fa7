#include "tenax/termination/heading_statistics.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace tenax {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Paper Table 2: the standard deviation of headings sampled over −180°…180° at each interval.
TEST(HeadingStatistics, ReproducesTable2) {
  EXPECT_NEAR(SampledUniformStdDev(0.0), 1.814, 5e-4);  // ideal U(−π, π): π/√3
  EXPECT_NEAR(SampledUniformStdDev(1 * kDeg), 1.821, 5e-4);
  EXPECT_NEAR(SampledUniformStdDev(10 * kDeg), 1.889, 5e-4);
  EXPECT_NEAR(SampledUniformStdDev(20 * kDeg), 1.964, 5e-4);
  EXPECT_NEAR(SampledUniformStdDev(30 * kDeg), 2.039, 5e-4);
  // And their means are 0.
  std::vector<double> h;
  for (int k = -9; k <= 9; ++k) h.push_back(k * 20 * kDeg + (k == -9 ? 1e-9 : 0.0));  // −180° stays −180°
  const HeadingStats s = LinearHeadingStats(h);
  EXPECT_NEAR(s.mean, 0.0, 1e-9);
  EXPECT_NEAR(s.stddev, 1.964, 5e-4);
}

TEST(HeadingStatistics, DistinctDirectionsAtTheInterval) {
  // Bins of 20° centred at Table 2's samples: 9.9° is still 0°'s, 10.1° is 20°'s; −180° and 180°
  // are one direction (given as 180°).
  const std::vector<double> d =
      DistinctDirections({0.0, 0.02, 9.9 * kDeg, 10.1 * kDeg, -179 * kDeg, 179.5 * kDeg, 0.0}, 20 * kDeg);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_NEAR(d[0], 0.0, 1e-12);
  EXPECT_NEAR(d[1], 20 * kDeg, 1e-12);
  EXPECT_NEAR(d[2], std::numbers::pi, 1e-12);
  // Every direction once, however many keyframes face it.
  std::vector<double> many;
  for (int k = 0; k < 36 * 5; ++k) many.push_back(k * 10 * kDeg + 0.01 * (k % 3));
  EXPECT_EQ(DistinctDirections(many, 20 * kDeg).size(), 18u);
  EXPECT_TRUE(DistinctDirections({}, 20 * kDeg).empty());
}

TEST(HeadingStatistics, SingleAndEmpty) {
  EXPECT_EQ(LinearHeadingStats({}).count, 0);
  const HeadingStats one = LinearHeadingStats({0.5});
  EXPECT_EQ(one.count, 1);
  EXPECT_DOUBLE_EQ(one.mean, 0.5);
  EXPECT_DOUBLE_EQ(one.stddev, 0.0);
  EXPECT_NEAR(CircularHeadingStats({0.5}).mean, std::numbers::pi, 1e-12);  // all agree
  EXPECT_DOUBLE_EQ(CircularHeadingStats({0.5}).stddev, 0.0);
}

TEST(HeadingStatistics, LinearWrapsBeforeAveraging) {
  const HeadingStats s = LinearHeadingStats({3 * std::numbers::pi / 2});  // = −π/2
  EXPECT_NEAR(s.mean, -std::numbers::pi / 2, 1e-12);
}

// Headings either side of ±180° look widely spread to the linear statistic; the circular one sees
// two nearby directions, wherever the circle is cut.
TEST(HeadingStatistics, CircularIsInvariantToRotation) {
  const std::vector<double> near_pi = {179 * kDeg, -179 * kDeg, 178 * kDeg};
  EXPECT_GT(LinearHeadingStats(near_pi).stddev, 2.0);
  const HeadingStats c = CircularHeadingStats(near_pi);
  EXPECT_LT(c.stddev, 2 * kDeg);
  EXPECT_NEAR(c.mean, std::numbers::pi, 1e-3);
  std::vector<double> spread = {0.1, 1.3, 2.0, -2.5, -0.7};
  const HeadingStats a = CircularHeadingStats(spread);
  for (double rot : {0.7, 2.0, -3.0}) {
    std::vector<double> r;
    for (double h : spread) r.push_back(WrapAngle(h + rot));
    const HeadingStats b = CircularHeadingStats(r);
    EXPECT_NEAR(a.stddev, b.stddev, 1e-9);
    EXPECT_NEAR(a.mean, b.mean, 1e-9);
  }
}

TEST(HeadingStatistics, CircularIdealOfEvenHeadings) {
  // 18 directions 20° apart: no resultant, and the spread of a perfectly covered circle.
  std::vector<double> h;
  for (int k = 0; k < 18; ++k) h.push_back(k * 20 * kDeg);
  const HeadingStats s = CircularHeadingStats(h);
  EXPECT_NEAR(s.mean, 0.0, 1e-9);
  EXPECT_NEAR(s.stddev, SampledUniformCircularStdDev(20 * kDeg), 1e-9);
  EXPECT_NEAR(s.stddev, 1.8636, 5e-4);
}

TEST(HeadingStatistics, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(WrapAngle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(WrapAngle(0.3 - 4 * std::numbers::pi), 0.3, 1e-12);
}

}  // namespace
}  // namespace tenax
