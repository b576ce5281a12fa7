#pragma once
// The active controller of the paper's Algorithm 1: from a ground mask (and, beyond the paper,
// the VLM's tracking health) to a (v, omega) command, with no localization. Goal from the image
// planner (Alg. 2); signed bearing error -> PID on omega; v grows with the goal's distance in the
// image, capped at v_max; no forward motion while the free ground straight ahead is too short;
// no ground at all -> a recovery rotation by a seeded random angle.
//
//   ActiveController controller(camera, ActiveControllerOptions{});
//   ControlCommand c = controller.Step(mask, TrackingHealth{}, 1.0 / 15.0);
//   robot.SetCommand(c.v, c.omega);
//
// Stateful (PID memory, an ongoing recovery), deterministic per seed; one caller.

#include <cstdint>
#include <random>
#include <string>

#include <opencv2/core.hpp>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/common/yaml_fields.h"
#include "tenax/control/goal_planner.h"

namespace tenax {

// What the VLM says about tracking; tracked_features < 0 means unknown (no VLM in the loop).
struct TrackingHealth {
  int tracked_features = -1;
};

struct ActiveControllerOptions {
  GoalPlannerOptions planner;
  double v_max = 0.3;              // m/s, the paper's cap
  double omega_max = 1.0;          // rad/s
  double kp = 1.5, ki = 0.05, kd = 0.1;  // PID on the bearing error (rad -> rad/s)
  double integral_limit = 0.5;     // |integral of error| cap, rad s
  double goal_full_speed = 0.55;   // goal distance from o_image (fraction of image height) for v_max
  double min_free_ahead = 0.30;    // free ground straight ahead (fraction of image height) to move on
  double free_band_width = 0.35;   // width of the straight-ahead band (fraction of image width)
  double blocked_turn_rate = 0.6;  // rad/s when turning towards the goal without moving forward
  double recovery_rate = 0.8;      // rad/s of the recovery rotation
  double recovery_min_deg = 90.0;  // the random recovery angle is uniform in [min, max], random sign
  double recovery_max_deg = 270.0;
  int weak_features = 80;          // fewer tracked features than this is weak tracking
  double weak_speed_scale = 0.5;   // v scale while weak
  double weak_omega_max = 0.45;    // rad/s cap while weak (arcs, not spins)
  double arc_speed = 0.06;         // m/s kept while turning hard with weak tracking
  uint64_t seed = 0;

  bool Check(std::string* why) const;
};

void ReadActiveControllerOptions(YamlFields& fields, ActiveControllerOptions* options);

struct ControlCommand {
  enum class Mode { kGoal, kBlocked, kRecovery } mode = Mode::kGoal;
  double v = 0.0;        // m/s
  double omega = 0.0;    // rad/s, positive = left
  double bearing = 0.0;  // the goal's bearing, rad, positive = left
  double free_ahead = 0.0;  // free ground straight ahead, fraction of image height
  bool weak_tracking = false;
  bool recovery_started = false;  // a new recovery began at this step
  GoalPlan plan;
  const char* ModeName() const;
};

class ActiveController {
 public:
  // `camera` gives the pixel -> bearing mapping (masks may be any size: pixels are rescaled).
  ActiveController(const PinholeCamera& camera, ActiveControllerOptions options);

  // One control step for a mask (CV_8UC1, non-zero = ground) and the time since the last step.
  ControlCommand Step(const cv::Mat& mask, const TrackingHealth& health, double dt);

  int recoveries() const { return recoveries_; }
  bool in_recovery() const { return recovery_left_ > 0.0; }

  // The free ground straight ahead of a mask: the fraction of the image height, from the bottom
  // row up, over which the central band (band_width of the width) stays at least 90 % ground.
  static double FreeAhead(const cv::Mat& mask, double band_width);

 private:
  PinholeCamera camera_;
  ActiveControllerOptions o_;
  GoalPlanner planner_;
  std::mt19937_64 rng_;
  double integral_ = 0.0;
  double last_error_ = 0.0;
  bool have_last_error_ = false;
  double recovery_left_ = 0.0;  // radians still to turn
  double recovery_sign_ = 1.0;
  int recoveries_ = 0;
};

}  // namespace tenax
