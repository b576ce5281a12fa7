#include "tenax/control/active_controller.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "tenax/common/yaml_fields.h"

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
  // Free floor near the robot, and farther floor only on the left: the goal is left, omega > 0.
  cv::Mat m = Floor(60);
  m(cv::Rect(0, 20, 60, 40)).setTo(255);
  // The principal-axis fan mirrors with the mask (Eq. 1's does not), so the two cases mirror.
  ActiveControllerOptions o;
  o.planner.main_line = GoalPlannerOptions::MainLine::kPrincipalAxis;
  ActiveController left(Camera(), o);
  const ControlCommand l = left.Step(m, {}, kDt);
  EXPECT_EQ(l.mode, ControlCommand::Mode::kGoal);
  EXPECT_GT(l.bearing, 0.0);
  EXPECT_GT(l.omega, 0.0);
  ActiveController right(Camera(), o);
  cv::Mat mr;
  cv::flip(m, mr, 1);
  const ControlCommand r = right.Step(mr, {}, kDt);
  EXPECT_LT(r.omega, 0.0);
  EXPECT_NEAR(r.omega, -l.omega, 0.05);
}

TEST(ActiveController, SpeedGrowsWithGoalDistanceAndIsCapped) {
  ActiveController far(Camera(), {}), near(Camera(), {});
  // Floor across the near field, and a lane straight ahead, long or short.
  auto lane = [](int horizon) {
    cv::Mat m = Floor(90);
    m(cv::Rect(30, horizon, 100, kH - horizon)).setTo(255);
    return m;
  };
  const ControlCommand f = far.Step(lane(30), {}, kDt);
  const ControlCommand n = near.Step(lane(68), {}, kDt);
  EXPECT_EQ(f.mode, ControlCommand::Mode::kGoal);
  EXPECT_EQ(n.mode, ControlCommand::Mode::kGoal);
  EXPECT_LE(f.v, 0.3 + 1e-12);
  EXPECT_GT(f.v, 0.25);
  EXPECT_GT(n.v, 0.0);
  EXPECT_LT(n.v, f.v);
  EXPECT_GT(f.free_ahead, n.free_ahead);
}

