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
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tenax/camera/pinhole_camera.h"
#include "tenax/common/yaml_fields.h"
#include "tenax/control/confinement_detector.h"
#include "tenax/control/dead_reckoning.h"
#include "tenax/control/free_floor_memory.h"
#include "tenax/control/goal_planner.h"
#include "tenax/control/obstacle_memory.h"
#include "tenax/control/stuck_detector.h"
#include "tenax/control/wall_follower.h"

namespace tenax {

// What the VLM says about tracking; tracked_features < 0 means unknown (no VLM in the loop).
// place_incomplete: the termination condition's grid says the cell the robot is mapping now has
// been seen from too few headings (explore_runner.cc) — a wish for a look-around loop, not a pose.
struct TrackingHealth {
  int tracked_features = -1;
  bool place_incomplete = false;
  // Known to track fewer than n features (unknown is never below).
  bool TrackedBelow(int n) const { return tracked_features >= 0 && tracked_features < n; }
};

struct ActiveControllerOptions {
  GoalPlannerOptions planner;
  double v_max = 0.3;              // m/s, the paper's cap
  double omega_max = 1.0;          // rad/s
  double kp = 1.5, ki = 0.05, kd = 0.1;  // PID on the bearing error (rad -> rad/s)
  double integral_limit = 0.5;     // |integral of error| cap, rad s
  double goal_full_speed = 0.55;   // goal distance from o_image (fraction of image height) for v_max
  // The camera's fixed mounting (a calibration, not a localization): it maps image rows to floor
  // distances so that the corridor the body will sweep can be checked in the mask.
  double camera_height_m = 0.35;
  double camera_pitch_deg = 17.0;
  double camera_forward_m = 0.10;  // ahead of the base centre
  double robot_radius_m = 0.177;
  double corridor_margin_m = 0.10; // added to the radius on each side
  // A non-ground region that does not reach the horizon is taken for an obstacle only if it could
  // be the front of an upright object at least this tall standing at the region's lowest row; a
  // lower one fits a flat patch the segmenter missed (a dark stain, a shadow) and neither blocks
  // the way nor is remembered. Obstacles lower than this may be missed by the mask test when close.
  double min_obstacle_height_m = 0.15;
  double min_free_ahead_m = 0.9;   // free corridor ahead of the base centre needed to move forward
  double slow_free_ahead_m = 1.8;  // below this much free corridor, v is scaled down
  // Holes in the ground mask up to this radius (pixels of the mask) are filled first: segmenters
  // miss small patches of floor (dark grout lines, glare), which are not obstacles.
  int fill_holes_px = 3;
  // An obstacle whose foot (its lowest row in a column) lies within this fraction of the mask's
  // height above the bottom row may go on below the view: it is remembered down to the body, as
  // one in the bottom row is. The segmenter's boundary at an obstacle's foot is uncertain: by
  // night the CNN labelled a crate's lowest rows as floor, its foot was taken 0.47 m away instead
  // of 0.30 m, and the robot drove past its corner into it (docs/BENCHMARKS.md, session 31).
  // 0: the bottom row only.
  double uncertain_foot_rows = 0.1;
  // A stuck or confined turn (see stuck_window_s, confined_window_s) that begins within
  // trap_radius_m (dead reckoning) of where the last one began means the robot is held on one
  // spot, which the stretches below bottom-row feet can do: two of them at the body's clearance on
  // opposite sides refuse every arc (the CNN by night spreads an obstacle into the bottom rows;
  // the default world, docs/CONTROL.md). Then, until it has driven trap_release_m, the stretches
  // skip floor the free-floor memory saw free, and the memory drops what it holds there. Only
  // with use_memory and use_free_floor; trap_release_m 0 turns it off. Not always: a 5-cm square
  // seen free can hold an obstacle's corner (a doorway's jamb was hit so).
  double trap_radius_m = 0.3;
  double trap_release_m = 1.0;
  // Obstacle edges seen in past frames are remembered in the base frame (moved by the commanded
  // motion) until the robot has driven `memory.max_travel_m` or turned `memory.max_turn_rad`; a
  // forward arc that would bring the body within its radius + memory_margin_m of one during
  // memory_horizon_s is replaced by a turn on the spot.
  bool use_memory = true;
  ObstacleMemoryOptions memory;
  double memory_horizon_s = 1.0;
  double memory_margin_m = 0.05;
  // Floor never seen is not free (free_floor_memory.h): a forward arc is driven only while the
  // front half of the body (radius + memory_margin_m) stays, for memory_horizon_s, on floor seen
  // free — in view now, or earlier and not yet forgotten (the obstacle memory's travel and turn
  // bounds), or straight below a bottom row that shows ground — or within where the body is now.
  // Otherwise the robot turns on the spot towards that floor, which brings it into view (slowing
  // down instead left the robot creeping with the floor beside it, never in view). The camera
  // sees the floor from 0.43 m ahead and 37 deg to each side: an obstacle's far side is hidden
  // behind it on the approach and beside the body once reached, so it is never an edge in the
  // obstacle memory, and turning round the obstacle's corner onto it the robot hit it (generated
  // 4 by day, docs/CONTROL.md). The disc out to the bottom row's floor distance is taken as free
  // at the start.
  bool use_free_floor = true;
  FreeFloorMemoryOptions free_floor;
  double blocked_turn_rate = 0.6;  // rad/s when turning towards the goal without moving forward
  double recovery_rate = 0.8;      // rad/s of the recovery rotation
  double recovery_min_deg = 90.0;  // the random recovery angle is uniform in [min, max], random sign
  double recovery_max_deg = 270.0;
  // Beyond the paper: after driving towards goals for a random time, uniform in
  // [reorient_min_s, reorient_max_s] (seeded), the robot turns by a random angle as in a recovery.
  // A deterministic controller without localization in a static room settles into a loop it
  // cannot know it repeats; random re-orientation breaks it (as coverage robots' random bounces).
  // 0 disables.
  double reorient_min_s = 40.0;
  double reorient_max_s = 120.0;
  // Beyond the paper: look-around loops. After a random spell of goal driving, uniform in
  // [loop_min_s, loop_max_s] (seeded), and once at least loop_free_ahead_m of corridor is free
  // ahead while tracking is not weak, the robot drives one whole circle of radius loop_radius_m at loop_speed, to a
  // random side. It sees the place from every heading while moving (parallax for monocular tracking, which a turn on
  // the spot lacks): what the termination condition's distribution test (Eq. 3-4) asks of every cell, and what
  // relocalisation from any direction needs. A loop is given up when tracking turns weak (a loop is optional; the way
  // back to tracking is not), the goal is lost, the corridor ahead is shorter than loop_keep_free_m (the circle stays
  // within its diameter; the blind zone below the camera is the obstacle memory's) or the arc meets a remembered
  // obstacle. loop_max_s 0 disables. When the VLM reports the place incomplete (TrackingHealth),
  // a loop may begin after only loop_wanted_min_s of goal driving (the cell is not left to
  // chance); loop_wanted_min_s < 0 (the default: measured worse, docs/CONTROL.md) ignores it.
  double loop_min_s = 10.0;
  double loop_max_s = 30.0;
  double loop_radius_m = 0.35;
  double loop_speed = 0.12;
  double loop_free_ahead_m = 1.2;
  double loop_keep_free_m = 0.6;
  double loop_wanted_min_s = -1.0;
  // A loop begins only while tracking is not weak (weak_features) and is given up only once the
  // tracked features fall below loop_weak_features: turning drops features at the image's edge
  // until the next keyframe, and with one threshold for both a loop begun just above it was given
  // up within a second or two (docs/CONTROL.md). The default is the front-end's ok_inliers.
  int loop_weak_features = 60;
  // Stuck: over the last stuck_window_s the robot went less than 5 cm and its heading moved less
  // than 90 deg net (dithering between "blocked" and "held by the memory", turning left and right
  // in turn). It then turns whole by a random angle (90-270 deg) to look elsewhere. 0 disables.
  double stuck_window_s = 8.0;
  // Confined (confinement_detector.h): over the last confined_window_s every dead-reckoned
  // position of the robot stayed within confined_radius_m of their mean, although it drove (a
  // limit cycle of "blocked", a turn towards a goal along the wall, a few centimetres, "blocked"
  // again, seen for minutes in corners). It then escapes: a turn to a random side, up to a whole
  // circle, that stops at the first heading at least a quarter turn from the start with
  // escape_free_ahead_m of corridor free ahead; then it holds that heading for escape_drive_m (or
  // until the way closes) instead of steering back to the goal that led into the spot. The
  // window is long enough that the slowest driving (arc_speed 0.06 m/s) leaves the disc in 9 s
  // and a look-around loop's circle (radius 0.35 m) is wider. confined_window_s 0 disables.
  double confined_window_s = 20.0;
  double confined_radius_m = 0.25;
  double escape_free_ahead_m = 1.2;
  double escape_drive_m = 1.0;
  // Beyond the paper: wall-following spells (wall_follower.h). After a random spell of goal
  // driving, uniform in [wall_after_min_s, wall_after_max_s] (seeded), the robot follows the
  // nearest wall (remembered obstacle edges, ObstacleMemory) on a random side for one lap (its
  // heading turned a whole circle net while following — with wall_lap_return_m also back where it
  // came to the wall: round a room once; round an obstacle the island rule below ends it first) or a
  // random time uniform in [wall_spell_min_s, wall_spell_max_s] of following, at wall_speed, steering
  // wall_kp x the follower's heading error; blocked, it turns away from the wall's side. Until a
  // wall comes within wall.range_m it drives towards the goal; a spell that finds none in
  // wall_approach_s ends. Any turn (recovery, stuck, confined) ends a spell; no random
  // re-orientation begins during one. The goal planner turns back about a metre from walls, so a
  // doorway in a long wall is found only when faced; a wall followed leads through it
  // (docs/CONTROL.md). wall_after_max_s 0 disables.
  // Followed once, a wall's strip of cells is seen along it one way only, which the termination's
  // distribution test rightly calls incomplete. So with wall_loops the look-around loops go on
  // during a spell (timed by the following as by goal driving), each turned away from the wall,
  // where its circle has room; with wall_alternate_sides each spell after the first follows the
  // other side from the one before (round a room the other way) instead of a random one.
  WallFollowerOptions wall;
  double wall_after_min_s = 90.0;
  double wall_after_max_s = 180.0;
  double wall_spell_min_s = 60.0;
  double wall_spell_max_s = 180.0;
  double wall_approach_s = 30.0;
  double wall_speed = 0.2;
  double wall_kp = 1.5;
  bool wall_loops = true;
  bool wall_alternate_sides = true;
  // An island: a spell also ends once the heading has turned wall_island_turn_rad net towards the
  // followed side. Along a room's boundary the net turn towards the wall stays within about pi (a
  // doorway's jamb is pi; inside corners turn the other way), while round a free-standing obstacle
  // it grows to 2 pi. Going round, the obstacle's near side stays at a bearing of some 70 deg, out
  // of the camera's view: the memory holds only what was seen before (behind the body by then),
  // the clearance it gives overstates the true one, and at 2 pi a lap round a cylinder had closed
  // in to touch it (generated 502, docs/CONTROL.md). 0 disables.
  double wall_island_turn_rad = 1.5 * M_PI;
  // A lap also asks the robot to be back, by dead reckoning, within wall_lap_return_m of where
  // it first came to the wall: a room's boundary followed once returns there, while the net
  // turn alone reaches a whole circle elsewhere too — a look-around loop given up part way, or a
  // wall lost and another met across the room, adds its turn without a lap (generated 4 by night
  // and gen34: "lap" 6 m and 2 m from where the spell began, in the first room, its door never
  // reached; docs/CONTROL.md). 0 (the default): the turn alone closes a lap. Measured at 1 m with
  // wall_search_arc (session 39, docs/BENCHMARKS.md): more doors found, but a spell kept going
  // where the turn alone had ended it crept round a box, and the goal driving after it ran into
  // the box's unseen far side (3 collisions, generated 4 by day; what use_free_floor is for).
  // With the free-floor check too (session 40): 0 collisions there, but gen34 missed its door
  // (0.560), so still off.
  double wall_lap_return_m = 0.0;
  // A wall lost after the spell came to it (no edge of the side in range: a look-around loop given
  // up part way left it behind, or the memory no longer holds a jamb being rounded) is searched
  // for by an arc towards the followed side, of radius wall.distance_m at wall_speed, as a wall
  // follower rounds a corner, instead of by driving to the goal: in gen34 the goal led across the
  // room, away from the wall and the door beyond it (docs/CONTROL.md). The search counts against
  // wall_approach_s as the approach does, and only until the spell's net turn towards the wall
  // reaches pi (beyond that it rounds an island; see wall_island_turn_rad). false (the default,
  // with wall_lap_return_m, above): to the goal.
  bool wall_search_arc = false;
  int weak_features = 80;          // fewer tracked features than this is weak tracking
  double weak_speed_scale = 0.5;   // v scale while weak
  double weak_omega_max = 0.45;    // rad/s cap while weak (arcs, not spins)
  double arc_speed = 0.06;         // m/s kept while turning hard with weak tracking
  uint64_t seed = 0;

