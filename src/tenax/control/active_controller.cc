#include "tenax/control/active_controller.h"

#include <algorithm>
#include <cmath>

namespace tenax {

const char* ControlCommand::ModeName() const {
  switch (mode) {
    case Mode::kGoal: return "goal";
    case Mode::kBlocked: return "blocked";
    case Mode::kRecovery: return "recovery";
  }
  return "?";
}

bool ActiveControllerOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(v_max > 0 && v_max <= 1.0)) return fail("v_max must be in (0, 1] m/s");
  if (!(omega_max > 0)) return fail("omega_max must be positive");
  if (!(recovery_min_deg > 0 && recovery_max_deg >= recovery_min_deg)) return fail("recovery angles must satisfy 0 < min <= max");
  if (!(free_band_width > 0 && free_band_width <= 1)) return fail("free_band_width must be in (0, 1]");
  if (!(planner.line_interval_deg > 0) || planner.lines_each_side < 0) return fail("planner lines must be positive");
  return true;
}

void ReadActiveControllerOptions(YamlFields& f, ActiveControllerOptions* o) {
  YamlFields& p = f.Child("planner");
  std::string main_line = o->planner.main_line == GoalPlannerOptions::MainLine::kPaper ? "paper" : "principal_axis";
  p.Get("main_line", &main_line);
  if (main_line == "paper") {
    o->planner.main_line = GoalPlannerOptions::MainLine::kPaper;
  } else if (main_line == "principal_axis") {
    o->planner.main_line = GoalPlannerOptions::MainLine::kPrincipalAxis;
  } else {
    p.Fail("main_line", "must be 'paper' or 'principal_axis', got '" + main_line + "'");
  }
  p.Get("line_interval_deg", &o->planner.line_interval_deg);
  p.Get("lines_each_side", &o->planner.lines_each_side);
  p.Get("min_ground_fraction", &o->planner.min_ground_fraction);
  p.Get("reachable_only", &o->planner.reachable_only);
  f.Get("v_max", &o->v_max);
  f.Get("omega_max", &o->omega_max);
  f.Get("kp", &o->kp);
  f.Get("ki", &o->ki);
  f.Get("kd", &o->kd);
  f.Get("integral_limit", &o->integral_limit);
  f.Get("goal_full_speed", &o->goal_full_speed);
  f.Get("min_free_ahead", &o->min_free_ahead);
  f.Get("free_band_width", &o->free_band_width);
  f.Get("blocked_turn_rate", &o->blocked_turn_rate);
  f.Get("recovery_rate", &o->recovery_rate);
  f.Get("recovery_min_deg", &o->recovery_min_deg);
  f.Get("recovery_max_deg", &o->recovery_max_deg);
  f.Get("weak_features", &o->weak_features);
  f.Get("weak_speed_scale", &o->weak_speed_scale);
  f.Get("weak_omega_max", &o->weak_omega_max);
  f.Get("arc_speed", &o->arc_speed);
  std::string why;
  if (!o->Check(&why)) f.Fail("v_max", why);
}

ActiveController::ActiveController(const PinholeCamera& camera, ActiveControllerOptions options)
    : camera_(camera), o_(options), planner_(options.planner), rng_(options.seed) {}

double ActiveController::FreeAhead(const cv::Mat& mask, double band_width) {
  const int w = mask.cols, h = mask.rows;
  if (w == 0 || h == 0) return 0.0;
  const int half = std::max(1, static_cast<int>(w * band_width / 2));
  const int x0 = std::max(0, w / 2 - half), x1 = std::min(w, w / 2 + half);
  int rows = 0;
  for (int y = h - 1; y >= 0; --y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    int ground = 0;
    for (int x = x0; x < x1; ++x) ground += row[x] != 0;
    if (ground < 0.9 * (x1 - x0)) break;
    ++rows;
  }
  return static_cast<double>(rows) / h;
}

ControlCommand ActiveController::Step(const cv::Mat& mask, const TrackingHealth& health, double dt) {
  ControlCommand c;
  c.weak_tracking = health.tracked_features >= 0 && health.tracked_features < o_.weak_features;
  const double omega_cap = c.weak_tracking ? std::min(o_.omega_max, o_.weak_omega_max) : o_.omega_max;
  c.plan = planner_.Plan(mask);
  c.free_ahead = FreeAhead(c.plan.has_goal && o_.planner.reachable_only ? GoalPlanner::ReachableGround(mask) : mask,
                           o_.free_band_width);

  // Algorithm 1, line 2: no ground -> recovery motion (a rotation by a random angle). A recovery
  // under way is finished first, unless plenty of ground is back after a quarter turn.
  const bool plenty = c.plan.ground_pixels > 0.1 * mask.total();
  if (!c.plan.has_goal && recovery_left_ <= 0.0) {
    std::uniform_real_distribution<double> angle(o_.recovery_min_deg, o_.recovery_max_deg);
    std::bernoulli_distribution left(0.5);
    recovery_left_ = angle(rng_) * M_PI / 180.0;
    recovery_sign_ = left(rng_) ? 1.0 : -1.0;
    ++recoveries_;
    c.recovery_started = true;
  }
  if (recovery_left_ > 0.0) {
    const double turned_so_far_ok = plenty && c.plan.has_goal && c.free_ahead >= o_.min_free_ahead;
    if (!turned_so_far_ok || recovery_left_ > M_PI) {
      const double rate = c.weak_tracking ? std::min(o_.recovery_rate, omega_cap) : o_.recovery_rate;
      recovery_left_ -= rate * dt;
      c.mode = ControlCommand::Mode::kRecovery;
      c.omega = recovery_sign_ * rate;
      c.v = 0.0;
      have_last_error_ = false;
      integral_ = 0.0;
      return c;
    }
    recovery_left_ = 0.0;
  }

  // Signed bearing of the goal: left of the image centre is positive (turn left).
  const double scale = camera_.width > 0 ? static_cast<double>(camera_.width) / mask.cols : 1.0;
  const Eigen::Vector3d ray = camera_.Unproject(c.plan.goal * scale);
  c.bearing = std::atan2(-ray.x(), ray.z());
  const double error = c.bearing;
  integral_ = std::clamp(integral_ + error * dt, -o_.integral_limit, o_.integral_limit);
  const double derivative = have_last_error_ && dt > 0 ? (error - last_error_) / dt : 0.0;
  last_error_ = error;
  have_last_error_ = true;
  double omega = std::clamp(o_.kp * error + o_.ki * integral_ + o_.kd * derivative, -omega_cap, omega_cap);

  const double goal_distance = (c.plan.goal - c.plan.origin).norm() / mask.rows;
  double v = o_.v_max * std::min(1.0, goal_distance / o_.goal_full_speed) * std::max(0.0, std::cos(error));
  if (c.free_ahead < o_.min_free_ahead) {
    // Too little free ground ahead: no forward motion, turn towards the goal.
    c.mode = ControlCommand::Mode::kBlocked;
    v = 0.0;
    const double sign = error >= 0 ? 1.0 : -1.0;
    omega = sign * std::max(std::abs(omega), std::min(o_.blocked_turn_rate, omega_cap));
    if (c.weak_tracking) v = -0.5 * o_.arc_speed;  // back off along an arc rather than spin in place
  } else if (c.weak_tracking) {
    // Weak tracking: slower, and never a pure rotation while there is room ahead.
    v = std::max(v * o_.weak_speed_scale, o_.arc_speed);
  }
  c.v = v;
  c.omega = omega;
  return c;
}

}  // namespace tenax