TEST(ActiveController, FreeCorridorIsMeasuredInMetres) {
  ActiveController c(Camera(), {});
  // The image centre row sees the floor at height / tan(pitch) from the camera.
  cv::Mat m = Floor(60);
  EXPECT_NEAR(c.FreeAhead(m), 0.35 / std::tan(17.0 * M_PI / 180.0) + 0.10, 0.05);
  EXPECT_EQ(c.FreeAhead(cv::Mat(kH, kW, CV_8UC1, cv::Scalar(0))), 0.0);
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

TEST(ActiveController, AnObstacleBelowTheViewIsRememberedDownToTheBody) {
  ActiveControllerOptions o;
  ActiveController bottom(Camera(), o), above(Camera(), o);
  // A crate ahead: in one view its front goes on below the bottom row, in the other it stands on
  // the floor the camera sees.
  cv::Mat below = Floor(30), seen = Floor(30);
  below(cv::Rect(60, 30, 40, kH - 30)).setTo(0);
  seen(cv::Rect(60, 30, 40, 60)).setTo(0);
  const ControlCommand b = bottom.Step(below, {}, kDt);
  const ControlCommand a = above.Step(seen, {}, kDt);
  // The bottom row sees the floor about 0.43 m from the base centre; the foot may be anywhere
  // nearer, down to the body's clearance.
  EXPECT_NEAR(b.memory_nearest, o.robot_radius_m + o.memory_margin_m, 0.01);
  EXPECT_GT(a.memory_nearest, 0.43);
}

// A crate at the left whose lowest rows the segmenter took for floor (as the CNN does by night):
// its foot 6 rows above the bottom row is uncertain and remembered down to the body; with only
// the bottom row uncertain, 0.5 m away; a foot 30 rows up is certain either way.
TEST(ActiveController, AnObstacleWhoseFootIsInTheLowestRowsIsRememberedDownToTheBody) {
  cv::Mat near_foot = Floor(30), far_foot = Floor(30);
  near_foot(cv::Rect(0, 30, 40, kH - 30 - 6)).setTo(0);
  far_foot(cv::Rect(0, 30, 40, kH - 30 - 30)).setTo(0);
  ActiveControllerOptions o;
  ActiveControllerOptions bottom_only = o;
  bottom_only.uncertain_foot_rows = 0.0;
  const double clearance = o.robot_radius_m + o.memory_margin_m;
  EXPECT_NEAR(ActiveController(Camera(), o).Step(near_foot, {}, kDt).memory_nearest, clearance, 0.01);
  EXPECT_GT(ActiveController(Camera(), bottom_only).Step(near_foot, {}, kDt).memory_nearest, 0.45);
  EXPECT_GT(ActiveController(Camera(), o).Step(far_foot, {}, kDt).memory_nearest, 0.6);
}

// Held on one spot by guessed stretches: an obstacle down into the bottom rows at both sides of
// every view (as the CNN by night spreads dark lower parts down) is remembered down to the body,
// and a goal flipping sides makes the robot turn left and right in turn without getting anywhere. The
// second stuck or confined turn on that spot starts the trap rule: the stretches over floor seen
// free (the start's disc) are dropped, and the robot drives off. Without the rule it stays.
TEST(ActiveController, AStretchTrapOnOneSpotIsLeftByDroppingGuessesOverSeenFloor) {
  cv::Mat left = Floor(50), right = Floor(50);
  left(cv::Rect(0, 20, 50, 30)).setTo(255);
  right(cv::Rect(110, 20, 50, 30)).setTo(255);
  for (cv::Mat* m : {&left, &right}) {
    (*m)(cv::Rect(0, 20, 12, kH - 20)).setTo(0);
    (*m)(cv::Rect(kW - 12, 20, 12, kH - 20)).setTo(0);
  }
  for (const double release : {1.0, 0.0}) {
    SCOPED_TRACE(release > 0 ? "trap rule" : "no trap rule");
    ActiveControllerOptions o;
    o.loop_max_s = 0.0;
    o.reorient_max_s = 0.0;
    o.wall_after_max_s = 0.0;
    o.trap_release_m = release;
    ActiveController c(Camera(), o);
    double driven = 0.0;
    int trap_step = -1;
    for (int i = 0; i < 60 * 30; ++i) {
      const ControlCommand cmd = c.Step((i / 10) % 2 ? left : right, TrackingHealth{500}, kDt);
      if (cmd.trap_started && trap_step < 0) trap_step = i;
      driven += std::abs(cmd.v) * kDt;
    }
    if (release > 0.0) {
      EXPECT_GE(c.traps(), 1);
      EXPECT_GE(c.stuck_turns() + c.confined_turns(), 2);
      EXPECT_GT(trap_step, 0);
      EXPECT_GT(driven, 0.5);  // away, until the views' side obstacles trap it again
    } else {
      EXPECT_EQ(c.traps(), 0);
      EXPECT_LT(driven, 0.05);
    }
  }
}

// Reads controller options from YAML text (file name cfg.yaml) into *o: the file's status.
Status ReadOptions(const char* yaml, ActiveControllerOptions* o) {
  YamlFields fields(YAML::Load(yaml), "cfg.yaml");
  ReadActiveControllerOptions(fields, o);
  return fields.Finish();
}

// The foot rule is a controller option of the config file (`controller:` in tenax drive and
// explore); a share outside [0, 1) is an error of the file.
TEST(ActiveController, TheUncertainFootRowsAreReadFromTheConfigAndChecked) {
  ActiveControllerOptions o;
  EXPECT_TRUE(ReadOptions("uncertain_foot_rows: 0.2\n", &o));
  EXPECT_DOUBLE_EQ(o.uncertain_foot_rows, 0.2);
  const Status s = ReadOptions("uncertain_foot_rows: 1.5\n", &o);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("cfg.yaml:1: uncertain_foot_rows: uncertain_foot_rows must be in [0, 1)"),
            std::string::npos)
      << s.error().message;
}

TEST(ActiveController, TheWallFollowersOptionsAreReadFromTheConfigAndChecked) {
  ActiveControllerOptions o;
  EXPECT_TRUE(ReadOptions("wall_after_max_s: 200\nwall:\n  distance_m: 0.7\n  lookahead_m: 0.3\n", &o));
  EXPECT_DOUBLE_EQ(o.wall_after_max_s, 200.0);
  EXPECT_DOUBLE_EQ(o.wall.distance_m, 0.7);
  EXPECT_DOUBLE_EQ(o.wall.lookahead_m, 0.3);
  const Status s = ReadOptions("wall:\n  distance_m: 0.1\n", &o);  // inside the body
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("cfg.yaml:2: wall: wall distance_m must exceed robot_radius_m"), std::string::npos)
      << s.error().message;
}

// The memory is for what the camera does not see: a remembered obstacle whose place is in view
// and free is forgotten (it moved, or dead reckoning put it there); one below the view is kept.
TEST(ActiveController, WhatTheCameraSeesFreeIsForgotten) {
  ActiveControllerOptions o;
  ActiveController c(Camera(), o);
  cv::Mat seen = Floor(30), below = Floor(30);
  seen(cv::Rect(60, 30, 40, 60)).setTo(0);
  below(cv::Rect(60, 30, 40, kH - 30)).setTo(0);
  EXPECT_TRUE(std::isfinite(c.Step(seen, {}, kDt).memory_nearest));
  EXPECT_TRUE(std::isinf(c.Step(Floor(30), {}, kDt).memory_nearest));
  c.Step(below, {}, kDt);
  const ControlCommand after = c.Step(Floor(30), {}, kDt);
  EXPECT_NEAR(after.memory_nearest, o.robot_radius_m + o.memory_margin_m, 0.02);
}