  // False, and why (beginning with the option to blame), when the options cannot work together.
  bool Check(std::string* why) const;
};

void ReadActiveControllerOptions(YamlFields& fields, ActiveControllerOptions* options);

struct ControlCommand {
  enum class Mode { kGoal, kBlocked, kRecovery, kLoop, kWall } mode = Mode::kGoal;
  double v = 0.0;        // m/s
  double omega = 0.0;    // rad/s, positive = left
  double bearing = 0.0;  // the goal's bearing, rad, positive = left
  double free_ahead = 0.0;  // free corridor ahead of the base centre, metres (0 when none seen)
  bool weak_tracking = false;
  bool recovery_started = false;  // a new recovery began at this step
  bool reorient_started = false;  // a random re-orientation began at this step
  bool stuck_turn_started = false; // a turn out of a stuck spell began at this step
  bool confined_turn_started = false;  // a turn out of a confined spell began at this step
  bool escaping = false;               // holding the heading found by that turn
  bool loop_started = false;       // a look-around loop began at this step
  bool loop_wanted = false;        // it began because the place was reported incomplete
  int loop_side = 0;               // the side it turns to: +1 left, -1 right (set when it begins)
  bool loop_at_wall = false;       // it began during a wall-following spell (turned away from the wall)
  bool loop_abandoned = false;     // the loop under way was given up at this step
  const char* loop_abandon_reason = "";  // why: "turn", "weak tracking", "no goal", "way ahead", "remembered obstacle"
  bool wall_started = false;             // a wall-following spell began at this step
  bool wall_ended = false;               // the spell under way ended at this step
  const char* wall_end_reason = "";      // why: "lap", "island", "time", "no wall", "turn"
  double wall_from_contact_m = -1.0;     // then: dead-reckoned distance from the first wall contact (< 0: none)
  int wall_side = 0;                     // the followed wall's side during a spell: +1 left, -1 right (0: none)
  bool memory_stop = false;       // forward motion refused because of a remembered obstacle
  bool unseen_floor_stop = false;  // motion refused because of floor never seen free
  bool backed_off = false;         // weak tracking: a refused forward arc became a slow reverse arc
  bool trap_started = false;       // a stuck or confined turn began where the last one did (trap_radius_m)
  double memory_nearest = 0.0;    // distance of the nearest remembered obstacle point, m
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
  int reorientations() const { return reorientations_; }
  int stuck_turns() const { return stuck_turns_; }
  int confined_turns() const { return confined_turns_; }
  int loops() const { return loops_; }                      // look-around loops begun
  int loops_wanted() const { return loops_wanted_; }        // of them, begun for an incomplete place
  int loops_abandoned() const { return loops_abandoned_; }  // of them, given up
  int wall_spells() const { return wall_spells_; }          // wall-following spells begun
  int wall_loops() const { return wall_loops_; }            // look-around loops begun during them
  int wall_spells_no_wall() const { return wall_spells_no_wall_; }  // of them, ended finding no wall
  int unseen_floor_stops() const { return unseen_floor_stops_; }    // spells of unseen_floor_stop
  int traps() const { return traps_; }  // stuck or confined turns begun where the last began (trap_radius_m)
  bool in_recovery() const { return recovery_left_ > 0.0; }

