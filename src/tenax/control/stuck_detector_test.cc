#include "tenax/control/stuck_detector.h"

#include <gtest/gtest.h>

namespace tenax {
namespace {

constexpr double kDt = 1.0 / 15.0;

// Runs `seconds` of (v, omega(i)) and returns the number of stuck reports.
template <typename Omega>
int Drive(StuckDetector& d, double seconds, double v, Omega omega) {
  int reports = 0;
  for (int i = 0; i < static_cast<int>(seconds / kDt); ++i) reports += d.Update(v, omega(i), kDt);
  return reports;
}

TEST(StuckDetector, DitheringOnTheSpotIsStuckOncePerWindow) {
  StuckDetector d(8.0);
  // Left and right in turn, every half second, no travel.
  EXPECT_EQ(Drive(d, 7.5, 0.0, [](int i) { return (i / 8) % 2 ? 0.6 : -0.6; }), 0);  // window not full yet
  EXPECT_EQ(Drive(d, 4.0, 0.0, [](int i) { return (i / 8) % 2 ? 0.6 : -0.6; }), 1);
  EXPECT_EQ(Drive(d, 16.0, 0.0, [](int) { return 0.0; }), 2);  // standing still, twice 8 s
}

TEST(StuckDetector, SteadyTurningOrDrivingIsNotStuck) {
  StuckDetector turning(8.0), driving(8.0);
  EXPECT_EQ(Drive(turning, 30.0, 0.0, [](int) { return 0.6; }), 0);
  EXPECT_EQ(Drive(driving, 30.0, 0.1, [](int) { return 0.0; }), 0);
  StuckDetector off(0.0);
  EXPECT_EQ(Drive(off, 30.0, 0.0, [](int) { return 0.0; }), 0);
}

}  // namespace
}  // namespace tenax