// Refused by the memory, the robot turns on the spot to one side and keeps to it, even when the
// goal's bearing flips sides from frame to frame (it dithered in place otherwise).
TEST(ActiveController, AMemoryStopKeepsItsSide) {
  ActiveControllerOptions o;
  o.loop_max_s = 0.0;
  o.reorient_max_s = 0.0;
  ActiveController c(Camera(), o);
  cv::Mat below = Floor(30);
  below(cv::Rect(70, 30, 20, kH - 30)).setTo(0);  // a post just ahead, going on below the view
  c.Step(below, {}, kDt);
  // Open floor whose farthest part lies left of the centre in one frame and right in the next.
  cv::Mat left = Floor(50), right = Floor(50);
  left(cv::Rect(40, 20, 30, 30)).setTo(255);
  right(cv::Rect(90, 20, 30, 30)).setTo(255);
  int stops = 0, sign_changes = 0;
  double last_sign = 0.0;
  for (int i = 0; i < 10; ++i) {
    const ControlCommand cmd = c.Step(i % 2 ? left : right, {}, kDt);
    if (!cmd.memory_stop) continue;
    ++stops;
    const double sign = cmd.omega > 0 ? 1.0 : -1.0;
    sign_changes += last_sign != 0.0 && sign != last_sign;
    last_sign = sign;
  }
  EXPECT_GE(stops, 5);
  EXPECT_EQ(sign_changes, 0);
}

TEST(ActiveController, AFlatBlobInTheFloorDoesNotBlockTheWay) {
  ActiveController c(Camera(), {});
  cv::Mat m = Floor(30);
  // A dark patch the segmenter missed, lying flat in the floor just ahead: wide but low.
  m(cv::Rect(60, 80, 40, 8)).setTo(0);
  const ControlCommand cmd = c.Step(m, {}, kDt);
  EXPECT_NE(cmd.mode, ControlCommand::Mode::kBlocked);
  EXPECT_GT(cmd.v, 0.0);
  EXPECT_GT(c.FreeAhead(m), 1.0);
  EXPECT_EQ(cv::countNonZero(c.StandingObstacles(m)(cv::Rect(0, 30, kW, kH - 30))), 0);
}

TEST(ActiveController, ReorientsByARandomTurnAfterARandomSpellOfDriving) {
  ActiveControllerOptions o;
  o.use_memory = false;
  o.reorient_min_s = 10.0;
  o.reorient_max_s = 20.0;
  o.loop_max_s = 0.0;
  ActiveController c(Camera(), o);
  const cv::Mat open = Floor(30);
  double t = 0.0, turned = 0.0, started_at = -1.0;
  for (int i = 0; i < 15 * 60 && c.reorientations() < 2; ++i, t += kDt) {
    const ControlCommand cmd = c.Step(open, {}, kDt);
    if (cmd.reorient_started && started_at < 0) started_at = t;
    if (started_at >= 0 && c.reorientations() == 1 && cmd.mode == ControlCommand::Mode::kRecovery) {
      turned += std::abs(cmd.omega) * kDt;
    }
  }
  EXPECT_GE(started_at, 10.0 - kDt);
  EXPECT_LE(started_at, 20.0 + kDt);
  EXPECT_GE(turned, M_PI / 2 - 0.1);  // turned whole, even with open floor all the way
  EXPECT_LE(turned, 1.5 * M_PI + 0.1);
  EXPECT_EQ(c.recoveries(), 0);  // not a "no ground" recovery
  ActiveControllerOptions off = o;
  off.reorient_max_s = off.reorient_min_s = 0.0;
  ActiveController never(Camera(), off);
  for (int i = 0; i < 15 * 60; ++i) EXPECT_FALSE(never.Step(open, {}, kDt).reorient_started);
}