  // The free corridor straight ahead in a mask: the floor distance (from the base centre) of the
  // farthest image row such that it and every row below it are at least 90 % clear of standing
  // obstacles (see StandingObstacles) across the span where the body's corridor (radius + margin
  // each side) projects; 0 if the bottom row is not.
  double FreeAhead(const cv::Mat& mask) const;

  // The non-ground regions of a mask that stand up (reach above the horizon, or span enough rows
  // to be the front of an object min_obstacle_height_m tall), as a CV_8UC1 mask (255 = obstacle).
  // Flat non-ground blobs inside the floor are segmentation errors or floor marks and are left out.
  cv::Mat StandingObstacles(const cv::Mat& mask) const;

  // The first point of the body's leading half (radius + memory_margin_m; the back half when
  // v < 0) that would come onto floor not seen free (nor under the body now) while it follows the
  // arc (v, omega) for memory_horizon_s, in the base frame; none when the whole sweep is on seen
  // floor (see use_free_floor).
  std::optional<Eigen::Vector2d> UnseenFloorOnArc(double v, double omega) const;

 private:
  // A motion the controller drives by script (a recovery turn, a look-around loop) instead of the
  // PID: c with this mode and command, the PID's state reset, the command remembered.
  ControlCommand Scripted(ControlCommand c, ControlCommand::Mode mode, double v, double omega);
  // Per mask row: forward floor distance and the corridor's pixel span (cached per mask size).
  void PrepareRows(int width, int height) const;
  double FreeAheadOf(const cv::Mat& obstacles) const;
  // A turn on the spot whose side is chosen once, towards `toward`'s sign, and kept in *side while
  // the caller's reason lasts (a goal on an obstacle's edge flips sides from frame to frame);
  // at least blocked_turn_rate, at most omega_cap.
  double TurnOnTheSpot(double* side, double toward, double omega, double omega_cap) const;
  // Whether the obstacle memory lets the body (radius + memory_margin_m) follow the arc for
  // memory_horizon_s.
  bool ArcIsFree(double v, double omega) const;
  // The reverse speed of a back-off with weak tracking (a blocked corridor, a refused arc): half
  // of arc_speed, backwards.
  double BackOffSpeed() const { return -0.5 * o_.arc_speed; }
  // The share of v_max the free corridor allows: 1 beyond slow_free_ahead_m, down to 0.25.
  double CorridorSpeedFactor(double free_ahead) const;
  // What a turn is for: how it may end early (see Step).
  enum class TurnKind { kRecovery, kWhole, kEscape };
  // Starts a rotation by a seeded random angle (recovery_min_deg..max, random side).
  void StartTurn(TurnKind kind);
  // At a stuck or confined turn's start: begins the trap rule if the last one began nearby (see
  // trap_radius_m).
  void NoteTurnOutOfASpot(ControlCommand* c);
  // Ends the wall-following spell under way, recording why in c.
  void EndWallSpell(ControlCommand* c, const char* reason);
  // One step of the spell under way: with a wall in range, *v and *omega follow it (or turn away
  // at an inside corner) and c's mode says which, true; without one, false and nothing set (the
  // goal steers). Ends the spell after a lap, an island's turn, its time, or wall_approach_s
  // without a wall.
  bool SteerAlongWall(const cv::Mat& obstacles, double dt, double omega_cap, ControlCommand* c, double* v,
                      double* omega);
  // Floor points (base frame) of the standing obstacles' lower edges: per column, the lowest
  // obstacle pixel, and for one in the lowest rows its bearing down to the body (see
  // uncertain_foot_rows). The feet alone, without those stretches, also go to *seen_feet if given.
  std::vector<Eigen::Vector2d> ObstacleFeet(const cv::Mat& obstacles,
                                            std::vector<Eigen::Vector2d>* seen_feet = nullptr) const;
  // Whether floor point p_B is in view and seen free: its pixel and the two beyond it (farther
  // along its column) hold no standing obstacle. A point in the blind zone, beyond the horizon or
  // outside the image is not seen.
  bool SeenFree(const cv::Mat& obstacles, const Eigen::Vector2d& p_B) const;
  // The floor point under a mask pixel (base frame), if the pixel's row is below the horizon.
  bool FloorPoint(const cv::Mat& mask, int u, int v, Eigen::Vector2d* p_B) const;
  // Floor points (base frame) seen free in a frame: the pixels clear of standing obstacles below
  // the horizon within 2.5 m (every other column), and below each bottom-row pixel that is clear,
  // the stretch back to below the camera every 5 cm (see use_free_floor).
  std::vector<Eigen::Vector2d> SeenFloor(const cv::Mat& obstacles) const;
  ObstacleMemory memory_;
  FreeFloorMemory floor_;
  bool floor_seeded_ = false;  // the start's disc marked free
  int unseen_floor_stops_ = 0;
  bool unseen_floor_last_ = false;  // the last step was an unseen-floor stop
  double unseen_sign_ = 0.0;        // turn direction kept while unseen floor refuses the arc (0: it does not)
  double last_v_ = 0.0, last_omega_ = 0.0;
  DeadReckoning odometry_;  // the commanded motion since the start
  PinholeCamera camera_;
  mutable int rows_w_ = 0, rows_h_ = 0;
  mutable int row_first_floor_ = 0;  // the first row below the horizon (rows_h_: none)
  mutable std::vector<double> row_distance_, row_t_;
  mutable std::vector<int> row_u0_, row_u1_;
  ActiveControllerOptions o_;
  GoalPlanner planner_;
  std::mt19937_64 rng_;
  double integral_ = 0.0;
  double last_error_ = 0.0;
  bool have_last_error_ = false;
  double blocked_sign_ = 0.0;   // turn direction kept while blocked (0: not blocked)
  double memory_sign_ = 0.0;    // turn direction kept while the memory refuses the arc (0: it does not)
  double recovery_left_ = 0.0;  // radians still to turn
  double recovery_sign_ = 1.0;
  int recoveries_ = 0;
  int reorientations_ = 0;
  double goal_time_ = 0.0;       // seconds driven towards goals since the last turn
  double reorient_after_ = -1.0; // the current random interval (< 0: not drawn yet)
  TurnKind turn_kind_ = TurnKind::kRecovery;  // of the turn under way
  double escape_left_m_ = 0.0;                // metres still to hold the escape's heading
  std::optional<Eigen::Vector2d> last_spot_turn_at_;  // where the last stuck or confined turn began
  double trapped_left_m_ = 0.0;                       // metres to drive before the trap rule ends (trap_release_m)
  int traps_ = 0;
  int stuck_turns_ = 0;
  int confined_turns_ = 0;
  double loop_left_ = 0.0;  // radians of the look-around loop still to drive
  double loop_sign_ = 1.0;
  double loop_time_ = 0.0;    // seconds driven towards goals since the last loop
  double loop_after_ = -1.0;  // the current random interval (< 0: not drawn yet)
  int loops_ = 0, loops_abandoned_ = 0, loops_wanted_ = 0;
  double wall_left_s_ = 0.0;           // seconds of wall following still to drive (<= 0: no spell)
  double wall_approach_left_s_ = 0.0;  // seconds left to find a wall
  double wall_turned_ = 0.0;           // net heading change while following, rad
  std::optional<Eigen::Vector2d> wall_contact_;  // where the spell first came to the wall (odometry_)
  double wall_side_ = 1.0;
  bool wall_corner_turn_ = false;  // turning away from the followed side at an inside corner
  double wall_time_ = 0.0;         // seconds driven towards goals since the last spell
  double wall_after_ = -1.0;       // the current random interval (< 0: not drawn yet)
  int wall_spells_ = 0, wall_spells_no_wall_ = 0, wall_loops_ = 0;
  StuckDetector stuck_;
  ConfinementDetector confined_;
};

}  // namespace tenax
