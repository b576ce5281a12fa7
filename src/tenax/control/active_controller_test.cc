#include "tenax/control/active_controller.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace tenax {
namespace {

constexpr int kW = 160, kH = 120;
constexpr double kDt = 1.0 / 15.0;

PinholeCamera Camera() { return PinholeCamera::FromFovY(kW, kH, M_PI / 3); }

cv::Mat Floor(int horizon, int x_lo = 0, int x_hi = kW - 1) {
  cv::Mat m(kH, kW, CV_8UC1, cv::Scalar(0));
  m(cv::Rect(x_lo, horizon, x_hi - x_lo + 1, kH - horizon)).setTo(255);
  return m;
}

TEST(ActiveController, TurnsTowardsTheGoalWithTheRightSign) {
  // Open floor only on the left: the goal is left, omega positive.
  ActiveController left(Camera(), {});
  cv::Mat m = Floor(30);
  m(cv::Rect(90, 30, 70, 50)).setTo(0);
  const ControlCommand l = left.Step(m, {}, kDt);
  EXPECT_EQ(l.mode, ControlCommand::Mode::kGoal);
  EXPECT_GT(l.bearing, 0.0);
  EXPECT_GT(l.omega, 0.0);
  ActiveController right(Camera(), {});
  cv::Mat mr;
  cv::flip(m, mr, 1);
  const ControlCommand r = right.Step(mr, {}, kDt);
  EXPECT_LT(r.omega, 0.0);
  EXPECT_NEAR(r.omega, -l.omega, 0.05);
}

TEST(ActiveController, SpeedGrowsWithGoalDistanceAndIsCapped) {
  ActiveController far(Camera(), {}), near(Camera(), {});
  // A lane of floor straight ahead, long or short (wide enough at the bottom to move on).
  auto lane = [](int horizon) {
    cv::Mat m = Floor(90);
    m(cv::Rect(48, horizon, 65, kH - horizon)).setTo(255);
    return m;
  };
  const ControlCommand f = far.Step(lane(5), {}, kDt);
  const ControlCommand n = near.Step(lane(60), {}, kDt);
  EXPECT_LE(f.v, 0.3 + 1e-12);
  EXPECT_GT(f.v, 0.25);
  EXPECT_GT(n.v, 0.0);
  EXPECT_LT(n.v, f.v);
}

TEST(ActiveController, NoForwardMotionWhenTheWayAheadIsShort) {
  ActiveController c(Camera(), {});
  cv::Mat m = Floor(30);
  m(cv::Rect(50, 30, 60, 70)).setTo(0);  // an obstacle straight ahead, floor on both sides
  const ControlCommand cmd = c.Step(m, {}, kDt);
  EXPECT_EQ(cmd.mode, ControlCommand::Mode::kBlocked);
  EXPECT_EQ(cmd.v, 0.0);
  EXPECT_GE(std::abs(cmd.omega), 0.5);
}

TEST(ActiveController, NoGroundStartsASeededRandomRecoveryRotation) {
  const cv::Mat none(kH, kW, CV_8UC1, cv::Scalar(0));
  double turned[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    ActiveControllerOptions o;
    o.seed = 11;
    ActiveController c(Camera(), o);
    ControlCommand first = c.Step(none, {}, kDt);
    EXPECT_TRUE(first.recovery_started);
    EXPECT_EQ(first.mode, ControlCommand::Mode::kRecovery);
    EXPECT_EQ(first.v, 0.0);
    turned[run] = first.omega * kDt;
    int steps = 1;
    // The rotation goes on even once ground is back, until its angle is done.
    while (c.in_recovery() && steps < 1000) {
      turned[run] += c.Step(steps < 3 ? none : Floor(100, 60, 100), {}, kDt).omega * kDt;
      ++steps;
    }
    EXPECT_EQ(c.recoveries(), 1);
    EXPECT_GE(std::abs(turned[run]), M_PI / 2 - 0.1);
    EXPECT_LE(std::abs(turned[run]), 1.5 * M_PI + 0.1);
  }
  EXPECT_DOUBLE_EQ(turned[0], turned[1]);  // same seed, same angle
}

TEST(ActiveController, WeakTrackingSlowsDownAndArcsInsteadOfSpinning) {
  cv::Mat m = Floor(20);
  m(cv::Rect(100, 20, 60, 60)).setTo(0);  // goal to the left
  ActiveController healthy(Camera(), {}), weak(Camera(), {});
  const ControlCommand h = healthy.Step(m, TrackingHealth{500}, kDt);
  const ControlCommand w = weak.Step(m, TrackingHealth{20}, kDt);
  EXPECT_FALSE(h.weak_tracking);
  EXPECT_TRUE(w.weak_tracking);
  EXPECT_LT(w.v, h.v + 1e-12);
  EXPECT_LE(std::abs(w.omega), 0.45 + 1e-12);
  EXPECT_GE(w.v, 0.06 - 1e-12);  // keeps moving forward: an arc, not a spin
  // A hard turn that would be a near-spin when healthy stays an arc when weak.
  cv::Mat side(kH, kW, CV_8UC1, cv::Scalar(0));
  side(cv::Rect(0, 20, 90, 100)).setTo(255);
  side(cv::Rect(70, 20, 20, 50)).setTo(0);
  const ControlCommand ws = ActiveController(Camera(), {}).Step(side, TrackingHealth{10}, kDt);
  if (ws.mode == ControlCommand::Mode::kGoal) EXPECT_GT(ws.v, 0.0);
}

}  // namespace
}  // namespace tenax