TEST(ActiveController, DrivesOneLookAroundLoopAfterARandomSpellAndGivesItUpWithoutGround) {
  ActiveControllerOptions o;
  o.use_memory = false;
  o.reorient_max_s = o.reorient_min_s = 0.0;
  o.loop_min_s = 5.0;
  o.loop_max_s = 8.0;
  o.loop_free_ahead_m = 1.0;
  ActiveController c(Camera(), o);
  const cv::Mat open = Floor(10);
  ASSERT_GE(c.FreeAhead(open), o.loop_free_ahead_m);
  double t = 0.0, started_at = -1.0, turned = 0.0, ended_at = -1.0;
  for (int i = 0; i < 15 * 40 && ended_at < 0; ++i, t += kDt) {
    const ControlCommand cmd = c.Step(open, {}, kDt);
    if (cmd.loop_started) started_at = t;
    if (cmd.mode == ControlCommand::Mode::kLoop) {
      EXPECT_DOUBLE_EQ(cmd.v, o.loop_speed);
      EXPECT_NEAR(std::abs(cmd.omega), o.loop_speed / o.loop_radius_m, 1e-12);
      turned += std::abs(cmd.omega) * kDt;
    } else if (started_at >= 0) {
      ended_at = t;
      EXPECT_EQ(cmd.mode, ControlCommand::Mode::kGoal);
    }
  }
  EXPECT_GE(started_at, 5.0 - kDt);  // goal driving only counts
  EXPECT_LE(started_at, 8.0 + 2 * kDt);
  EXPECT_NEAR(turned, 2.0 * M_PI, 0.05);  // one whole circle
  EXPECT_EQ(c.loops(), 1);
  EXPECT_EQ(c.loops_abandoned(), 0);
  // The next loop meets a floor that vanishes: it is given up and the recovery takes over.
  const cv::Mat none(kH, kW, CV_8UC1, cv::Scalar(0));
  bool abandoned = false;
  for (int i = 0; i < 15 * 20 && !abandoned; ++i) {
    const ControlCommand cmd = c.Step(c.loops() == 2 ? none : open, {}, kDt);
    if (cmd.loop_abandoned) {
      abandoned = true;
      EXPECT_EQ(cmd.mode, ControlCommand::Mode::kRecovery);
      EXPECT_STREQ(cmd.loop_abandon_reason, "turn");  // no ground: a recovery turn began
    }
  }
  EXPECT_TRUE(abandoned);
  EXPECT_EQ(c.loops_abandoned(), 1);
  // And one whose tracking turns weak is given up for that: not as soon as it is weak for the
  // controller (below weak_features), but below loop_weak_features.
  ActiveController w(Camera(), o);
  TrackingHealth weakish, weak;
  weakish.tracked_features = (o.weak_features + o.loop_weak_features) / 2;
  weak.tracked_features = o.loop_weak_features - 1;
  const char* why = "";
  bool looping = false;
  for (int i = 0; i < 15 * 60 && w.loops_abandoned() == 0; ++i) {
    const TrackingHealth health = !looping ? TrackingHealth{} : w.loops() == 1 ? weakish : weak;
    const ControlCommand cmd = w.Step(open, health, kDt);
    looping = cmd.mode == ControlCommand::Mode::kLoop;
    if (cmd.loop_abandoned) why = cmd.loop_abandon_reason;
  }
  EXPECT_EQ(w.loops(), 2) << "the first loop, tracking weak but above loop_weak_features, was given up";
  EXPECT_STREQ(why, "weak tracking");
  ActiveControllerOptions off = o;
  off.loop_max_s = off.loop_min_s = 0.0;
  ActiveController never(Camera(), off);
  for (int i = 0; i < 15 * 30; ++i) EXPECT_FALSE(never.Step(open, {}, kDt).loop_started);
}

// Wall-following spells: each after the first follows the other side from the one before, and a
// look-around loop during one turns away from the followed side (the room is there). Open floor
// with no wall in view: every spell ends "no wall" after its approach time.
TEST(ActiveController, WallSpellsTakeTheSidesInTurnAndLoopAwayFromTheWall) {
  ActiveControllerOptions o;
  o.use_memory = false;
  o.reorient_max_s = o.reorient_min_s = 0.0;
  o.wall_after_min_s = o.wall_after_max_s = 1.0;
  o.wall_approach_s = 8.0;
  o.loop_min_s = o.loop_max_s = 4.0;
  o.loop_free_ahead_m = 1.0;
  const cv::Mat open = Floor(10);
  auto run = [&](const ActiveControllerOptions& options, std::vector<int>* sides, std::vector<int>* loop_sides) {
    ActiveController c(Camera(), options);
    int side = 0;
    for (int i = 0; i < 15 * 150; ++i) {
      const ControlCommand cmd = c.Step(open, {}, kDt);
      if (cmd.wall_started) sides->push_back(side = cmd.wall_side);
      if (cmd.wall_ended) side = 0;
      if (cmd.loop_started && cmd.loop_at_wall) loop_sides->push_back(cmd.loop_side * side);
    }
    return c.wall_loops();
  };
  std::vector<int> sides, loop_sides;
  EXPECT_GE(run(o, &sides, &loop_sides), 2);
  ASSERT_GE(sides.size(), 4u);
  for (size_t i = 1; i < sides.size(); ++i) EXPECT_EQ(sides[i], -sides[i - 1]) << "spell " << i;
  ASSERT_GE(loop_sides.size(), 2u);
  for (int s : loop_sides) EXPECT_EQ(s, -1) << "a loop turned towards the followed side";
  // Random sides: over a few seeds, some spell follows the same side as the one before.
  ActiveControllerOptions random = o;
  random.wall_alternate_sides = false;
  bool repeated = false;
  for (random.seed = 0; random.seed < 4; ++random.seed) {
    sides.clear();
    run(random, &sides, &loop_sides);
    for (size_t i = 1; i < sides.size(); ++i) repeated |= sides[i] == sides[i - 1];
  }
  EXPECT_TRUE(repeated);
  // Without wall_loops no loop begins during a spell.
  ActiveControllerOptions no_loops = o;
  no_loops.wall_loops = false;
  loop_sides.clear();
  EXPECT_EQ(run(no_loops, &sides, &loop_sides), 0);
  EXPECT_TRUE(loop_sides.empty());
}

