#include "tenax/control/confinement_detector.h"

#include <cmath>

#include <gtest/gtest.h>

namespace tenax {
namespace {

constexpr double kDt = 1.0 / 15.0;

// Runs `seconds` of (v(i), omega(i)) and returns the number of confinement reports.
template <typename V, typename Omega>
int Drive(ConfinementDetector& d, double seconds, V v, Omega omega) {
  int reports = 0;
  for (int i = 0; i < static_cast<int>(seconds / kDt); ++i) reports += d.Update(v(i), omega(i), kDt);
  return reports;
}

TEST(ConfinementDetector, ALimitCycleInOneSpotIsConfinedOncePerWindow) {
  // The cycle seen for three minutes in a generated world's corner: 3 s forward at 0.06 m/s, then
  // 4.3 s backing off at 0.03 m/s while turning 0.45 rad/s (112 degrees), alternately to either
  // side, so it faced the wall at 33 and 145 degrees in turn. It drives the whole time.
  auto v = [](int i) { return (i % 110) < 45 ? 0.06 : -0.029; };
  auto omega = [](int i) {
    const int phase = i % 110, cycle = i / 110;
    return phase < 45 ? 0.0 : (cycle % 2 ? -0.45 : 0.45);
  };
  ConfinementDetector d(20.0, 0.25);
  EXPECT_EQ(Drive(d, 19.5, v, omega), 0);  // the window is not full yet
  EXPECT_EQ(Drive(d, 40.0, v, omega), 2);  // then once per 20 s (at 20 and 40 s)
}

TEST(ConfinementDetector, DrivingOrALookAroundCircleIsNotConfined) {
  ConfinementDetector straight(20.0, 0.25), slow(20.0, 0.25), circle(20.0, 0.25), off(0.0, 0.25);
  auto none = [](int) { return 0.0; };
  EXPECT_EQ(Drive(
                straight, 60.0, [](int) { return 0.3; }, none),
            0);
  // The slowest forward motion the controller keeps (0.06 m/s) leaves a 0.5 m disc in 9 s.
  EXPECT_EQ(Drive(
                slow, 60.0, [](int) { return 0.06; }, none),
            0);
  // A look-around loop: radius 0.35 m at 0.12 m/s, repeated.
  EXPECT_EQ(Drive(
                circle, 60.0, [](int) { return 0.12; }, [](int) { return 0.12 / 0.35; }),
            0);
  EXPECT_EQ(Drive(
                off, 60.0, [](int) { return 0.0; }, none),
            0);
}

TEST(ConfinementDetector, TurningOnTheSpotForTheWholeWindowIsConfined) {
  ConfinementDetector d(20.0, 0.25);
  EXPECT_EQ(Drive(
                d, 21.0, [](int) { return 0.0; }, [](int) { return 0.45; }),
            1);
  // A tight circle of radius 0.13 m (0.06 m/s at 0.45 rad/s) never leaves the disc either.
  ConfinementDetector tight(20.0, 0.25);
  EXPECT_EQ(Drive(
                tight, 21.0, [](int) { return 0.06; }, [](int) { return 0.45; }),
            1);
}

}  // namespace
}  // namespace tenax
