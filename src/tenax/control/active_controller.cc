#include "tenax/control/active_controller.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

namespace tenax {

const char* ControlCommand::ModeName() const {
  switch (mode) {
    case Mode::kGoal: return "goal";
    case Mode::kBlocked: return "blocked";
    case Mode::kRecovery: return "recovery";
    case Mode::kLoop:
      return "loop";
    case Mode::kWall:
      return "wall";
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
  if (!(recovery_min_deg > 0 && recovery_max_deg >= recovery_min_deg))
    return fail("recovery_max_deg must be >= recovery_min_deg > 0");
  if (!(camera_height_m > 0.02)) return fail("camera_height_m must be positive");
  if (!(reorient_min_s >= 0 && reorient_max_s >= reorient_min_s))
    return fail("reorient_max_s must be >= reorient_min_s >= 0");
  if (!(loop_min_s >= 0 && loop_max_s >= loop_min_s)) return fail("loop_max_s must be >= loop_min_s >= 0");
  if (loop_max_s > 0 && !(loop_radius_m > 0 && loop_speed > 0 && loop_speed <= v_max)) {
    return fail("loop_speed must be in (0, v_max] and loop_radius_m positive for look-around loops");
  }
  if (!(loop_weak_features <= weak_features)) return fail("loop_weak_features must be <= weak_features");
  if (!(loop_keep_free_m >= 0 && loop_free_ahead_m >= loop_keep_free_m)) {
    return fail("loop_free_ahead_m must be >= loop_keep_free_m >= 0");
  }
  if (!(camera_pitch_deg > 0 && camera_pitch_deg < 80)) return fail("camera_pitch_deg must be in (0, 80): the floor must be seen");
  if (!(min_obstacle_height_m >= 0 && min_obstacle_height_m < camera_height_m)) {
    return fail("min_obstacle_height_m must be in [0, camera_height_m)");
  }
  if (!(min_free_ahead_m >= 0 && slow_free_ahead_m >= min_free_ahead_m))
    return fail("slow_free_ahead_m must be >= min_free_ahead_m >= 0");
  if (!(uncertain_foot_rows >= 0 && uncertain_foot_rows < 1)) return fail("uncertain_foot_rows must be in [0, 1)");
  if (!(trap_radius_m >= 0)) return fail("trap_radius_m must be >= 0");
  if (!(trap_release_m >= 0)) return fail("trap_release_m must be >= 0");
  if (!(planner.line_interval_deg > 0) || planner.lines_each_side < 0)
    return fail("planner lines must be positive (line_interval_deg > 0, lines_each_side >= 0)");
  if (!(confined_window_s >= 0)) return fail("confined_window_s must be >= 0 (0 disables)");
  if (confined_window_s > 0 && !(confined_radius_m > 0)) return fail("confined_radius_m must be positive");
  if (!(escape_free_ahead_m >= 0 && escape_drive_m >= 0))
    return fail("escape_free_ahead_m and escape_drive_m must be >= 0");
  if (!(wall_after_min_s >= 0 && wall_after_max_s >= wall_after_min_s))
    return fail("wall_after_max_s must be >= wall_after_min_s >= 0");
  if (wall_after_max_s > 0) {
    if (!(wall_spell_min_s > 0 && wall_spell_max_s >= wall_spell_min_s))
      return fail("wall_spell_max_s must be >= wall_spell_min_s > 0");
    if (!(wall_speed > 0 && wall_speed <= v_max)) return fail("wall_speed must be in (0, v_max]");
    if (!(wall_kp > 0 && wall_approach_s >= 0)) return fail("wall_kp must be positive and wall_approach_s >= 0");
    if (!(wall_island_turn_rad >= 0 && wall_lap_return_m >= 0))
      return fail("wall_island_turn_rad and wall_lap_return_m must be >= 0");
    if (!(wall.distance_m > robot_radius_m && wall.range_m > wall.distance_m && wall.gain >= 0 && wall.away_gain >= 0 &&
          wall.max_toward_rad >= 0 && wall.max_away_rad >= 0 && wall.side_tolerance_m >= 0 && wall.lookahead_m >= 0)) {
      return fail(
          "wall distance_m must exceed robot_radius_m, range_m distance_m; gain, away_gain, max_toward_rad, "
          "max_away_rad, side_tolerance_m, lookahead_m >= 0");
    }
  }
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
  std::string metric = o->planner.goal_metric == GoalPlannerOptions::GoalMetric::kForward ? "forward" : "paper";
  p.Get("goal_metric", &metric);
  if (metric == "forward") {
    o->planner.goal_metric = GoalPlannerOptions::GoalMetric::kForward;
  } else if (metric == "paper") {
    o->planner.goal_metric = GoalPlannerOptions::GoalMetric::kPaperEuclidean;
  } else {
    p.Fail("goal_metric", "must be 'forward' or 'paper', got '" + metric + "'");
  }
  p.Get("line_interval_deg", &o->planner.line_interval_deg);
  p.Get("lines_each_side", &o->planner.lines_each_side);
  p.Get("min_ground_fraction", &o->planner.min_ground_fraction);
  p.Get("reachable_only", &o->planner.reachable_only);
  p.Get("goal_edge_clearance", &o->planner.goal_edge_clearance);
  f.Get("v_max", &o->v_max);
  f.Get("omega_max", &o->omega_max);
  f.Get("kp", &o->kp);
  f.Get("ki", &o->ki);
  f.Get("kd", &o->kd);
  f.Get("integral_limit", &o->integral_limit);
  f.Get("goal_full_speed", &o->goal_full_speed);
  f.Get("camera_height_m", &o->camera_height_m);
  f.Get("camera_pitch_deg", &o->camera_pitch_deg);
  f.Get("camera_forward_m", &o->camera_forward_m);
  f.Get("robot_radius_m", &o->robot_radius_m);
  f.Get("corridor_margin_m", &o->corridor_margin_m);
  f.Get("min_obstacle_height_m", &o->min_obstacle_height_m);
  f.Get("min_free_ahead_m", &o->min_free_ahead_m);
  f.Get("slow_free_ahead_m", &o->slow_free_ahead_m);
  f.Get("fill_holes_px", &o->fill_holes_px);
  f.Get("uncertain_foot_rows", &o->uncertain_foot_rows);
  f.Get("trap_radius_m", &o->trap_radius_m);
  f.Get("trap_release_m", &o->trap_release_m);
  f.Get("use_free_floor", &o->use_free_floor);
  f.Get("blocked_turn_rate", &o->blocked_turn_rate);
  f.Get("recovery_rate", &o->recovery_rate);
  f.Get("recovery_min_deg", &o->recovery_min_deg);
  f.Get("recovery_max_deg", &o->recovery_max_deg);
  f.Get("reorient_min_s", &o->reorient_min_s);
  f.Get("reorient_max_s", &o->reorient_max_s);
  f.Get("loop_min_s", &o->loop_min_s);
  f.Get("loop_max_s", &o->loop_max_s);
  f.Get("loop_radius_m", &o->loop_radius_m);
  f.Get("loop_speed", &o->loop_speed);
  f.Get("loop_free_ahead_m", &o->loop_free_ahead_m);
  f.Get("loop_keep_free_m", &o->loop_keep_free_m);
  f.Get("loop_wanted_min_s", &o->loop_wanted_min_s);
  f.Get("loop_weak_features", &o->loop_weak_features);
  f.Get("stuck_window_s", &o->stuck_window_s);
  f.Get("confined_window_s", &o->confined_window_s);
  f.Get("confined_radius_m", &o->confined_radius_m);
  f.Get("escape_free_ahead_m", &o->escape_free_ahead_m);
  f.Get("escape_drive_m", &o->escape_drive_m);
  YamlFields& w = f.Child("wall");
  w.Get("distance_m", &o->wall.distance_m);
  w.Get("range_m", &o->wall.range_m);
  w.Get("gain", &o->wall.gain);
  w.Get("away_gain", &o->wall.away_gain);
  w.Get("max_toward_rad", &o->wall.max_toward_rad);
  w.Get("max_away_rad", &o->wall.max_away_rad);
  w.Get("side_tolerance_m", &o->wall.side_tolerance_m);
  w.Get("lookahead_m", &o->wall.lookahead_m);
  f.Get("wall_after_min_s", &o->wall_after_min_s);
  f.Get("wall_after_max_s", &o->wall_after_max_s);
  f.Get("wall_spell_min_s", &o->wall_spell_min_s);
  f.Get("wall_spell_max_s", &o->wall_spell_max_s);
  f.Get("wall_approach_s", &o->wall_approach_s);
  f.Get("wall_speed", &o->wall_speed);
  f.Get("wall_kp", &o->wall_kp);
  f.Get("wall_loops", &o->wall_loops);
  f.Get("wall_alternate_sides", &o->wall_alternate_sides);
  f.Get("wall_island_turn_rad", &o->wall_island_turn_rad);
  f.Get("wall_lap_return_m", &o->wall_lap_return_m);
  f.Get("wall_search_arc", &o->wall_search_arc);
  f.Get("weak_features", &o->weak_features);
  f.Get("weak_speed_scale", &o->weak_speed_scale);
  f.Get("weak_omega_max", &o->weak_omega_max);
  f.Get("arc_speed", &o->arc_speed);
  std::string why;
  if (!o->Check(&why)) {
    // Check's messages begin with the option they blame: the error names it (and its line).
    f.Fail(why.substr(0, why.find(' ')), why);
  }
}

ActiveController::ActiveController(const PinholeCamera& camera, ActiveControllerOptions options)
    : memory_(options.memory),
      floor_(options.free_floor),
      camera_(camera),
      o_(options),
      planner_(options.planner),
      rng_(options.seed),
      stuck_(options.stuck_window_s),
      confined_(options.confined_window_s, options.confined_radius_m) {}

void ActiveController::PrepareRows(int w, int h) const {
  if (w == rows_w_ && h == rows_h_) return;
  rows_w_ = w;
  rows_h_ = h;
  row_first_floor_ = h;
  row_distance_.assign(h, -1.0);
  row_t_.assign(h, -1.0);
  row_u0_.assign(h, 0);
  row_u1_.assign(h, 0);
  const double sx = camera_.width > 0 ? static_cast<double>(camera_.width) / w : 1.0;
  const double sy = camera_.height > 0 ? static_cast<double>(camera_.height) / h : 1.0;
  const double pitch = o_.camera_pitch_deg * M_PI / 180.0;
  const double half = o_.robot_radius_m + o_.corridor_margin_m;
  for (int v = 0; v < h; ++v) {
    // The ray through the row's centre column, in the base frame (x forward, z up): camera z axis
    // (cos p, 0, -sin p), image-down axis (-sin p, 0, -cos p).
    const double yn = camera_.Unproject({camera_.cx, (v + 0.5) * sy - 0.5}).y();
    const double down = std::sin(pitch) + yn * std::cos(pitch);
    if (down <= 1e-6) continue;  // at or above the horizon: no floor
    const double t = o_.camera_height_m / down;
    row_t_[v] = t;
    row_first_floor_ = std::min(row_first_floor_, v);
    row_distance_[v] = t * (std::cos(pitch) - yn * std::sin(pitch)) + o_.camera_forward_m;
    // Lateral offset Y = -t x_n: the corridor |Y| <= half spans |x_n| <= half / t.
    const double du = camera_.fx * half / t / sx;
    row_u0_[v] = std::max(0, static_cast<int>(std::floor(camera_.cx / sx - du)));
    row_u1_[v] = std::min(w, static_cast<int>(std::ceil(camera_.cx / sx + du)));
  }
}

double ActiveController::FreeAhead(const cv::Mat& mask) const {
  if (mask.empty()) return 0.0;
  return FreeAheadOf(StandingObstacles(mask));
}

double ActiveController::FreeAheadOf(const cv::Mat& obstacles) const {
  PrepareRows(obstacles.cols, obstacles.rows);
  double free = 0.0;
  for (int y = obstacles.rows - 1; y >= 0; --y) {
    if (row_distance_[y] < 0) break;
    const int x0 = row_u0_[y], x1 = row_u1_[y];
    if (x1 <= x0) break;
    const uint8_t* row = obstacles.ptr<uint8_t>(y);
    int clear = 0;
    for (int x = x0; x < x1; ++x) clear += row[x] == 0;
    if (clear < 0.9 * (x1 - x0)) break;
    free = row_distance_[y];
  }
  return free;
}

cv::Mat ActiveController::StandingObstacles(const cv::Mat& mask) const {
  PrepareRows(mask.cols, mask.rows);
  // Obstacles are non-ground regions of at least 3 x 3 pixels: an opening removes the specks a
  // segmenter leaves on open floor.
  cv::Mat obstacle = mask == 0;
  cv::morphologyEx(obstacle, obstacle, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  // Things that stand up: keep the non-ground regions that reach above the horizon, or whose rows
  // could be the front of an upright object of at least min_obstacle_height_m at the region's lowest
  // row. The ray through the top row meets a vertical face at the lowest row's floor distance d_b
  // at height h (1 - d_b / d_t), with h the camera height and d_t the top row's floor distance. A
  // flat blob surrounded by floor that is lower than that is a segmentation error (a dark or glossy
  // patch, a shadow) or a mark on the floor: it must neither stop the robot nor be remembered.
  int horizon = 0;
  while (horizon < mask.rows && row_t_[horizon] <= 0) ++horizon;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(obstacle, labels, stats, centroids, 8, CV_32S);
  std::vector<uint8_t> keep(n, 0);
  for (int l = 1; l < n; ++l) {
    const int top = stats.at<int>(l, cv::CC_STAT_TOP), bottom = top + stats.at<int>(l, cv::CC_STAT_HEIGHT) - 1;
    if (top <= horizon) {
      keep[l] = 1;
      continue;
    }
    const double d_t = row_distance_[top] - o_.camera_forward_m, d_b = row_distance_[bottom] - o_.camera_forward_m;
    keep[l] = o_.camera_height_m * (1.0 - d_b / d_t) >= o_.min_obstacle_height_m;
  }
  for (int y = 0; y < mask.rows; ++y) {
    const int* lab = labels.ptr<int>(y);
    uint8_t* o = obstacle.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) o[x] = keep[lab[x]] ? 255 : 0;
  }
  return obstacle;
}

bool ActiveController::FloorPoint(const cv::Mat& mask, int u, int v, Eigen::Vector2d* p_B) const {
  PrepareRows(mask.cols, mask.rows);
  if (v < 0 || v >= mask.rows || row_t_[v] <= 0) return false;
  const double sx = camera_.width > 0 ? static_cast<double>(camera_.width) / mask.cols : 1.0;
  const double xn = (((u + 0.5) * sx - 0.5) - camera_.cx) / camera_.fx;
  *p_B = Eigen::Vector2d(row_distance_[v], -row_t_[v] * xn);
  return true;
}

bool ActiveController::SeenFree(const cv::Mat& obstacles, const Eigen::Vector2d& p_B) const {
  PrepareRows(obstacles.cols, obstacles.rows);
  // Rows below the horizon see the floor ever nearer: find the row whose distance is nearest.
  const int first = row_first_floor_;
  const int last = obstacles.rows - 1;
  if (first > last || p_B.x() > row_distance_[first] || p_B.x() < row_distance_[last]) return false;
  int lo = first, hi = last;  // row_distance_ falls from lo to hi
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (row_distance_[mid] >= p_B.x() ? lo : hi) = mid;
  }
  const int v = row_distance_[lo] - p_B.x() < p_B.x() - row_distance_[hi] ? lo : hi;
  const double sx = camera_.width > 0 ? static_cast<double>(camera_.width) / obstacles.cols : 1.0;
  const double xn = -p_B.y() / row_t_[v];
  const int u = static_cast<int>(std::lround((xn * camera_.fx + camera_.cx + 0.5) / sx - 0.5));
  if (u < 0 || u >= obstacles.cols || v - 2 < first) return false;
  for (int r = v - 2; r <= v; ++r) {
    if (obstacles.at<uint8_t>(r, u)) return false;
  }
  return true;
}

std::vector<Eigen::Vector2d> ActiveController::ObstacleFeet(const cv::Mat& obstacle,
                                                            std::vector<Eigen::Vector2d>* seen_feet) const {
  std::vector<Eigen::Vector2d> feet;
  PrepareRows(obstacle.cols, obstacle.rows);
  const int lowest_certain = obstacle.rows - 1 - static_cast<int>(std::lround(o_.uncertain_foot_rows * obstacle.rows));
  for (int u = 1; u < obstacle.cols; u += 2) {
    int v = obstacle.rows - 1;
    while (v >= 0 && !obstacle.at<uint8_t>(v, u)) --v;
    if (v < 0 || row_t_[v] <= 0) continue;  // ground up to the horizon: no obstacle in this column
    Eigen::Vector2d p;
    if (!FloorPoint(obstacle, u, v, &p) || p.x() >= 2.5) continue;
    feet.push_back(p);
    if (seen_feet) seen_feet->push_back(p);
    // An obstacle in the bottom row goes on below the view: its foot is somewhere in the blind
    // zone between the body and that row's floor point (a crate approached from the side and then
    // faced from 0.33 m, when the bottom row sees the floor at 0.43 m, was remembered 10 cm too
    // far and then hit while driving past its corner). Remember the whole stretch of the bearing.
    // So for a foot in the lowest rows, which the segmenter may have put too high; held on one
    // spot (trap_radius_m), not over floor seen free.
    if (v >= lowest_certain) {
      const double clearance = o_.robot_radius_m + o_.memory_margin_m;
      const double range = p.norm();
      const bool skip_seen = trapped_left_m_ > 0.0;
      auto guess = [&](double d) {
        const Eigen::Vector2d q = p * (d / range);
        if (!skip_seen || !floor_.IsFree(odometry_, q)) feet.push_back(q);
      };
      for (double d = range - 0.05; d > clearance; d -= 0.05) guess(d);
      if (range > clearance) guess(clearance);
    }
  }
  return feet;
}

std::vector<Eigen::Vector2d> ActiveController::SeenFloor(const cv::Mat& obstacles) const {
  PrepareRows(obstacles.cols, obstacles.rows);
  std::vector<Eigen::Vector2d> floor;
  const int bottom = obstacles.rows - 1;
  const Eigen::Vector2d camera_B(o_.camera_forward_m, 0.0);
  for (int u = 0; u < obstacles.cols; u += 2) {
    for (int v = bottom; v >= row_first_floor_; --v) {
      Eigen::Vector2d p;
      if (!FloorPoint(obstacles, u, v, &p) || p.x() >= 2.5) break;
      if (!obstacles.at<uint8_t>(v, u)) floor.push_back(p);
    }
    Eigen::Vector2d p;
    if (obstacles.at<uint8_t>(bottom, u) || !FloorPoint(obstacles, u, bottom, &p)) continue;
    // Below a clear bottom row: anything standing there taller than a small step would hide that
    // row (the camera is 0.35 m up), so the stretch back to below the camera is seen free as well.
    const double range = (p - camera_B).norm();
    for (double d = range - 0.05; d > 0.0; d -= 0.05) floor.push_back(camera_B + (p - camera_B) * (d / range));
  }
  return floor;
}

std::optional<Eigen::Vector2d> ActiveController::UnseenFloorOnArc(double v, double omega) const {
  const double radius = o_.robot_radius_m + o_.memory_margin_m;
  const double horizon = o_.memory_horizon_s;
  const int steps = ArcSamples(v, omega, horizon);
  for (int i = 1; i <= steps; ++i) {
    const double t = horizon * i / steps, th = omega * t;
    const Eigen::Vector2d pos = ArcDisplacement(v, omega, t);
    // The leading half of the body's rim (the back half when reversing), every 30 deg.
    for (int k = -2; k <= 2; ++k) {
      const double a = th + (v < 0.0 ? M_PI : 0.0) + k * M_PI / 6.0;
      const Eigen::Vector2d p = pos + radius * Eigen::Vector2d(std::cos(a), std::sin(a));
      if (p.norm() > radius && !floor_.IsFree(odometry_, p)) return p;
    }
  }
  return std::nullopt;
}

void ActiveController::StartTurn(TurnKind kind) {
  std::uniform_real_distribution<double> angle(o_.recovery_min_deg, o_.recovery_max_deg);
  std::bernoulli_distribution left(0.5);
  recovery_left_ = angle(rng_) * M_PI / 180.0;
  recovery_sign_ = left(rng_) ? 1.0 : -1.0;
  // An escape turns up to a whole circle, to stop at the first long corridor (see Step).
  if (kind == TurnKind::kEscape) recovery_left_ = 2.0 * M_PI;
  turn_kind_ = kind;
  escape_left_m_ = 0.0;
}

void ActiveController::NoteTurnOutOfASpot(ControlCommand* c) {
  const Eigen::Vector2d at = odometry_.position();
  if (o_.use_memory && o_.use_free_floor && o_.trap_release_m > 0.0 && last_spot_turn_at_ &&
      (at - *last_spot_turn_at_).norm() < o_.trap_radius_m) {
    trapped_left_m_ = o_.trap_release_m;
    ++traps_;
    c->trap_started = true;
    memory_.ForgetIf([&](const Eigen::Vector2d& p) { return floor_.IsFree(odometry_, p); });
  }
  last_spot_turn_at_ = at;
}

void ActiveController::EndWallSpell(ControlCommand* c, const char* reason) {
  wall_left_s_ = 0.0;
  wall_corner_turn_ = false;
  c->wall_ended = true;
  c->wall_end_reason = reason;
  if (wall_contact_) c->wall_from_contact_m = (odometry_.position() - *wall_contact_).norm();
  wall_contact_.reset();
}

bool ActiveController::SteerAlongWall(const cv::Mat& obstacles, double dt, double omega_cap, ControlCommand* c,
                                      double* v, double* omega) {
  c->wall_side = static_cast<int>(wall_side_);
  const std::optional<WallFollowing> w =
      FollowWall(o_.use_memory ? memory_.Points() : ObstacleFeet(obstacles), wall_side_, o_.wall);
  if (!w) {
    if ((wall_approach_left_s_ -= dt) <= 0.0) {
      ++wall_spells_no_wall_;
      EndWallSpell(c, "no wall");
      return false;
    }
    // Searched for only until the spell's net turn towards the wall reaches pi: along a room's
    // boundary it stays within that (see wall_island_turn_rad), and beyond it the robot is
    // rounding an island whose near side the memory no longer holds — an arc towards it ran into
    // it (generated 507 by day, docs/CONTROL.md).
    if (!o_.wall_search_arc || !wall_contact_ || wall_side_ * wall_turned_ >= M_PI) return false;
    c->mode = ControlCommand::Mode::kWall;
    *v = o_.wall_speed;
    *omega = std::clamp(wall_side_ * o_.wall_speed / o_.wall.distance_m, -omega_cap, omega_cap);
    wall_turned_ += last_omega_ * dt;  // still the spell's heading, as at the wall
    have_last_error_ = false;
    integral_ = 0.0;
    return true;
  }
  // An inside corner: blocked by the wall ahead, the robot turns away from the followed side
  // until the way is free and the follower no longer asks for more of a turn back towards the
  // wall than its distance term; otherwise the wall it just left (now behind it on that side)
  // turned it straight back into the corner: blocked, turn, back, blocked, stuck.
  if (c->free_ahead < o_.min_free_ahead_m) {
    wall_corner_turn_ = true;
  } else if (wall_side_ * w->error <= o_.wall.max_toward_rad + 0.05) {
    wall_corner_turn_ = false;
  }
  if (wall_corner_turn_) {
    c->mode = ControlCommand::Mode::kBlocked;
    *v = 0.0;
    *omega = TurnOnTheSpot(&blocked_sign_, -wall_side_, 0.0, omega_cap);
  } else {
    c->mode = ControlCommand::Mode::kWall;
    *omega = std::clamp(o_.wall_kp * w->error, -omega_cap, omega_cap);
    *v = o_.wall_speed * std::max(0.0, std::cos(w->error));
  }
  // The PID's memory is of the goal: it starts afresh after the spell.
  have_last_error_ = false;
  integral_ = 0.0;
  wall_left_s_ -= dt;
  // The lap: the command held over the last period, counted at the wall (a robot that sets out
  // from the middle of a small room, walls within range on every side, turns a circle before it
  // gets there).
  if (w->clearance_m <= o_.wall.distance_m + 0.3) {
    wall_turned_ += last_omega_ * dt;
    if (!wall_contact_) wall_contact_ = odometry_.position();
  }
  const bool back = o_.wall_lap_return_m <= 0.0 ||
                    (wall_contact_ && (odometry_.position() - *wall_contact_).norm() <= o_.wall_lap_return_m);
  if (o_.wall_island_turn_rad > 0.0 && wall_side_ * wall_turned_ >= o_.wall_island_turn_rad) {
    EndWallSpell(c, "island");
  } else if (std::abs(wall_turned_) >= 2.0 * M_PI && back) {
    EndWallSpell(c, "lap");
  } else if (wall_left_s_ <= 0.0) {
    EndWallSpell(c, "time");
  }
  return true;
}

bool ActiveController::ArcIsFree(double v, double omega) const {
  return memory_.ArcIsFree(v, omega, o_.memory_horizon_s, o_.robot_radius_m + o_.memory_margin_m);
}

double ActiveController::TurnOnTheSpot(double* side, double toward, double omega, double omega_cap) const {
  if (*side == 0.0) *side = toward >= 0 ? 1.0 : -1.0;
  return *side * std::max(std::abs(omega), std::min(o_.blocked_turn_rate, omega_cap));
}

double ActiveController::CorridorSpeedFactor(double free_ahead) const {
  return std::clamp((free_ahead - o_.min_free_ahead_m) / std::max(o_.slow_free_ahead_m - o_.min_free_ahead_m, 1e-6),
                    0.25, 1.0);
}

ControlCommand ActiveController::Scripted(ControlCommand c, ControlCommand::Mode mode, double v, double omega) {
  c.mode = mode;
  c.v = v;
  c.omega = omega;
  have_last_error_ = false;  // the PID starts afresh when goal driving resumes
  integral_ = 0.0;
  last_v_ = v;
  last_omega_ = omega;
  return c;
}

ControlCommand ActiveController::Step(const cv::Mat& mask_in, const TrackingHealth& health, double dt) {
  ControlCommand c;
  cv::Mat mask = mask_in;
  if (o_.fill_holes_px > 0) {
    const int k = 2 * o_.fill_holes_px + 1;
    cv::morphologyEx(mask_in, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
  }
  const cv::Mat obstacles = StandingObstacles(mask);
  odometry_.Move(last_v_, last_omega_, dt);
  if (o_.use_memory) {
    memory_.Move(last_v_, last_omega_, dt);
    // What the camera sees is known now; the memory is for what it does not see.
    memory_.ForgetIf([&](const Eigen::Vector2d& p) { return SeenFree(obstacles, p); });
  }
  if (o_.use_memory || o_.use_free_floor) {
    std::vector<Eigen::Vector2d> seen_feet;
    const std::vector<Eigen::Vector2d> feet = ObstacleFeet(obstacles, &seen_feet);
    if (o_.use_memory) memory_.Add(feet);
    if (o_.use_free_floor) {
      if (!floor_seeded_) {
        // Nothing is known of the blind zone at the start: taken as free, as it must be to move.
        floor_.MarkFreeDisc(odometry_, row_distance_.empty() ? 0.0 : row_distance_.back());
        floor_seeded_ = true;
      }
      floor_.MarkFree(odometry_, SeenFloor(obstacles));
      // Only where a foot is seen: the stretch down to the body that a foot in the lowest rows
      // adds (ObstacleFeet) is the obstacle memory's guess, and may have been seen free before.
      floor_.MarkUnknown(odometry_, seen_feet);
    }
  }
  // The motion commanded over the last period enters the stuck window.
  const bool stuck = stuck_.Update(last_v_, last_omega_, dt);
  const bool confined = confined_.Update(last_v_, last_omega_, dt);
  c.weak_tracking = health.TrackedBelow(o_.weak_features);
  const double omega_cap = c.weak_tracking ? std::min(o_.omega_max, o_.weak_omega_max) : o_.omega_max;
  c.plan = planner_.Plan(mask);
  c.free_ahead = FreeAheadOf(obstacles);

  // Algorithm 1, line 2: no ground -> recovery motion (a rotation by a random angle). A recovery
  // under way is finished first, unless plenty of ground is back after a quarter turn.
  const bool plenty = c.plan.ground_pixels > 0.1 * mask.total();
  if (!c.plan.has_goal && recovery_left_ <= 0.0) {
    StartTurn(TurnKind::kRecovery);
    ++recoveries_;
    c.recovery_started = true;
  }
  // Stuck (see the options): a whole turn by a random angle, to look elsewhere.
  if (stuck && recovery_left_ <= 0.0) {
    StartTurn(TurnKind::kWhole);
    ++stuck_turns_;
    c.stuck_turn_started = true;
    NoteTurnOutOfASpot(&c);
  }
  // Confined (see the options): driving in a limit cycle in one spot; an escape turn breaks it.
  if (confined && recovery_left_ <= 0.0) {
    StartTurn(TurnKind::kEscape);
    ++confined_turns_;
    c.confined_turn_started = true;
    NoteTurnOutOfASpot(&c);
  }
  if (wall_left_s_ > 0.0 && (c.recovery_started || c.stuck_turn_started || c.confined_turn_started)) {
    EndWallSpell(&c, "turn");
  }
  // A wall-following spell (see the options) after a random spell of goal driving.
  if (o_.wall_after_max_s > 0.0 && wall_left_s_ <= 0.0 && recovery_left_ <= 0.0 && loop_left_ <= 0.0 &&
      c.plan.has_goal) {
    if (wall_after_ < 0.0) {
      std::uniform_real_distribution<double> spell(o_.wall_after_min_s, o_.wall_after_max_s);
      wall_after_ = spell(rng_);
    }
    if (wall_time_ >= wall_after_) {
      std::uniform_real_distribution<double> length(o_.wall_spell_min_s, o_.wall_spell_max_s);
      std::bernoulli_distribution left(0.5);
      wall_left_s_ = length(rng_);
      wall_side_ = o_.wall_alternate_sides && wall_spells_ > 0 ? -wall_side_ : left(rng_) ? 1.0 : -1.0;
      wall_approach_left_s_ = o_.wall_approach_s;
      wall_turned_ = 0.0;
      wall_contact_.reset();
      wall_time_ = 0.0;
      wall_after_ = -1.0;
      ++wall_spells_;
      c.wall_started = true;
    }
  }
  const bool wall_spell = wall_left_s_ > 0.0;
  // Random re-orientation after a random spell of goal driving (see the options).
  if (o_.reorient_max_s > 0.0 && c.plan.has_goal && recovery_left_ <= 0.0 && !wall_spell) {
    if (reorient_after_ < 0.0) {
      std::uniform_real_distribution<double> spell(o_.reorient_min_s, o_.reorient_max_s);
      reorient_after_ = spell(rng_);
    }
    if (goal_time_ >= reorient_after_) {
      StartTurn(TurnKind::kWhole);
      ++reorientations_;
      c.reorient_started = true;
      goal_time_ = 0.0;
      reorient_after_ = -1.0;
    }
  }
  // A look-around loop (see the options): begun after a random spell of goal driving with room
  // ahead and tracking not weak, driven as one circle, given up for any turn, weak tracking, a
  // lost goal, a closing way or a remembered obstacle on the arc.
  if (o_.loop_max_s > 0.0 && loop_left_ <= 0.0 && recovery_left_ <= 0.0 && c.plan.has_goal && !c.weak_tracking &&
      (!wall_spell || o_.wall_loops)) {
    if (loop_after_ < 0.0) {
      std::uniform_real_distribution<double> spell(o_.loop_min_s, o_.loop_max_s);
      loop_after_ = spell(rng_);
    }
    const bool wanted = health.place_incomplete && o_.loop_wanted_min_s >= 0.0 && loop_time_ >= o_.loop_wanted_min_s;
    if ((loop_time_ >= loop_after_ || wanted) && c.free_ahead >= o_.loop_free_ahead_m) {
      c.loop_wanted = loop_time_ < loop_after_;
      loops_wanted_ += c.loop_wanted;
      std::bernoulli_distribution left(0.5);
      loop_left_ = 2.0 * M_PI;
      loop_sign_ = left(rng_) ? 1.0 : -1.0;  // drawn at a wall too: the seeded sequence stays the same
      if (wall_spell) {
        loop_sign_ = -wall_side_;  // away from the wall: the room is on that side
        ++wall_loops_;
      }
      c.loop_side = static_cast<int>(loop_sign_);
      c.loop_at_wall = wall_spell;
      loop_time_ = 0.0;
      loop_after_ = -1.0;
      ++loops_;
      c.loop_started = true;
    }
  }
  if (loop_left_ > 0.0) {
    const double v = o_.loop_speed;
    const double omega = loop_sign_ * std::min(v / o_.loop_radius_m, omega_cap);
    const bool free = !o_.use_memory || ArcIsFree(v, omega);
    const char* why = recovery_left_ > 0.0                         ? "turn"
                      : health.TrackedBelow(o_.loop_weak_features) ? "weak tracking"
                      : !c.plan.has_goal                           ? "no goal"
                      : c.free_ahead < o_.loop_keep_free_m         ? "way ahead"
                      : !free                                      ? "remembered obstacle"
                                                                   : nullptr;
    if (why) {
      // The lap count is of the heading's net change at the wall: a loop given up part way left
      // the heading turned by what it drove (a whole loop, by nothing), and the follower will
      // turn that back the short way.
      if (wall_left_s_ > 0.0) wall_turned_ += loop_sign_ * std::remainder(2.0 * M_PI - loop_left_, 2.0 * M_PI);
      loop_left_ = 0.0;
      ++loops_abandoned_;
      c.loop_abandoned = true;
      c.loop_abandon_reason = why;
    } else {
      loop_left_ -= std::abs(omega) * dt;
      c.memory_nearest = memory_.NearestDistance();
      return Scripted(c, ControlCommand::Mode::kLoop, v, omega);
    }
  }
  if (recovery_left_ > 0.0) {
    // A recovery from "no ground" ends once plenty of ground with a free corridor is back in its
    // second half; an escape from a confined spell once a long corridor is ahead after a quarter
    // turn, and then holds that heading; a whole turn (re-orientation, stuck) turns all of it.
    bool done = false;
    if (turn_kind_ == TurnKind::kRecovery) {
      done = plenty && c.plan.has_goal && c.free_ahead >= o_.min_free_ahead_m && recovery_left_ <= M_PI;
    } else if (turn_kind_ == TurnKind::kEscape) {
      // It began with a whole circle to turn, so a quarter is behind it below 3/2 pi left.
      done = recovery_left_ <= 1.5 * M_PI && c.plan.has_goal && c.free_ahead >= o_.escape_free_ahead_m;
    }
    if (!done) {
      const double rate = c.weak_tracking ? std::min(o_.recovery_rate, omega_cap) : o_.recovery_rate;
      recovery_left_ -= rate * dt;
      return Scripted(c, ControlCommand::Mode::kRecovery, 0.0, recovery_sign_ * rate);
    }
    recovery_left_ = 0.0;
    if (turn_kind_ == TurnKind::kEscape) escape_left_m_ = o_.escape_drive_m;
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
  // Following a wall: the follower's heading error steers instead of the goal's bearing.
  double toward = error;  // the side a turn on the spot takes
  if (wall_left_s_ > 0.0 && SteerAlongWall(obstacles, dt, omega_cap, &c, &v, &omega)) toward = -wall_side_;
  // Never faster than the free corridor allows.
  v *= CorridorSpeedFactor(c.free_ahead);
  if (c.free_ahead < o_.min_free_ahead_m) {
    // Too little free ground ahead: no forward motion, turn towards the goal.
    c.mode = ControlCommand::Mode::kBlocked;
    v = 0.0;
    // The direction is chosen once, towards the goal, and kept until the way is free: a goal on the
    // edge of an obstacle would otherwise flip sides from frame to frame and the robot dither.
    omega = TurnOnTheSpot(&blocked_sign_, toward, omega, omega_cap);
    if (c.weak_tracking) v = BackOffSpeed();  // back off along an arc rather than spin in place
  } else {
    blocked_sign_ = 0.0;
  }
  // Leaving a confined spot: straight on along the corridor the escape turn found, not back
  // towards the goal that led into the spot, until escape_drive_m is driven or the way closes.
  if (escape_left_m_ > 0.0) {
    if (c.mode == ControlCommand::Mode::kBlocked || !c.plan.has_goal) {
      escape_left_m_ = 0.0;
    } else {
      c.escaping = true;
      omega = 0.0;
      v = o_.v_max * CorridorSpeedFactor(c.free_ahead);
    }
  }
  if (c.mode != ControlCommand::Mode::kBlocked && c.weak_tracking) {
    // Weak tracking: slower, and never a pure rotation while there is room ahead.
    v = std::max(v * o_.weak_speed_scale, o_.arc_speed);
  }
  // A forward (or backward) arc must not run into an obstacle remembered from earlier frames
  // (beside the body, in the camera's blind zone): turn on the spot instead, which a round robot
  // can always do.
  const bool forward = v > 0.0;
  if (o_.use_memory && v != 0.0 && !ArcIsFree(v, omega)) {
    v = 0.0;
    c.memory_stop = true;
    escape_left_m_ = 0.0;
    // The side is chosen once and kept while the memory refuses the arc, as when blocked: the
    // goal's bearing flips sides as the robot turns, and following it the robot dithered in place
    // for 7 s at a time (generated world 500, session 10).
    omega = TurnOnTheSpot(&memory_sign_, std::abs(omega) >= 0.3 ? omega : toward, omega, omega_cap);
  } else if (v != 0.0) {
    memory_sign_ = 0.0;
  }
  // Nor onto floor never seen free (see use_free_floor): a turn on the spot towards it instead,
  // which brings it into view. The side is kept while the floor stays unseen, as for the memory.
  const std::optional<Eigen::Vector2d> unseen =
      o_.use_free_floor && v != 0.0 ? UnseenFloorOnArc(v, omega) : std::nullopt;
  if (unseen) {
    v = 0.0;
    escape_left_m_ = 0.0;
    omega = TurnOnTheSpot(&unseen_sign_, unseen->y(), omega, omega_cap);
  } else if (v != 0.0) {
    unseen_sign_ = 0.0;
  }
  // Weak tracking: a forward arc refused by either check backs off along the turn instead of
  // spinning on the spot, where the body's way back is free of remembered obstacles and on floor
  // seen free (as a blocked corridor does above): a pure rotation gives the tracker no parallax.
  if (c.weak_tracking && forward && v == 0.0) {
    const double back = BackOffSpeed();
    if ((!o_.use_memory || ArcIsFree(back, omega)) && !(o_.use_free_floor && UnseenFloorOnArc(back, omega))) {
      v = back;
      c.backed_off = true;
    }
  }
  c.unseen_floor_stop = unseen.has_value();
  unseen_floor_stops_ += c.unseen_floor_stop && !unseen_floor_last_;
  unseen_floor_last_ = c.unseen_floor_stop;
  if (c.mode == ControlCommand::Mode::kGoal && v > 0.0) goal_time_ += dt, loop_time_ += dt, wall_time_ += dt;
  if (c.mode == ControlCommand::Mode::kWall && v > 0.0) loop_time_ += dt;
  if (escape_left_m_ > 0.0) escape_left_m_ = std::max(0.0, escape_left_m_ - std::abs(v) * dt);
  if (trapped_left_m_ > 0.0) trapped_left_m_ = std::max(0.0, trapped_left_m_ - std::abs(v) * dt);
  c.memory_nearest = memory_.NearestDistance();
  c.v = v;
  c.omega = omega;
  last_v_ = v;
  last_omega_ = omega;
  return c;
}

}  // namespace tenax