// A wall-following spell a second into the drive, with the camera's view alone for the wall (no
// memory), and neither re-orientations nor look-around loops.
ActiveControllerOptions WallSpellSoon() {
  ActiveControllerOptions o;
  o.use_memory = false;
  o.reorient_max_s = o.reorient_min_s = 0.0;
  o.loop_min_s = o.loop_max_s = 0.0;
  o.wall_after_min_s = o.wall_after_max_s = 1.0;
  return o;
}

// A lap is a whole turn at the wall that ends back, by dead reckoning, near where the spell first
// came to the wall. Here the robot turns on the spot at a wall ahead (an inside corner) by half a
// turn, drives on over open floor with no wall in view, and turns another half at a wall there:
// a whole turn net at the wall, metres from its first contact — no lap, unless wall_lap_return_m
// is 0. A whole turn in one place closes a lap either way.
TEST(ActiveController, AWallSpellsLapEndsOnlyBackWhereItFirstCameToTheWall) {
  ActiveControllerOptions o = WallSpellSoon();
  o.wall_spell_min_s = o.wall_spell_max_s = 120.0;
  o.wall_lap_return_m = 1.0;
  o.wall_search_arc = false;  // in the open, straight on to the goal: away from the contact
  const cv::Mat open = Floor(10), wall_ahead = Floor(100);
  struct Spell {
    std::string end_reason;
    double from_contact_m = -1.0;
  };
  // Turns at the wall by `first` rad, drives `open_s` seconds in the open, then turns at a wall
  // until `total` rad or the spell ends.
  auto run = [&](const ActiveControllerOptions& options, double first, double open_s, double total) {
    ActiveController c(Camera(), options);
    Spell spell;
    bool started = false;
    double turned = 0.0, open_left = open_s;
    for (int i = 0; i < 15 * 200 && spell.end_reason.empty(); ++i) {
      const bool at_wall = started && (turned < first || open_left <= 0.0);
      const ControlCommand cmd = c.Step(at_wall ? wall_ahead : open, {}, kDt);
      started |= cmd.wall_started;
      if (cmd.wall_ended) spell = {cmd.wall_end_reason, cmd.wall_from_contact_m};
      if (at_wall) turned += std::abs(cmd.omega) * kDt;
      if (started && !at_wall) open_left -= kDt;
      if (turned > total) break;
    }
    return spell;
  };
  const Spell away = run(o, M_PI, 8.0, 2.0 * M_PI + 0.5);
  EXPECT_TRUE(away.end_reason.empty()) << away.end_reason << " " << away.from_contact_m << " m from the contact";
  ActiveControllerOptions turn_alone = o;
  turn_alone.wall_lap_return_m = 0.0;
  const Spell elsewhere = run(turn_alone, M_PI, 8.0, 2.0 * M_PI + 0.5);
  EXPECT_EQ(elsewhere.end_reason, "lap");
  EXPECT_GT(elsewhere.from_contact_m, 2.0 * o.wall_lap_return_m);
  const Spell in_place = run(o, 2.0 * M_PI + 0.5, 0.0, 2.0 * M_PI + 0.5);
  EXPECT_EQ(in_place.end_reason, "lap");
  EXPECT_LT(in_place.from_contact_m, 0.05);
}

// A wall lost once the spell came to it is searched for by an arc towards the followed side (radius
// wall.distance_m at wall_speed) until the spell's net turn towards it reaches pi (an island's
// turn); before the first contact, and with wall_search_arc off, the robot drives to the goal.
TEST(ActiveController, AWallLostAfterTheSpellCameToItIsSearchedForByAnArcTowardsItsSide) {
  ActiveControllerOptions o = WallSpellSoon();
  o.wall_search_arc = true;
  const cv::Mat open = Floor(10), wall_ahead = Floor(100);
  // The commands over 20 s of open floor, after a second at a wall ahead (touch_first) or not,
  // and the followed side.
  auto run = [&](const ActiveControllerOptions& options, bool touch_first) {
    ActiveController c(Camera(), options);
    std::vector<ControlCommand> in_the_open;
    int side = 0, at_wall = 0;
    for (int i = 0; i < 15 * 40 && in_the_open.size() < 15 * 20; ++i) {
      const bool wall = side != 0 && touch_first && at_wall < 15;
      const ControlCommand cmd = c.Step(wall ? wall_ahead : open, {}, kDt);
      if (cmd.wall_started) side = cmd.wall_side;
      if (wall) ++at_wall;
      if (side != 0 && !wall) in_the_open.push_back(cmd);
    }
    EXPECT_NE(side, 0) << "no spell began";
    return std::make_pair(in_the_open, side);
  };
  const auto [searching, side] = run(o, true);
  ASSERT_EQ(searching.size(), 15u * 20);
  const ControlCommand& two_s = searching[30];
  EXPECT_EQ(two_s.mode, ControlCommand::Mode::kWall);
  EXPECT_NEAR(two_s.v, o.wall_speed, 1e-9);
  EXPECT_NEAR(two_s.omega, side * o.wall_speed / o.wall.distance_m, 1e-9);
  // The turn towards the side: the second at the wall turned away from it, then the search's arc
  // up to pi net, then to the goal.
  double toward = 0.0;
  for (const ControlCommand& cmd : searching) {
    if (cmd.mode == ControlCommand::Mode::kWall) toward += side * cmd.omega * kDt;
  }
  EXPECT_EQ(searching.back().mode, ControlCommand::Mode::kGoal) << "still searching after turning " << toward;
  EXPECT_GT(toward, M_PI);
  EXPECT_LT(toward, M_PI + 1.0);
  EXPECT_EQ(run(o, false).first[30].mode, ControlCommand::Mode::kGoal) << "searched before the first contact";
  ActiveControllerOptions to_the_goal = o;
  to_the_goal.wall_search_arc = false;
  EXPECT_EQ(run(to_the_goal, true).first[30].mode, ControlCommand::Mode::kGoal);
}

// The VLM reports the place incomplete: the loop begins after loop_wanted_min_s of goal driving
// instead of the random spell, and is counted as wanted; a negative loop_wanted_min_s ignores it.
TEST(ActiveController, BeginsALookAroundLoopSoonWhereThePlaceIsIncomplete) {
  ActiveControllerOptions o;
  o.use_memory = false;
  o.reorient_max_s = o.reorient_min_s = 0.0;
  o.loop_min_s = 20.0;
  o.loop_max_s = 30.0;
  o.loop_free_ahead_m = 1.0;
  const cv::Mat open = Floor(10);
  TrackingHealth incomplete;
  incomplete.place_incomplete = true;
  for (const double wanted_after : {3.0, -1.0}) {
    o.loop_wanted_min_s = wanted_after;
    ActiveController c(Camera(), o);
    double t = 0.0, started_at = -1.0;
    bool wanted = false;
    for (int i = 0; i < 15 * 40 && started_at < 0; ++i, t += kDt) {
      const ControlCommand cmd = c.Step(open, incomplete, kDt);
      if (cmd.loop_started) started_at = t, wanted = cmd.loop_wanted;
    }
    if (wanted_after > 0) {
      EXPECT_NEAR(started_at, 3.0, 2 * kDt);
      EXPECT_TRUE(wanted);
      EXPECT_EQ(c.loops_wanted(), 1);
    } else {
      EXPECT_GE(started_at, 20.0 - kDt);  // the random spell, as without the wish
      EXPECT_FALSE(wanted);
      EXPECT_EQ(c.loops_wanted(), 0);
    }
  }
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
  // Free floor near the robot and the far floor to the left: a hard left turn.
  cv::Mat m = Floor(60);
  m(cv::Rect(0, 20, 40, 40)).setTo(255);
  ActiveController healthy(Camera(), {}), weak(Camera(), {});
  const ControlCommand h = healthy.Step(m, TrackingHealth{500}, kDt);
  const ControlCommand w = weak.Step(m, TrackingHealth{20}, kDt);
  EXPECT_FALSE(h.weak_tracking);
  EXPECT_TRUE(w.weak_tracking);
  EXPECT_EQ(w.mode, ControlCommand::Mode::kGoal);
  EXPECT_GT(h.omega, 0.45);                  // healthy: a sharp turn
  EXPECT_LE(std::abs(w.omega), 0.45 + 1e-12);  // weak: capped
  EXPECT_GE(w.v, 0.06 - 1e-12);              // and moving forward: an arc, not a spin
  EXPECT_LE(w.v, std::max(h.v, 0.06) + 1e-12);
  // Blocked with weak tracking: it backs off along an arc instead of turning on the spot.
  cv::Mat wall = Floor(100);
  const ControlCommand b = ActiveController(Camera(), {}).Step(wall, TrackingHealth{20}, kDt);
  EXPECT_EQ(b.mode, ControlCommand::Mode::kBlocked);
  EXPECT_LT(b.v, 0.0);
  EXPECT_NE(b.omega, 0.0);
}

TEST(ActiveController, TurnsWholeWhenItKeepsMovingWithoutGettingAnywhere) {
  // A wall close ahead in every view, with weak tracking: the robot backs off along tight arcs,
  // always turning, never stuck (it moves), but it stays in one spot.
  const cv::Mat wall = Floor(100);
  ActiveControllerOptions o;
  o.use_memory = false;
  ActiveController c(Camera(), o);
  double first = -1.0;
  for (int i = 0; i < 15 * 30; ++i) {
    const ControlCommand cmd = c.Step(wall, TrackingHealth{20}, kDt);
    if (cmd.confined_turn_started && first < 0) first = i * kDt;
  }
  EXPECT_GE(first, o.confined_window_s - 2 * kDt);
  EXPECT_LE(first, o.confined_window_s + 2 * kDt);
  EXPECT_EQ(c.confined_turns(), 1);
  EXPECT_EQ(c.stuck_turns(), 0);
  // The escape turn ends once a long corridor is ahead, after at least a quarter turn, and the
  // robot then holds that heading for escape_drive_m although the goal lies to the left.
  cv::Mat open_left = Floor(50);
  open_left(cv::Rect(0, 5, 50, 45)).setTo(255);
  ActiveController escaping(Camera(), o);
  for (int i = 0; i < 15 * 30 && escaping.confined_turns() == 0; ++i) escaping.Step(wall, TrackingHealth{20}, kDt);
  ASSERT_EQ(escaping.confined_turns(), 1);
  double turned = 0.0, held_m = 0.0;
  ControlCommand cmd;
  for (int i = 0; i < 15 * 60; ++i) {
    cmd = escaping.Step(open_left, TrackingHealth{500}, kDt);
    if (cmd.mode == ControlCommand::Mode::kRecovery) turned += std::abs(cmd.omega) * kDt;
    if (!cmd.escaping && held_m > 0) break;
    if (cmd.escaping) {
      EXPECT_EQ(cmd.omega, 0.0);
      held_m += cmd.v * kDt;
    }
  }
  EXPECT_NEAR(turned, M_PI / 2, 0.1);
  EXPECT_NEAR(held_m, o.escape_drive_m, 0.05);
  EXPECT_GT(cmd.omega, 0.0);  // then towards the goal again
  o.confined_window_s = 0.0;
  ActiveController off(Camera(), o);
  for (int i = 0; i < 15 * 30; ++i) off.Step(wall, TrackingHealth{20}, kDt);
  EXPECT_EQ(off.confined_turns(), 0);
}

// A ground mask rendered by ray casting from the default camera (0.35 m up, 0.10 m ahead of the
// base centre, pitched 17 deg down) at base pose (x, y, yaw) over an endless floor with upright
// boxes (footprint [x0, x1] x [y0, y1], height h).
struct Box {
  double x0, x1, y0, y1, h;
};
// A crate 0.33 m right of a path along +x, from 0.8 m on (see the tests below).
constexpr Box kCrateBesidePath{0.8, 1.8, -1.0, -0.33, 0.5};
cv::Mat Render(const Eigen::Vector3d& pose, const std::vector<Box>& boxes) {
  const PinholeCamera cam = Camera();
  const double pitch = 17.0 * M_PI / 180.0, c = std::cos(pose.z()), s = std::sin(pose.z());
  const Eigen::Vector3d origin(pose.x() + 0.10 * c, pose.y() + 0.10 * s, 0.35);
  cv::Mat m(kH, kW, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d r = cam.Unproject({u, v});  // x right, y down, z forward
      // Base frame: forward (cos p, 0, -sin p), right (0, -1, 0), down (-sin p, 0, -cos p).
      const Eigen::Vector3d d_B(r.z() * std::cos(pitch) - r.y() * std::sin(pitch), -r.x(),
                                -r.z() * std::sin(pitch) - r.y() * std::cos(pitch));
      const Eigen::Vector3d d(c * d_B.x() - s * d_B.y(), s * d_B.x() + c * d_B.y(), d_B.z());
      if (d.z() >= -1e-9) continue;  // the sky: no floor
      const double t_floor = -origin.z() / d.z();
      bool hit = false;
      for (const Box& b : boxes) {
        double t0 = 0.0, t1 = t_floor;
        const double lo[3] = {b.x0, b.y0, 0.0}, hi[3] = {b.x1, b.y1, b.h};
        for (int k = 0; k < 3 && t0 <= t1; ++k) {
          if (std::abs(d[k]) < 1e-12) {
            if (origin[k] < lo[k] || origin[k] > hi[k]) t0 = t1 + 1.0;
            continue;
          }
          double a = (lo[k] - origin[k]) / d[k], e = (hi[k] - origin[k]) / d[k];
          if (a > e) std::swap(a, e);
          t0 = std::max(t0, a), t1 = std::min(t1, e);
        }
        hit = hit || t0 <= t1;
      }
      if (!hit) m.at<uint8_t>(v, u) = 255;
    }
  }
  return m;
}

// The tests past kCrateBesidePath: no scripted manoeuvres, a 2-s look ahead (an arc at 0.3 m/s
// then reaches the crate from the path), and the obstacle memory off (the crate's near face is
// an edge it would hold): the free-floor memory alone.
ActiveControllerOptions PastTheCrateOptions() {
  ActiveControllerOptions o;
  o.loop_max_s = 0.0;
  o.reorient_max_s = 0.0;
  o.wall_after_max_s = 0.0;
  o.memory_horizon_s = 2.0;
  o.use_memory = false;
  return o;
}

// The far floor on the right of the view: the goal there, the PID's arc hard right.
cv::Mat HardRightView() {
  cv::Mat right = Floor(30);
  right(cv::Rect(110, 5, 30, 25)).setTo(255);
  return right;
}

// Drives the controller (well tracked) from the origin along +x to x = 1.3 m among `boxes`,
// rendering its view by ray casting, with every step forward and none refused for unseen floor.
void DrivePast(const std::vector<Box>& boxes, ActiveController* controller) {
  Eigen::Vector3d pose(0.0, 0.0, 0.0);
  while (pose.x() < 1.3) {
    const ControlCommand cmd = controller->Step(Render(pose, boxes), TrackingHealth{500}, kDt);
    ASSERT_GT(cmd.v, 0.0);
    EXPECT_FALSE(cmd.unseen_floor_stop);
    const double mid = pose.z() + 0.5 * cmd.omega * kDt;
    pose += Eigen::Vector3d(cmd.v * kDt * std::cos(mid), cmd.v * kDt * std::sin(mid), cmd.omega * kDt);
  }
  ASSERT_LT(std::abs(pose.y()), 0.2);  // about straight on (it keeps a little off a crate)
  ASSERT_LT(std::abs(pose.z()), 0.2);
}

// A crate on the right, its near face 0.33 m from the path: driving past it, the camera sees
// that face and the floor before it, never the floor behind the face (the crate's own footprint
// and beyond), which is beside the body once the crate is reached. A hard turn to the right
// there would sweep the body over floor never seen free; without the crate the same floor was
// seen while it lay ahead.
// (Generated 4 by day: the far side of a box, beside the body, was hit.)
TEST(ActiveController, FloorNeverSeenFreeBesideTheBodyIsNoPlaceToTurnOnto) {
  const ActiveControllerOptions o = PastTheCrateOptions();
  const cv::Mat right = HardRightView();
  for (const bool with_crate : {false, true}) {
    SCOPED_TRACE(with_crate ? "crate" : "open floor");
    ActiveController controller(Camera(), o);
    ASSERT_NO_FATAL_FAILURE(
        DrivePast(with_crate ? std::vector<Box>{kCrateBesidePath} : std::vector<Box>{}, &controller));
    EXPECT_FALSE(controller.UnseenFloorOnArc(0.3, 0.0));
    EXPECT_FALSE(controller.UnseenFloorOnArc(0.3, 1.0));
    const std::optional<Eigen::Vector2d> unseen = controller.UnseenFloorOnArc(0.3, -1.0);
    EXPECT_EQ(unseen.has_value(), with_crate);
    if (unseen) {
      EXPECT_LT(unseen->y(), -0.3);  // on the crate's side
    }
    const ControlCommand turn = controller.Step(right, TrackingHealth{500}, kDt);
    EXPECT_LT(turn.omega, -0.5);
    EXPECT_EQ(turn.unseen_floor_stop, with_crate);
    EXPECT_EQ(controller.unseen_floor_stops(), with_crate ? 1 : 0);
    if (with_crate) {
      EXPECT_EQ(turn.v, 0.0);
      EXPECT_LT(turn.omega, 0.0);  // towards the crate's side, to see it
    } else {
      EXPECT_GT(turn.v, 0.1);
    }
  }
}

// The same crate beside the body, with tracking weak: the refused hard right turn backs off
// slowly along its arc over the floor driven over instead of spinning on the spot (issue 7: arcs,
// not spins, while tracking is weak).
TEST(ActiveController, WeakTrackingBacksOffInsteadOfSpinningBesideUnseenFloor) {
  ActiveControllerOptions o = PastTheCrateOptions();
  o.weak_omega_max = o.omega_max;  // the same hard arc as with good tracking
  o.weak_speed_scale = 1.0;
  const cv::Mat right = HardRightView();
  const TrackingHealth weak{o.weak_features / 2};
  ActiveController controller(Camera(), o);
  ASSERT_NO_FATAL_FAILURE(DrivePast({kCrateBesidePath}, &controller));
  EXPECT_FALSE(controller.UnseenFloorOnArc(-o.arc_speed, -1.0));  // the rear half's way back
  const ControlCommand turn = controller.Step(right, weak, kDt);
  ASSERT_TRUE(turn.weak_tracking);
  EXPECT_TRUE(turn.unseen_floor_stop);
  EXPECT_TRUE(turn.backed_off);
  EXPECT_LT(turn.v, 0.0);
  EXPECT_GE(turn.v, -o.arc_speed);
  EXPECT_LT(turn.omega, 0.0);
}

}  // namespace
}  // namespace tenax
